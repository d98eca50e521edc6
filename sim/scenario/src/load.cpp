#include "trail/scenario/load.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <vector>

#include "keys.hpp"
#include "reader.hpp"
#include "trail/scenario/strict_yaml.hpp"
#include "trail/common/random.hpp"
#include "trail/worlds/world.hpp"

namespace trail::scenario {

// Defined in the generated default_scenario.cpp (scenarios/default.yaml).
extern const char* const kDefaultScenarioYaml;

using namespace detail;

namespace {

// One file of a scenario: its own keys, before its includes are merged in.
struct Document {
  YAML::Node root;
  std::string source;
};

YAML::Node LoadYaml(const std::string& text, const std::string& source) {
  const YAML::Node root = strict::LoadDocument(text, source);
  if (!root.IsMap()) throw InputError(source + ": a scenario must be a map of keys to values");
  return root;
}

std::string ReadText(const std::string& path, const std::string& what) {
  if (strict::IsFolder(path)) throw InputError(what + " is a folder, not a file");
  if (!strict::IsFile(path)) throw InputError(what + " not found");
  if (std::filesystem::file_size(path) > strict::kMaxYamlBytes)
    throw InputError(what + " is larger than the " + std::to_string(strict::kMaxYamlBytes >> 20) + " MB a scenario file may be");
  std::ifstream in(path);
  if (!in) throw InputError(what + " cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// `over` on top of `base`: maps merge key by key, anything else replaces.
YAML::Node Merge(const YAML::Node& base, const YAML::Node& over) {
  if (!base || base.IsNull()) return over;
  if (!over || over.IsNull()) return base;
  if (!base.IsMap() || !over.IsMap()) return over;
  YAML::Node merged(YAML::NodeType::Map);
  for (const auto& kv : base) merged[kv.first.as<std::string>()] = kv.second;
  for (const auto& kv : over) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& lookup = merged;  // a const lookup never inserts
    const YAML::Node existing = lookup[key];
    merged[key] = existing ? Merge(existing, kv.second) : kv.second;
  }
  return merged;
}

// The keys of one document read into a scenario (types and names checked,
// nothing validated yet).
Scenario ReadKeys(const YAML::Node& root, const std::string& source) {
  Scenario s;
  Reader top(root, "", source);
  DescribeScenario(top, s);
  top.Finish();
  return s;
}

// The document's own keys without `include`.
YAML::Node WithoutInclude(const YAML::Node& root) {
  if (!root || !root.IsMap() || !root["include"]) return root;
  YAML::Node own(YAML::NodeType::Map);
  for (const auto& kv : root)
    if (kv.first.as<std::string>() != "include") own[kv.first.as<std::string>()] = kv.second;
  return own;
}

// `root` (read from `source`) with its includes merged under it; every file
// read is checked on its own first, so that an error names its own file and
// line, and is appended to `docs`.
YAML::Node Resolve(const YAML::Node& root, const std::string& source, std::vector<std::string>& chain,
                   std::vector<Document>& docs) {
  const YAML::Node own = WithoutInclude(root);
  ReadKeys(own, source);
  docs.push_back({own, source});
  // A prop's mesh is named relative to the file that names it.
  const std::filesystem::path folder = std::filesystem::path(source).parent_path();
  if (const YAML::Node props = own && own.IsMap() && own["world"] && own["world"].IsMap() ? own["world"]["props"] : YAML::Node();
      props && props.IsSequence())
    for (YAML::Node prop : props)
      if (prop.IsMap() && prop["mesh"] && std::filesystem::path(prop["mesh"].Scalar()).is_relative())
        prop["mesh"] = (folder / prop["mesh"].Scalar()).lexically_normal().string();
  // So is a plugin.
  if (const YAML::Node rs = own && own.IsMap() ? own["robot_software"] : YAML::Node();
      rs && rs.IsMap() && rs["plugin"] && rs["plugin"].IsScalar() && !rs["plugin"].Scalar().empty() &&
      std::filesystem::path(rs["plugin"].Scalar()).is_relative()) {
    YAML::Node plugin = rs["plugin"];
    plugin = (folder / rs["plugin"].Scalar()).lexically_normal().string();
  }
  const YAML::Node& lookup = root;
  const YAML::Node include = root && root.IsMap() ? lookup["include"] : YAML::Node(YAML::NodeType::Undefined);
  if (!include) return own;
  std::vector<YAML::Node> names;
  if (include.IsScalar())
    names.push_back(include);
  else if (include.IsSequence())
    for (const auto& n : include) names.push_back(n);
  if (names.empty() || std::any_of(names.begin(), names.end(), [](const YAML::Node& n) { return !n.IsScalar(); }))
    throw InputError(Where(source, include) + ": key 'include' must be a scenario file or a list of them");
  YAML::Node merged;
  for (const YAML::Node& name : names) {
    const std::string path = (folder / name.Scalar()).lexically_normal().string();
    if (std::find(chain.begin(), chain.end(), path) != chain.end())
      throw InputError(Where(source, name) + ": key 'include': '" + name.Scalar() + "' includes itself (through " +
                          Join(chain) + ")");
    const std::string what = Where(source, name) + ": key 'include': scenario file '" + name.Scalar() + "'";
    if (!strict::IsFile(path)) throw InputError(what + " not found (looked for " + path + ")");
    const std::string text = ReadText(path, what);
    chain.push_back(path);
    merged = Merge(merged, Resolve(LoadYaml(text, path), path, chain, docs));
    chain.pop_back();
  }
  return Merge(merged, own);
}

// The node at `path` ("world.trail.length_m", "lidars[1].rate_hz") under
// `node`, or an undefined one. Each step makes a new handle: assigning one
// YAML::Node to another would rebind the tree's own node.
YAML::Node NodeAt(const YAML::Node& node, const std::string& path, size_t i = 0) {
  while (i < path.size() && path[i] == '.') ++i;
  if (i >= path.size()) return node;
  if (path[i] == '[') {
    const size_t close = path.find(']', i);
    if (close == std::string::npos || !node.IsSequence()) return YAML::Node(YAML::NodeType::Undefined);
    const size_t index = std::strtoul(path.c_str() + i + 1, nullptr, 10);
    if (index >= node.size()) return YAML::Node(YAML::NodeType::Undefined);
    return NodeAt(node[index], path, close + 1);
  }
  const size_t end = path.find_first_of(".[", i);
  const std::string key = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
  if (!node.IsMap() || !node[key]) return YAML::Node(YAML::NodeType::Undefined);
  return NodeAt(node[key], path, end == std::string::npos ? path.size() : end);
}

// Where the key path of a validation error ("camera.width",
// "lidars[1].rate_hz") is set: the nearest file that sets it, with its
// line; `fallback` when no file does.
std::string KeyLocation(const std::string& path, const std::vector<Document>& docs, const std::string& fallback) {
  for (const Document& doc : docs)
    if (const YAML::Node node = NodeAt(doc.root, path); node.IsDefined()) return Where(doc.source, node);
  return fallback;
}

Scenario ParseDocument(const YAML::Node& root, const std::string& source, bool name_from_file) {
  std::vector<std::string> chain{std::filesystem::path(source).lexically_normal().string()};
  std::vector<Document> docs;
  const YAML::Node merged = Resolve(root, source, chain, docs);
  Scenario s = ReadKeys(merged, source);
  for (const Document& d : docs) s.files.push_back(d.source);
  if (name_from_file && !(root && root.IsMap() && root["name"])) s.name = std::filesystem::path(source).stem().string();
  // Streams not given a seed of their own derive theirs from the scenario's.
  auto has = [&merged](const std::string& key) { return NodeAt(merged, key).IsDefined(); };
  if (!has("world.seed")) s.world.seed = s.seed;
  if (!has("population.first_seed")) s.population.first_seed = s.seed;
  if (!has("tracker.seed")) s.tracker.seed = common::StreamSeed(s.seed, "tracker");
  if (!has("tracker.arc.seed")) s.arc_tracker.seed = common::StreamSeed(s.seed, "tracker/arc");
  if (!has("tracker.kinect.seed")) s.kinect_tracker.seed = common::StreamSeed(s.seed, "tracker/kinect");
  try {
    s.Validate();
    // What sizes the world's memory, found before anything runs.
    common::Within("world", [&] { worlds::World::RequireBoundedSize(s.world); });
  } catch (const common::ValidationError& e) {
    throw InputError(KeyLocation(e.key(), docs, source) + ": " + e.what());
  }
  return s;
}

}  // namespace

Scenario ParseScenario(const std::string& yaml_text, const std::string& source) {
  return ParseDocument(LoadYaml(yaml_text, source), source, false);
}

std::string ResolvedScenarioYaml(const std::string& path) {
  const std::string text = ReadText(path, path + ": scenario file");
  std::vector<std::string> chain{std::filesystem::path(path).lexically_normal().string()};
  std::vector<Document> docs;
  YAML::Node merged = Resolve(LoadYaml(text, path), path, chain, docs);
  if (merged && merged.IsMap() && merged["world"] && merged["world"].IsMap() && merged["world"]["props"] &&
      merged["world"]["props"].IsSequence())
    for (YAML::Node prop : merged["world"]["props"])
      if (prop.IsMap() && prop["mesh"]) prop["mesh"] = std::filesystem::absolute(prop["mesh"].Scalar()).string();
  if (merged && merged.IsMap() && merged["robot_software"] && merged["robot_software"].IsMap() &&
      merged["robot_software"]["plugin"] && !merged["robot_software"]["plugin"].Scalar().empty())
    merged["robot_software"]["plugin"] = std::filesystem::absolute(merged["robot_software"]["plugin"].Scalar()).string();
  YAML::Emitter e;
  e << merged;
  return e.c_str();
}

Scenario LoadPopulationWorld(const std::string& path, std::uint64_t seed) {
  const std::string name = LoadScenario(path).name + ".w" + std::to_string(seed);
  const std::filesystem::path file = std::filesystem::absolute(path).lexically_normal();
  YAML::Node root(YAML::NodeType::Map);
  root["include"] = file.string();
  root["name"] = name;
  root["seed"] = seed;
  root["world"]["seed"] = seed;
  root["population"]["worlds"] = 1;
  root["population"]["first_seed"] = seed;
  YAML::Emitter e;
  e << root;
  return ParseScenario(e.c_str(), (file.parent_path() / (name + ".yaml")).string());
}

Scenario LoadScenario(const std::string& path) {
  const std::string text = ReadText(path, path + ": scenario file");
  Scenario s = ParseDocument(LoadYaml(text, path), path, true);
  // A prop's mesh (named relative to the file that names it) must exist.
  for (size_t i = 0; i < s.world.props.size(); ++i)
    if (!strict::IsFile(s.world.props[i].mesh))
      throw InputError(path + ": key 'world.props[" + std::to_string(i) + "].mesh': mesh file '" +
                          s.world.props[i].mesh + "' not found");
  if (!s.robot_software.plugin.empty() && !strict::IsFile(s.robot_software.plugin))
    throw InputError(path + ": key 'robot_software.plugin': plugin library '" + s.robot_software.plugin +
                     "' not found");
  return s;
}

const std::string& DefaultScenarioText() {
  static const std::string text(kDefaultScenarioYaml);
  return text;
}

Scenario DefaultScenario() { return ParseScenario(DefaultScenarioText(), "<embedded scenarios/default.yaml>"); }

}  // namespace trail::scenario
