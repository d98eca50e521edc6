#include "calibration_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "trail/common/validation.hpp"

namespace trail::tracker::detail {
namespace {

// Calibration files are shallow (a map of maps of lists); anything deeper
// is not one, and stops before it costs stack.
constexpr int kMaxDepth = 16;

// A plain YAML scalar as JSON: an integer, a number (YAML's .nan and .inf
// spellings included, as OpenCV writes them), else a string.
nlohmann::json ScalarValue(const std::string& text) {
  if (text.empty() || text == "~" || text == "null" || text == "Null" || text == "NULL") return nullptr;
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const long long i = std::strtoll(begin, &end, 10);
  if (end == begin + text.size() && errno != ERANGE) return i;
  errno = 0;
  const double d = std::strtod(begin, &end);
  if (end == begin + text.size() && errno != ERANGE && text.find_first_of("xXpP") == std::string::npos) return d;
  errno = 0;
  std::string lower = text;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == ".nan") return std::nan("");
  if (lower == ".inf" || lower == "+.inf") return HUGE_VAL;
  if (lower == "-.inf") return -HUGE_VAL;
  return text;
}

nlohmann::json FromYaml(const YAML::Node& node, const std::string& path, int depth) {
  if (depth > kMaxDepth) throw common::InputError(path + ": not a calibration file (nested too deep)");
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      nlohmann::json out = nlohmann::json::object();
      for (const auto& kv : node) {
        if (!kv.first.IsScalar()) throw common::InputError(path + ": not a calibration file (a key that is not a name)");
        out[kv.first.Scalar()] = FromYaml(kv.second, path, depth + 1);
      }
      return out;
    }
    case YAML::NodeType::Sequence: {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& item : node) out.push_back(FromYaml(item, path, depth + 1));
      return out;
    }
    case YAML::NodeType::Scalar:
      // A quoted scalar (tag "!") is a string whatever it spells.
      return node.Tag() == "!" ? nlohmann::json(node.Scalar()) : ScalarValue(node.Scalar());
    default:
      return nullptr;
  }
}

int Depth(const nlohmann::json& j, int depth) {
  if (depth > kMaxDepth) return depth;
  int deepest = depth;
  if (j.is_structured())
    for (const auto& item : j) deepest = std::max(deepest, Depth(item, depth + 1));
  return deepest;
}

}  // namespace

CalibrationFile::CalibrationFile(std::string path) : path_(std::move(path)) {
  if (!std::filesystem::is_regular_file(path_)) throw common::InputError(path_ + ": calibration file not found");
  if (std::filesystem::file_size(path_) > (1u << 20))
    throw common::InputError(path_ + ": a calibration file may hold at most 1 MB");
  std::ifstream in(path_, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char c : text)
    if (c == '\0' || (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\r' && c != '\t'))
      throw common::InputError(path_ + ": not a calibration file (it holds control characters; OpenCV YAML or JSON text expected)");
  if (std::filesystem::path(path_).extension() == ".json") {
    root_ = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (root_.is_discarded()) throw common::InputError(path_ + ": not well-formed JSON");
    if (Depth(root_, 0) > kMaxDepth) throw common::InputError(path_ + ": not a calibration file (nested too deep)");
  } else {
    // OpenCV's header is not YAML's (`%YAML 1.x`): blanked, keeping the lines.
    if (text.rfind("%YAML:", 0) == 0) text.replace(0, std::min(text.find('\n'), text.size()), "");
    try {
      root_ = FromYaml(YAML::Load(text), path_, 0);
    } catch (const YAML::Exception& e) {
      throw common::InputError(path_ + ": not well-formed YAML (line " + std::to_string(e.mark.line + 1) + ", column " +
                               std::to_string(e.mark.column + 1) + ": " + e.msg + ")");
    }
  }
  if (!root_.is_object()) throw common::InputError(path_ + ": a calibration file must be a map of keys to values");
}

const nlohmann::json& CalibrationFile::At(const nlohmann::json& map, const std::string& key) {
  static const nlohmann::json kNone;
  if (!map.is_object()) return kNone;
  const auto it = map.find(key);
  return it == map.end() ? kNone : *it;
}

int CalibrationFile::PositiveInt(const nlohmann::json& value, const std::string& name) const {
  if (!value.is_number_integer() || value.get<long long>() <= 0 || value.get<long long>() > 1000000)
    throw common::InputError(path_ + ": key '" + name + "' must be a positive integer");
  return static_cast<int>(value.get<long long>());
}

double CalibrationFile::Number(const nlohmann::json& value, const std::string& name) const {
  if (!value.is_number() || !std::isfinite(value.get<double>()))
    throw common::InputError(path_ + ": key '" + name + "' must be a number");
  return value.get<double>();
}

std::string CalibrationFile::Text(const nlohmann::json& value) {
  return value.is_string() ? value.get<std::string>() : std::string();
}

std::vector<double> CalibrationFile::List(const nlohmann::json& value, const std::string& name) const {
  std::vector<double> v;
  if (value.is_array())
    for (const auto& item : value)
      if (item.is_number() && std::isfinite(item.get<double>())) v.push_back(item.get<double>());
  if (v.empty() || v.size() != value.size())
    throw common::InputError(path_ + ": key '" + name + "' must be a list of numbers");
  return v;
}

std::vector<double> CalibrationFile::Matrix(const nlohmann::json& value, const std::string& name, int rows,
                                            int cols) const {
  const std::string shape = "a " + std::to_string(rows) + "x" + std::to_string(cols) + " opencv-matrix";
  if (value.is_null()) throw common::InputError(path_ + ": missing key '" + name + "' (" + shape + ")");
  const nlohmann::json &r = At(value, "rows"), &c = At(value, "cols"), &data = At(value, "data");
  // OpenCV writes a column vector as rows x 1; a row of the same numbers
  // is the same coefficients.
  const bool shaped = r.is_number_integer() && c.is_number_integer() &&
                      ((r.get<long long>() == rows && c.get<long long>() == cols) ||
                       (cols == 1 && r.get<long long>() == 1 && c.get<long long>() == rows));
  const std::string dt = Text(At(value, "dt"));
  const bool typed = dt.empty() || dt == "d" || dt == "f" || dt == "i" || dt == "u" || dt == "s" || dt == "c" ||
                     dt == "w";
  std::vector<double> v;
  if (shaped && typed && data.is_array() && data.size() == static_cast<size_t>(rows) * static_cast<size_t>(cols))
    for (const auto& item : data)
      if (item.is_number() && std::isfinite(item.get<double>())) v.push_back(item.get<double>());
  if (v.size() != static_cast<size_t>(rows) * static_cast<size_t>(cols) || v.empty())
    throw common::InputError(path_ + ": key '" + name + "' must be " + shape + " of finite numbers");
  return v;
}

}  // namespace trail::tracker::detail
