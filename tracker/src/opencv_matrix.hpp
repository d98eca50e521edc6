#pragma once
// Calibration files' opencv-matrix nodes, checked before OpenCV reads them:
// OpenCV allocates rows x cols as the file says (a crafted file asked for
// 48 GB), so the shape must be the one expected and the data that long.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <yaml-cpp/yaml.h>

#include "trail/common/validation.hpp"

namespace trail::tracker::detail {

inline bool MatrixOfSize(const cv::FileNode& node, int expected) {
  if (!node.isMap()) return false;
  const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
  if (!rows.isInt() || !cols.isInt() || !data.isSeq()) return false;
  const long long r = static_cast<int>(rows), c = static_cast<int>(cols);
  return r >= 1 && c >= 1 && r * c == expected && static_cast<long long>(data.size()) == expected;
}

// A calibration file is well-formed text of at most 1 MB before OpenCV's
// FileStorage parser sees it: that parser hangs on some binary input (a NUL
// inside a directive) and on some malformed YAML (a mapping begun on the
// `---` line, then a line that is neither key nor item, then a `-`), both
// found by fuzz_calibration. So control characters are refused, and the
// text must parse as YAML (yaml-cpp, OpenCV's `%YAML:1.0` header line set
// aside) or as JSON (nlohmann) first; yaml-cpp's message names the line.
inline void RequireCalibrationText(const std::string& path) {
  if (std::filesystem::file_size(path) > (1u << 20))
    throw common::InputError(path + ": a calibration file may hold at most 1 MB");
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char c : text)
    if (c == '\0' || (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\r' && c != '\t'))
      throw common::InputError(path + ": not a calibration file (it holds control characters; OpenCV YAML or JSON text expected)");
  if (std::filesystem::path(path).extension() == ".json") {
    if (!nlohmann::json::accept(text)) throw common::InputError(path + ": not well-formed JSON");
    return;
  }
  // OpenCV's header is not YAML's (`%YAML 1.x`): blanked, keeping the lines.
  if (text.rfind("%YAML:", 0) == 0) text.replace(0, std::min(text.find('\n'), text.size()), "");
  try {
    (void)YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw common::InputError(path + ": not well-formed YAML (line " + std::to_string(e.mark.line + 1) + ", column " +
                             std::to_string(e.mark.column + 1) + ": " + e.msg + ")");
  }
}

}  // namespace trail::tracker::detail
