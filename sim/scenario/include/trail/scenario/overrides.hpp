#pragma once
/// Scenario keys varied and set from outside a scenario file: the varied
/// keys of a sweep's design or a data set's draws ({key, values} or {key,
/// range, steps}: the syntax of a sweep file's `parameters`), and scenario
/// files written as an include of another with some keys changed.

#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "trail/common/random.hpp"

namespace trail::scenario {

/// One varied key: a list of values (numbers or names), or a numeric range
/// sampled in `steps` even steps (grid) or uniformly (random design).
struct VariedKey {
  /// Dotted scenario key, e.g. light.sun_elevation_deg, or a list item's,
  /// e.g. lidars[1].max_range_m.
  std::string key;
  /// The values as YAML scalars (grid; or the range's steps).
  std::vector<std::string> values;
  bool has_range{false};
  double lo{0}, hi{0};
  int steps{5};
  /// Every value a number (a plot's x axis is numeric).
  bool numeric{true};
};

/// Reads `list` (a non-empty YAML list of {key, values} or {key, range,
/// steps} maps) of the file `path`, whose key it is (`list_key`, for the
/// messages: "parameters[2].range"). Throws common::InputError naming the
/// file, the line and the key. The keys themselves are checked when a
/// scenario is written with them (WriteOverrideScenario).
std::vector<VariedKey> ReadVariedKeys(const YAML::Node& list, const std::string& path, const std::string& list_key);

/// One random draw, a value per key in order: uniform within a range, or
/// one of the listed values with equal chance.
std::vector<std::string> DrawValues(const std::vector<VariedKey>& keys, common::Rng& rng);

/// A data set's vary file (`trailbed dataset --vary`): `vary:` a list of
/// varied keys, and `overrides:` (keys set in every world; YAML text of a
/// map, "" for none).
struct VaryFile {
  std::vector<VariedKey> keys;
  std::string overrides;
  std::string text;  ///< the file as read
};

/// Reads a vary file; throws common::InputError naming the file, the line
/// and the key. Seeds, populations, runs and expectations cannot be varied.
VaryFile ReadVaryFile(const std::string& path);

/// The value sets that check a vary file's keys against a scenario: every
/// range's low ends together, its high ends together, and each listed
/// value in turn (the others at their low ends).
std::vector<std::vector<std::string>> VaryCorners(const std::vector<VariedKey>& keys);

/// True when `text` is a finite number (its value in `*value`).
bool IsNumber(const std::string& text, double* value = nullptr);

/// Writes <dir>/<name>.yaml: an include of `base` with `overrides` (YAML
/// text of a map, may be empty), each (dotted key, scalar) of `keys` (a
/// key `list[i].rest` copies the base's list and changes item i), the
/// name and (when given) the seed — then also one world, that seed's
/// (`population`); loads it, so that a bad key is an error
/// (ScenarioError naming `origin`) before anything runs. Returns its path.
std::string WriteOverrideScenario(const std::string& base, const std::string& dir, const std::string& name,
                                  std::optional<std::uint64_t> seed,
                                  const std::vector<std::pair<std::string, std::string>>& keys,
                                  const std::string& overrides, const std::string& origin, const std::string& comment);

}  // namespace trail::scenario
