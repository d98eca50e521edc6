#pragma once
/// The trail triangle of Rasmussen et al. 2009 (II): apex (x_top, y_top) and two bottom
/// vertices on the image's last row, t = (x_top, y_top, x_left, x_right).
/// Pixel (x, y) has its centre at (x, y); the bottom row is y = height - 1.

#include <array>
#include <opencv2/core.hpp>

namespace trail::tracker {

struct Triangle {
  double x_top{0};    ///< apex column (px)
  double y_top{0};    ///< apex row (px)
  double x_left{0};   ///< bottom-left column (px), may lie outside the image
  double x_right{0};  ///< bottom-right column (px), > x_left

  /// The same triangle in an image scaled by (sx, sy) from this one's.
  Triangle Scaled(double sx, double sy) const;
  /// The three vertices (apex, bottom-left, bottom-right) for an image of
  /// `height` rows.
  std::array<cv::Point2d, 3> Vertices(int height) const;
};

/// Pixel mask (CV_8UC1, 255 inside) of `t` in an image of `size`, by the same
/// pixel-centre rule the likelihood uses.
cv::Mat TriangleMask(const Triangle& t, cv::Size size);

/// Overlap (as below) of triangle `t` with a binary mask, row by row without
/// rasterising the triangle into an image; the same pixels as TriangleMask.
double TriangleOverlap(const Triangle& t, const cv::Mat& mask);

/// Rasmussen et al. 2011's region overlap A(R1 n R2)^2 / (A(R1) A(R2)) of two binary masks
/// (non-zero = inside); 0 when either is empty.
double Overlap(const cv::Mat& mask_a, const cv::Mat& mask_b);

}  // namespace trail::tracker
