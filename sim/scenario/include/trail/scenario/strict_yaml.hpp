#pragma once
/// Strict reading of the bed's small YAML files (sweeps, tuning, log
/// manifests): every key known, every value of its type, errors naming the
/// file, the line and the key (common::InputError).

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "trail/common/files.hpp"
#include "trail/common/text.hpp"
#include "trail/common/validation.hpp"
#include "trail/specs/metrics.hpp"

namespace trail::scenario::strict {

// Whether `path` names a regular file (a folder), never throwing: a name
// too long or otherwise impossible is simply not a file.
inline bool IsFile(const std::string& path) {
  std::error_code ignored;
  return std::filesystem::is_regular_file(path, ignored);
}
inline bool IsFolder(const std::string& path) {
  std::error_code ignored;
  return std::filesystem::is_directory(path, ignored);
}

inline std::string Where(const std::string& file, const YAML::Node& n) {
  return n.Mark().line < 0 ? file : file + ":" + std::to_string(n.Mark().line + 1);
}

inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// How deep a bed's YAML file may nest maps and lists.
inline constexpr int kMaxYamlDepth = 32;
/// The largest YAML file the bed reads (yaml-cpp holds about 100 bytes a
/// node: a 4 MB file stays well under 1 GB).
inline constexpr std::uintmax_t kMaxYamlBytes = std::uintmax_t{4} << 20;

/// `text` (read from `source`) as one YAML document, refusing what would
/// otherwise be read silently or crash: text that is not UTF-8, a syntax
/// error, a second document, an empty file, a key given twice in a map, a
/// key that is not a name, a plain .inf/.nan (or 1e999) anywhere, nesting
/// deeper than kMaxYamlDepth. Each error names the file and line.
/// Also refuses text longer than kMaxYamlBytes.
YAML::Node LoadDocument(const std::string& text, const std::string& source);

/// The file as a map, read by LoadDocument.
inline YAML::Node LoadMap(const std::string& path, const char* what) {
  if (IsFolder(path)) throw common::InputError(path + ": is a folder, not a " + std::string(what) + " file");
  if (!IsFile(path)) throw common::InputError(path + ": " + what + " file not found");
  if (std::filesystem::file_size(path) > kMaxYamlBytes)
    throw common::InputError(path + ": a " + std::string(what) + " file may hold at most " +
                             std::to_string(kMaxYamlBytes >> 20) + " MB");
  const YAML::Node root = LoadDocument(Slurp(path), path);
  if (!root.IsMap()) throw common::InputError(path + ": a " + what + " file must be a map of keys to values");
  return root;
}

inline std::string JoinNames(const std::vector<std::string>& names) { return common::Join(names); }

inline void CheckKeys(const YAML::Node& map, const std::string& file, const std::string& prefix,
                      const std::vector<std::string>& known) {
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw common::InputError(Where(file, kv.first) + ": unknown key '" + prefix + key + "' (allowed: " + JoinNames(known) +
                          ")");
  }
}

template <class T>
T Scalar(const YAML::Node& n, const std::string& file, const std::string& key, const char* what) {
  if (!n.IsScalar()) throw common::InputError(Where(file, n) + ": key '" + key + "' must be " + what);
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw common::InputError(Where(file, n) + ": key '" + key + "': value '" + n.Scalar() + "' is not " + what);
  }
}

// The file's `name` (or, without one, the file's own name), which names
// output folders: one safe path component (common::IsSafeName).
inline std::string OutputName(const YAML::Node& root, const std::string& file) {
  const YAML::Node n = root["name"];
  const std::string name = n ? Scalar<std::string>(n, file, "name", "a string") : std::filesystem::path(file).stem().string();
  if (!common::IsSafeName(name))
    throw common::InputError(Where(file, n ? n : root) + ": name = '" + name + "' is invalid: " + common::kSafeNameRule +
                             (n ? "" : "; the file sets no name, so its own file name is used"));
  return name;
}

// A metric of the registry (specs::Metrics), by name.
inline specs::Metric Metric(const YAML::Node& n, const std::string& file, const std::string& key) {
  const std::string name = Scalar<std::string>(n, file, key, "a metric name");
  const std::optional<specs::Metric> metric = specs::ParseMetric(name);
  if (!metric) {
    std::vector<std::string> names;
    for (const specs::MetricInfo& m : specs::Metrics()) names.emplace_back(m.name);
    throw common::InputError(Where(file, n) + ": key '" + key + "': '" + name + "' is not one of: " + JoinNames(names));
  }
  return *metric;
}

// A non-empty list of scenario seeds.
inline std::vector<std::uint64_t> Seeds(const YAML::Node& s, const std::string& file) {
  if (!s.IsSequence() || s.size() == 0)
    throw common::InputError(Where(file, s) + ": key 'seeds' must be a non-empty list of scenario seeds");
  std::vector<std::uint64_t> seeds;
  for (const auto& n : s) seeds.push_back(Scalar<std::uint64_t>(n, file, "seeds", "a non-negative integer"));
  return seeds;
}

// `overrides`: a map of scenario keys, as YAML text.
inline std::string Overrides(const YAML::Node& n, const std::string& file) {
  if (!n.IsMap()) throw common::InputError(Where(file, n) + ": key 'overrides' must be a map of scenario keys");
  YAML::Emitter e;
  e << n;
  return e.c_str();
}

// A scenario file named relative to `file`, which must exist.
inline std::string ScenarioPath(const YAML::Node& n, const std::string& file, const std::string& key) {
  std::string path = Scalar<std::string>(n, file, key, "a file name");
  if (std::filesystem::path(path).is_relative())
    path = (std::filesystem::path(file).parent_path() / path).lexically_normal().string();
  if (!IsFile(path))
    throw common::InputError(Where(file, n) + ": key '" + key + "': file '" + path + "' not found");
  return path;
}

}  // namespace trail::scenario::strict
