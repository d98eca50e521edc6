#pragma once
// Calibration files as OpenCV's FileStorage writes them (YAML 1.0 under a
// `%YAML:1.0` line, matrices as `!!opencv-matrix` maps; or JSON, matrices
// as maps with "type_id": "opencv-matrix"), read with yaml-cpp and
// nlohmann rather than with FileStorage: FileStorage's own parser never
// returns on some malformed text (fuzz_calibration found three such
// inputs, each a different path through it), and it allocates rows x cols
// as a file says before checking the data. Both formats are read into one
// JSON tree, so every key is checked the same way whatever the format.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace trail::tracker::detail {

class CalibrationFile {
 public:
  /// Reads `path` (.json: JSON; anything else: YAML): at most 1 MB of
  /// text without control characters, a map at the top. Throws
  /// common::InputError naming the file (and for YAML the line).
  explicit CalibrationFile(std::string path);

  const std::string& path() const { return path_; }
  const nlohmann::json& root() const { return root_; }

  /// The value at `key` of `map` (null when missing or `map` is no map).
  static const nlohmann::json& At(const nlohmann::json& map, const std::string& key);

  /// A positive integer; throws InputError naming the file and `name`.
  int PositiveInt(const nlohmann::json& value, const std::string& name) const;
  /// A finite number (an integer too).
  double Number(const nlohmann::json& value, const std::string& name) const;
  /// A string, or "" when `value` is none.
  static std::string Text(const nlohmann::json& value);
  /// A non-empty list of finite numbers.
  std::vector<double> List(const nlohmann::json& value, const std::string& name) const;
  /// An opencv-matrix map of rows x cols numbers (rows, cols, data; dt as
  /// OpenCV writes it), row by row.
  std::vector<double> Matrix(const nlohmann::json& value, const std::string& name, int rows, int cols) const;

 private:
  std::string path_;
  nlohmann::json root_;
};

}  // namespace trail::tracker::detail
