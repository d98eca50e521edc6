#pragma once
/// Rasmussen et al. 2011's structure cue (IV): the forward part of each fisheye image
/// rectified into a virtual perspective pair whose epipolar lines are rows
/// (chassis and periphery masked), OpenCV's semi-global block matching
/// (StereoSGBM; StereoBM as an option), every disparity reprojected to
/// vehicle coordinates, heights gathered on a ground grid; and the "height
/// snakes" likelihood, which compares heights across the region's edges
/// with heights along them (slope-insensitive, no ground-plane fit).

#include <Eigen/Geometry>
#include <optional>
#include <opencv2/core.hpp>

#include "trail/tracker/fisheye_model.hpp"
#include "trail/tracker/trail_state.hpp"

namespace trail::tracker {

struct StereoOptions {
  /// The virtual perspective pair (Rasmussen et al. 2011: 480x320 covering about 114 x
  /// 91 degrees), its optical axis pitched this far below the horizon.
  cv::Size rectified_size{480, 320};
  double hfov_deg{114.0};
  double pitch_deg{50.0};
  /// Semi-global matching (Rasmussen et al. 2011's choice); false: OpenCV's StereoBM.
  bool use_sgbm{true};
  int num_disparities{64};  ///< a multiple of 16
  int block_size{5};        ///< odd
  /// The robot's body in vehicle coordinates (m): its pixels are masked.
  Eigen::Vector3d body_min{-0.56, -0.42, 0.0}, body_max{0.56, 0.42, 0.6};
  /// The ground grid of heights: cell size and extent ahead and to each side (m).
  double cell_m{0.05};
  double grid_ahead_m{8.0}, grid_half_width_m{4.0};
  /// Points farther than this from the left camera are dropped (m).
  double max_range_m{10.0};
  /// Throws std::invalid_argument naming the key (tracker.arc.stereo.*).
  void Validate() const;
};

/// Heights (m, vehicle frame z) on a grid over the ground ahead: cell (i, j)
/// covers x in [i, i + 1) cell_m, y in [y0 + j cell_m, y0 + (j + 1) cell_m).
struct HeightMap {
  cv::Mat height;  ///< CV_32F, NaN where no point fell
  double cell_m{0.05}, y0{-4.0};
  /// The height at ground point (x, y), or nullopt.
  std::optional<float> At(double x, double y) const;
};

class StereoRig {
 public:
  /// From the two lenses' calibrations (the baseline is their separation).
  StereoRig(const FisheyeModel& left, const FisheyeModel& right, StereoOptions options = {});
  struct Result {
    cv::Mat left_rectified, right_rectified;  ///< CV_8UC1, 0 where masked
    cv::Mat disparity;                        ///< CV_32F px, <= 0 where none
    HeightMap heights;
  };
  /// Rectifies, matches and builds the height map of one pair of pictures.
  Result Compute(const cv::Mat& left_bgr, const cv::Mat& right_bgr) const;
  double baseline_m() const { return baseline_; }
  double focal_px() const { return f_; }

 private:
  StereoOptions options_;
  Eigen::Matrix3d R_V_R_;     // the rectified cameras' orientation in the vehicle frame
  Eigen::Vector3d t_left_;    // the left camera's centre in the vehicle frame
  double baseline_{0}, f_{0}, cx_{0}, cy_{0};
  cv::Mat map_left_x_, map_left_y_, map_right_x_, map_right_y_;  // CV_32F
  cv::Mat valid_;  // CV_8UC1: both lenses see the pixel and it is not the robot
};

/// Whether the segment o + t r, t in (0, t_max), meets the axis-aligned box
/// [lo, hi] (the robot's body in its own cameras' rays).
bool SegmentMeetsBox(const Eigen::Vector3d& o, const Eigen::Vector3d& r, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi, double t_max);

struct StructureOptions {
  /// Depth intervals along each edge (Rasmussen et al. 2011: "discretized into n depth
  /// intervals"). In [3, 100].
  int intervals{12};
  /// How far inside and outside the edge the height pair is taken (m).
  double edge_offset_m{0.15};
  /// An edge needs this fraction of its pairs with heights on both sides.
  double min_valid_fraction{0.4};
  void Validate() const;
};

/// Rasmussen et al. 2011 eq. (IV-B): Med(dy_lat(R_L)) - Med(dy_dist(R_L)) + Med(dy_lat(R_R))
/// - Med(dy_dist(R_R)) in metres; 0 when an edge has too few heights.
double HeightSnakes(const HeightMap& heights, const TrailState& x, double d_min, double d_max,
                    const StructureOptions& options);

}  // namespace trail::tracker
