#pragma once
// PNG files written through libpng with the filter and the zlib strategy
// chosen for what they hold: OpenCV's encoder tries every row filter,
// which made the labels and depth of a data set's frame cost 10 ms; flat
// label colours take the "sub" filter and run-length coding, depth "up".

#include <opencv2/core.hpp>
#include <string>

namespace trail::loop::detail {

enum class PngContent {
  kLabels,  ///< few flat colours: the "sub" filter, run-length coding
  kSmooth,  ///< smooth fields (depth): the "up" filter, fast deflate
};

/// The PNG bytes of `image`: CV_8UC3 (BGR, written as RGB) or CV_16UC1.
/// Throws std::runtime_error when libpng fails or the type is another.
std::string EncodePng(const cv::Mat& image, PngContent content);

}  // namespace trail::loop::detail
