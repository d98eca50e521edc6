#include "trail/scenario/overrides.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "trail/common/output.hpp"
#include "trail/common/text.hpp"
#include "trail/common/validation.hpp"
#include "trail/scenario/load.hpp"
#include "trail/scenario/strict_yaml.hpp"

namespace trail::scenario {

namespace fs = std::filesystem;
using common::WriteFileAtomically;
using strict::CheckKeys;
using strict::Scalar;

bool IsNumber(const std::string& text, double* value) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) return false;
  if (value) *value = v;
  return true;
}

namespace {

// Sets `key` (dotted) to the node `value` in the YAML map `root`.
void SetNode(YAML::Node root, const std::string& key, const YAML::Node& value) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  // (reset() rebinds a node; assigning one would overwrite what it refers to.)
  YAML::Node node;
  node.reset(root);
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!node[parts[i]] || !node[parts[i]].IsMap()) node[parts[i]] = YAML::Node(YAML::NodeType::Map);
    YAML::Node child = node[parts[i]];
    node.reset(child);
  }
  node[parts.back()] = value;
}

// The node at dotted `key` of `root`, or an undefined node.
YAML::Node Lookup(const YAML::Node& root, const std::string& key) {
  std::stringstream ss(key);
  YAML::Node node;
  node.reset(root);
  for (std::string p; std::getline(ss, p, '.');) {
    const YAML::Node& lookup = node;  // a const lookup never inserts
    if (!node.IsMap() || !lookup[p]) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node child = lookup[p];
    node.reset(child);
  }
  return node;
}

// Sets `key` (dotted) to the scalar `value` in the YAML map `root`.
void SetKey(YAML::Node root, const std::string& key, const std::string& value) {
  SetNode(root, key, YAML::Load(value));  // a number stays a number, a name a string
}

}  // namespace

std::vector<VariedKey> ReadVariedKeys(const YAML::Node& list, const std::string& path, const std::string& list_key) {
  const YAML::Node& params = list;
  std::vector<VariedKey> keys;
  for (size_t i = 0; i < params.size(); ++i) {
    const YAML::Node p = params[i];
    const std::string item = list_key + "[" + std::to_string(i) + "]";
    if (!p.IsMap()) throw common::InputError(strict::Where(path, p) + ": key '" + item + "' must be a map {key, values} or {key, range, steps}");
    CheckKeys(p, path, item + ".", {"key", "values", "range", "steps"});
    VariedKey sp;
    if (!p["key"]) throw common::InputError(strict::Where(path, p) + ": key '" + item + ".key' is required (a scenario key)");
    sp.key = Scalar<std::string>(p["key"], path, item + ".key", "a dotted scenario key");
    if (sp.key == "seed" || sp.key == "name" || sp.key == "include")
      throw common::InputError(strict::Where(path, p["key"]) + ": key '" + item + ".key': '" + sp.key +
                          "' cannot be varied (the seeds have their own key)");
    if (p["values"] && p["range"])
      throw common::InputError(strict::Where(path, p) + ": key '" + item + "' has both values and range: give one");
    if (p["values"]) {
      const YAML::Node v = p["values"];
      if (!v.IsSequence() || v.size() == 0)
        throw common::InputError(strict::Where(path, v) + ": key '" + item + ".values' must be a non-empty list");
      for (const auto& n : v) sp.values.push_back(Scalar<std::string>(n, path, item + ".values", "a number or a name"));
    } else if (p["range"]) {
      const YAML::Node r = p["range"];
      if (!r.IsSequence() || r.size() != 2)
        throw common::InputError(strict::Where(path, r) + ": key '" + item + ".range' must be [low, high]");
      sp.has_range = true;
      sp.lo = Scalar<double>(r[0], path, item + ".range", "a number");
      sp.hi = Scalar<double>(r[1], path, item + ".range", "a number");
      if (!(sp.lo < sp.hi)) throw common::InputError(strict::Where(path, r) + ": key '" + item + ".range': low must be below high");
      if (p["steps"]) sp.steps = Scalar<int>(p["steps"], path, item + ".steps", "an integer");
      if (sp.steps < 2 || sp.steps > 1000)
        throw common::InputError(strict::Where(path, p["steps"] ? p["steps"] : p) + ": key '" + item + ".steps' must be in [2, 1000]");
      for (int k = 0; k < sp.steps; ++k) sp.values.push_back(common::Label(sp.lo + (sp.hi - sp.lo) * k / (sp.steps - 1)));
    } else {
      throw common::InputError(strict::Where(path, p) + ": key '" + item + "' needs values or range");
    }
    sp.numeric = std::all_of(sp.values.begin(), sp.values.end(), [](const std::string& v) { return IsNumber(v); });
    keys.push_back(sp);
  }
  return keys;
}

VaryFile ReadVaryFile(const std::string& path) {
  VaryFile v;
  const YAML::Node root = strict::LoadMap(path, "vary");
  CheckKeys(root, path, "", {"vary", "overrides"});
  const YAML::Node list = root["vary"];
  if (!list || !list.IsSequence() || list.size() == 0)
    throw common::InputError(strict::Where(path, list ? list : root) +
                             ": key 'vary' must be a non-empty list of {key, values} or {key, range}");
  v.keys = ReadVariedKeys(list, path, "vary");
  for (size_t i = 0; i < v.keys.size(); ++i) {
    const std::string& key = v.keys[i].key;
    if (key == "world.seed" || key.rfind("population", 0) == 0 || key.rfind("run.", 0) == 0 ||
        key.rfind("expect", 0) == 0)
      throw common::InputError(path + ": key 'vary[" + std::to_string(i) + "].key': '" + key +
                               "' cannot be varied (the worlds' seeds come from --seed; runs and expectations "
                               "play no part in a data set)");
  }
  if (root["overrides"]) v.overrides = strict::Overrides(root["overrides"], path);
  v.text = strict::Slurp(path);
  return v;
}

std::vector<std::vector<std::string>> VaryCorners(const std::vector<VariedKey>& keys) {
  std::vector<std::string> lo, hi;
  for (const VariedKey& k : keys) {
    lo.push_back(k.has_range ? common::Label(k.lo) : k.values.front());
    hi.push_back(k.has_range ? common::Label(k.hi) : k.values.back());
  }
  std::vector<std::vector<std::string>> corners{lo, hi};
  for (size_t i = 0; i < keys.size(); ++i)
    if (!keys[i].has_range)
      for (const std::string& value : keys[i].values) {
        corners.push_back(lo);
        corners.back()[i] = value;
      }
  return corners;
}

std::vector<std::string> DrawValues(const std::vector<VariedKey>& keys, common::Rng& rng) {
  std::vector<std::string> point;
  for (const VariedKey& p : keys) {
    if (p.has_range)
      point.push_back(common::Label(rng.Uniform(p.lo, p.hi)));
    else
      point.push_back(p.values[static_cast<size_t>(rng.Bits() % p.values.size())]);
  }
  return point;
}

std::string WriteOverrideScenario(const std::string& base, const std::string& dir, const std::string& name,
                                  std::optional<std::uint64_t> seed,
                                  const std::vector<std::pair<std::string, std::string>>& keys,
                                  const std::string& overrides, const std::string& origin, const std::string& comment) {
  fs::create_directories(dir);
  YAML::Node root = overrides.empty() ? YAML::Node(YAML::NodeType::Map) : YAML::Load(overrides);
  std::optional<YAML::Node> resolved;  // the base with its includes, read when a key names a list item
  for (const auto& [key, value] : keys) {
    const size_t open = key.find('[');
    if (open == std::string::npos) {
      SetKey(root, key, value);
      continue;
    }
    // `list[i].rest`: an include replaces a list whole, so the override
    // carries the base's list (or its own) with item i changed.
    const size_t close = key.find(']', open);
    const std::string list_key = key.substr(0, open);
    const std::string rest = close != std::string::npos && close + 2 <= key.size() ? key.substr(close + 2) : "";
    const long index = std::strtol(key.c_str() + open + 1, nullptr, 10);
    if (!resolved) resolved = YAML::Load(ResolvedScenarioYaml(base));
    YAML::Node list = Lookup(root, list_key);
    if (!list || !list.IsSequence()) list = YAML::Clone(Lookup(*resolved, list_key));
    if (close == std::string::npos || rest.empty() || !list.IsSequence() || index < 0 ||
        index >= static_cast<long>(list.size()))
      throw common::InputError(origin + ": key '" + key + "': the scenario " + base + " has no item " +
                          std::to_string(index) + " in '" + list_key + "' (a list key is written list[i].key)");
    YAML::Node item = list[static_cast<size_t>(index)];
    SetKey(item, rest, value);
    SetNode(root, list_key, list);
  }
  root["name"] = name;
  if (seed) {
    // One world, this seed's: a run of a sweep, a tuning or a suite's
    // population is never a population itself.
    root["seed"] = *seed;
    SetKey(root, "population.worlds", "1");
    SetKey(root, "population.first_seed", std::to_string(*seed));
  }
  root.SetStyle(YAML::EmitterStyle::Block);  // its keys follow the include line
  YAML::Emitter e;
  e << root;
  const fs::path file = fs::path(dir) / (name + ".yaml");
  const std::string include = fs::relative(fs::absolute(base), fs::absolute(dir)).string();
  WriteFileAtomically(file, "# " + comment + "\ninclude: " + include + "\n" + e.c_str() + "\n");
  try {
    LoadScenario(file.string());
  } catch (const common::InputError& err) {
    // The written file's name and line say nothing to the user (it may be
    // a scratch file): the scenario it includes and the keys set do.
    std::string why = err.what();
    const std::string written = file.string();
    if (why.rfind(written, 0) == 0) {
      size_t at = written.size();
      if (at < why.size() && why[at] == ':') {
        ++at;
        while (at < why.size() && std::isdigit(static_cast<unsigned char>(why[at]))) ++at;
        if (at < why.size() && why[at] == ':') ++at;
        while (at < why.size() && why[at] == ' ') ++at;
      }
      why = why.substr(at);
    }
    std::string set;
    for (const auto& [key, value] : keys) set += (set.empty() ? "" : ", ") + key + "=" + value;
    throw common::InputError(origin + ": " + base + (set.empty() ? std::string() : " with " + set) +
                             " is not a valid scenario: " + why);
  }
  return file.string();
}

}  // namespace trail::scenario
