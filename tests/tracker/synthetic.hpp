#pragma once
// Synthetic test images with a known trail triangle.
#include <opencv2/core.hpp>

#include "trail/tracker/triangle.hpp"

namespace trail::tracker::testing {

/// Smooth random field in [0, 1] of `size`, blobs about `scale` px across.
cv::Mat Blobs(cv::Size size, double scale, std::uint64_t seed);

/// Image of `size` with `trail` coloured `tread` (BGR) on a `border`
/// background; both get per-pixel noise of `noise` (8-bit units).
cv::Mat TriangleImage(cv::Size size, const Triangle& trail, cv::Scalar tread, cv::Scalar border,
                      double noise, std::uint64_t seed);

}  // namespace trail::tracker::testing
