#pragma once
// Image files the loop reads and writes. A read checks what OpenCV would
// take silently or crash on: a truncated JPEG or PNG (decoded with grey
// rows), a header announcing more pixels than kMaxImagePixels (decoded
// into gigabytes, or an assertion deep in OpenCV). A write that fails is an
// error, never a missing file found later.

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

namespace trail::loop {

/// The most pixels an image the bed reads may have (a 8192 x 6144 frame).
inline constexpr long long kMaxImagePixels = 8192LL * 6144LL;

/// Reads `path` with cv::imread `flags`; common::InputError naming the file
/// (and `where` in front, when given) for a missing, truncated, oversized or
/// undecodable file.
cv::Mat ReadImageFile(const std::filesystem::path& path, int flags, const std::string& where = "");

void WriteImage(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace trail::loop
