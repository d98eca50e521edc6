#pragma once
// Calibration files' opencv-matrix nodes, checked before OpenCV reads them:
// OpenCV allocates rows x cols as the file says (a crafted file asked for
// 48 GB), so the shape must be the one expected and the data that long.

#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <string>

#include "trail/common/validation.hpp"

namespace trail::tracker::detail {

inline bool MatrixOfSize(const cv::FileNode& node, int expected) {
  if (!node.isMap()) return false;
  const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
  if (!rows.isInt() || !cols.isInt() || !data.isSeq()) return false;
  const long long r = static_cast<int>(rows), c = static_cast<int>(cols);
  return r >= 1 && c >= 1 && r * c == expected && static_cast<long long>(data.size()) == expected;
}

// A calibration file is text of at most 1 MB: OpenCV's FileStorage parser
// hangs on some binary input (a NUL inside a directive, found by
// fuzz_calibration), so what is not text never reaches it.
inline void RequireCalibrationText(const std::string& path) {
  if (std::filesystem::file_size(path) > (1u << 20))
    throw common::InputError(path + ": a calibration file may hold at most 1 MB");
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char c : text)
    if (c == '\0' || (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\r' && c != '\t'))
      throw common::InputError(path + ": not a calibration file (it holds control characters; OpenCV YAML or JSON text expected)");
}

}  // namespace trail::tracker::detail
