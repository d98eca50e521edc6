#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "trail/scenario/load.hpp"

namespace trail::scenario {
using namespace trail::specs;

namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseScenario(yaml, "test.yaml");
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "";
}

bool Contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(Scenario, EmbeddedDefaultIsTheFileInScenarios) {
  std::ifstream in(std::string(TRAIL_SOURCE_DIR) + "/scenarios/default.yaml");
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), DefaultScenarioText());
  const Scenario s = DefaultScenario();
  EXPECT_EQ(s.name, "default");
  EXPECT_EQ(s.camera.width, 320);
  EXPECT_DOUBLE_EQ(s.planner.speed_mps, 0.75);
}

TEST(Scenario, ValuesOverrideDefaults) {
  const Scenario s = ParseScenario("seed: 9\nworld: {trail: {length_m: 120}}\ncamera: {pitch_deg: 12}\n", "x");
  EXPECT_EQ(s.seed, 9u);
  EXPECT_EQ(s.world.seed, 9u);  // derived from the scenario seed
  EXPECT_DOUBLE_EQ(s.world.trail.length_m, 120);
  EXPECT_DOUBLE_EQ(s.camera.pitch_deg, 12);
  EXPECT_DOUBLE_EQ(s.camera.hfov_deg, CameraSpec{}.hfov_deg);
}

TEST(Scenario, UnknownKeyNamesFileLineKeyAndAllowedKeys) {
  const std::string e = ErrorOf("world:\n  trail:\n    widht_mean_m: 1\n");
  EXPECT_TRUE(Contains(e, "test.yaml:3")) << e;
  EXPECT_TRUE(Contains(e, "unknown key 'world.trail.widht_mean_m'")) << e;
  EXPECT_TRUE(Contains(e, "width_mean_m")) << e;  // among the allowed keys
}

TEST(Scenario, WrongTypeNamesKeyAndValue) {
  const std::string e = ErrorOf("camera:\n  width: wide\n");
  EXPECT_TRUE(Contains(e, "test.yaml:2")) << e;
  EXPECT_TRUE(Contains(e, "camera.width")) << e;
  EXPECT_TRUE(Contains(e, "'wide'")) << e;
  const std::string f = ErrorOf("camera:\n  position_m: [1, 2]\n");
  EXPECT_TRUE(Contains(f, "list of 3 numbers")) << f;
  const std::string g = ErrorOf("tracker:\n  prior: {kind: normal}\n");
  EXPECT_TRUE(Contains(g, "one of: uniform, gaussian")) << g;
}

TEST(Scenario, TheArcTrackerIsChosenAndCheckedByKey) {
  const Scenario s = ParseScenario(
      "fisheye: {enabled: true}\ntracker:\n  kind: arc\n  arc: {particles: 120, d_max: 4, limits: {w_max: 3}}\n",
      "test.yaml");
  EXPECT_EQ(s.tracker_kind, TrackerKind::kArc);
  EXPECT_EQ(s.arc_tracker.particles, 120);
  EXPECT_EQ(s.arc_tracker.d_max, 4.0);
  EXPECT_EQ(s.arc_tracker.limits.w_max, 3.0);
  // Its stream derives from the scenario's seed unless given.
  EXPECT_NE(s.arc_tracker.seed, tracker::ArcTrackerOptions{}.seed);
  const std::string kind = ErrorOf("tracker: {kind: snake}\n");
  EXPECT_TRUE(Contains(kind, "tracker.kind")) << kind;
  EXPECT_TRUE(Contains(kind, "one of: triangle, arc")) << kind;
  const std::string lens = ErrorOf("tracker: {kind: arc}\n");
  EXPECT_TRUE(Contains(lens, "fisheye.enabled")) << lens;
  const std::string range = ErrorOf("fisheye: {enabled: true}\ntracker: {kind: arc, arc: {d_min: 7}}\n");
  EXPECT_TRUE(Contains(range, "tracker.arc.d_min")) << range;
  const std::string limit = ErrorOf("fisheye: {enabled: true}\ntracker: {arc: {limits: {kappa_max: 2}}}\n");
  EXPECT_TRUE(Contains(limit, "tracker.arc.limits.kappa_max")) << limit;
  const std::string texton = ErrorOf("tracker: {arc: {textons: {k: 1}}}\n");
  EXPECT_TRUE(Contains(texton, "tracker.arc.textons.k")) << texton;
}

TEST(Scenario, OutOfRangeValueNamesKeyValueAndRule) {
  const std::string e = ErrorOf("world:\n  trail:\n    width_mean_m: -1\n");
  EXPECT_TRUE(Contains(e, "test.yaml")) << e;
  EXPECT_TRUE(Contains(e, "world.trail.width_mean_m")) << e;
  EXPECT_TRUE(Contains(e, "-1")) << e;
  EXPECT_TRUE(Contains(e, "must be")) << e;
  EXPECT_TRUE(Contains(ErrorOf("camera: {rate_hz: 7}\n"), "must divide run.physics_rate_hz"));
  EXPECT_TRUE(Contains(ErrorOf("run: {command_latency_s: 0.0123}\n"), "run.command_latency_s"));
}

TEST(Scenario, SectionsSeasonAndMaterials) {
  const Scenario s = ParseScenario(
      "world:\n  season: winter\n  sections:\n    - {type: forest, length_m: 50}\n"
      "    - {type: park, length_m: 60, material: gravel}\n",
      "x");
  EXPECT_EQ(s.world.season, worlds::Season::kWinter);
  ASSERT_EQ(s.world.sections.size(), 2u);
  EXPECT_EQ(s.world.sections[0].type, worlds::SectionType::kForest);
  EXPECT_FALSE(s.world.sections[0].material.has_value());
  EXPECT_EQ(*s.world.sections[1].material, worlds::Material::kGravel);
  const std::string e = ErrorOf("world:\n  sections:\n    - {type: jungle, length_m: 5}\n");
  EXPECT_TRUE(Contains(e, "world.sections[0].type")) << e;
  EXPECT_TRUE(Contains(e, "'jungle'")) << e;
  EXPECT_TRUE(Contains(e, "field, mixed, forest, campus, park")) << e;
  const std::string m = ErrorOf("world:\n  sections:\n    - {type: field, material: lava}\n");
  EXPECT_TRUE(Contains(m, "dirt, gravel, asphalt, leaf_litter, snow")) << m;
  EXPECT_TRUE(Contains(ErrorOf("world:\n  sections:\n    - {length_m: 5}\n"), "type' is required"));
  EXPECT_TRUE(Contains(ErrorOf("world:\n  sections:\n    - {type: field, lenght_m: 5}\n"),
                       "unknown key 'world.sections[0].lenght_m'"));
  EXPECT_TRUE(Contains(ErrorOf("world: {season: autumn}\n"), "one of: summer, winter, spring"));
}

TEST(Scenario, BrokenYamlAndMissingFile) {
  const std::string e = ErrorOf("world: [unclosed\n");
  EXPECT_TRUE(Contains(e, "YAML syntax error")) << e;
  EXPECT_TRUE(Contains(ErrorOf("- just\n- a list\n"), "must be a map"));
  try {
    LoadScenario("no/such/scenario.yaml");
    FAIL();
  } catch (const common::InputError& err) {
    EXPECT_TRUE(Contains(err.what(), "no/such/scenario.yaml: scenario file not found")) << err.what();
  }
}

}  // namespace
}  // namespace trail::scenario

namespace trail::scenario {
using namespace trail::specs;
namespace {

TEST(Scenario, VegetationObstaclesBridgeAndPropsKeys) {
  const Scenario s = ParseScenario(R"(
world:
  trail: {length_m: 300, sharp_turns_per_km: 5, puddles_per_km: 1}
  vegetation:
    forest: {trees_per_ha: 300, tree_clearance_m: 2}
    grass_band_m: 8
  bridge: {length_m: 40, width_m: 2.2}
  obstacle_scatter: {per_km: 3}
  obstacles:
    - {type: branch, s_m: 50}
    - {type: rock, s_m: 80, lateral_m: 1.5, scale: 0.8}
)", "x.yaml");
  EXPECT_DOUBLE_EQ(s.world.trail.sharp_turns_per_km, 5);
  EXPECT_DOUBLE_EQ(s.world.vegetation.forest.trees_per_ha, 300);
  EXPECT_DOUBLE_EQ(s.world.vegetation.forest.tree_clearance_m, 2);
  EXPECT_DOUBLE_EQ(s.world.vegetation.mixed.trees_per_ha, worlds::VegetationSpecs{}.mixed.trees_per_ha);
  EXPECT_DOUBLE_EQ(s.world.vegetation.grass_band_m, 8);
  EXPECT_DOUBLE_EQ(s.world.bridge.width_m, 2.2);
  EXPECT_DOUBLE_EQ(s.world.obstacle_scatter.per_km, 3);
  ASSERT_EQ(s.world.obstacles.size(), 2u);
  EXPECT_EQ(s.world.obstacles[0].type, worlds::ObstacleType::kBranch);
  EXPECT_DOUBLE_EQ(s.world.obstacles[0].yaw_deg, 90);  // across the trail unless told
  EXPECT_DOUBLE_EQ(s.world.obstacles[1].lateral_m, 1.5);
}

TEST(Scenario, BadObjectKeysAreNamedWithAllowedValues) {
  std::string e = ErrorOf("world:\n  obstacles:\n    - {type: boulder, s_m: 5}\n");
  EXPECT_TRUE(Contains(e, "test.yaml:3")) << e;
  EXPECT_TRUE(Contains(e, "world.obstacles[0].type")) << e;
  EXPECT_TRUE(Contains(e, "rock, log, branch, split_log")) << e;
  e = ErrorOf("world:\n  obstacles:\n    - {s_m: 5}\n");
  EXPECT_TRUE(Contains(e, "world.obstacles[0].type' is required")) << e;
  e = ErrorOf("world:\n  vegetation:\n    jungle: {trees_per_ha: 5}\n");
  EXPECT_TRUE(Contains(e, "unknown key 'world.vegetation.jungle'")) << e;
  EXPECT_TRUE(Contains(e, "field, mixed, forest, campus, park")) << e;
  e = ErrorOf("world:\n  vegetation:\n    field: {trees_per_ha: 99999}\n");
  EXPECT_TRUE(Contains(e, "world.vegetation.field.trees_per_ha = 99999")) << e;
  e = ErrorOf("world:\n  props:\n    - {s_m: 3}\n");
  EXPECT_TRUE(Contains(e, "world.props[0].mesh' is required")) << e;
}

TEST(Scenario, PropMeshesResolveAgainstTheScenarioFile) {
  const std::filesystem::path dir = std::filesystem::path(TRAIL_BINARY_DIR) / "test_out" / "trailbed_props";
  std::filesystem::create_directories(dir / "meshes");
  std::ofstream(dir / "meshes" / "cairn.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 1\nf 1 2 3\n";
  std::ofstream(dir / "ok.yaml") << "world:\n  props:\n    - {mesh: meshes/cairn.obj, s_m: 20, lateral_m: 2}\n";
  const Scenario s = LoadScenario((dir / "ok.yaml").string());
  ASSERT_EQ(s.world.props.size(), 1u);
  EXPECT_EQ(s.world.props[0].mesh, (dir / "meshes" / "cairn.obj").lexically_normal().string());
  std::ofstream(dir / "bad.yaml") << "world:\n  props:\n    - {mesh: meshes/nothing.obj, s_m: 20}\n";
  try {
    LoadScenario((dir / "bad.yaml").string());
    ADD_FAILURE() << "a missing prop mesh loaded";
  } catch (const common::InputError& e) {
    EXPECT_TRUE(Contains(e.what(), "world.props[0].mesh")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "nothing.obj")) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trail::scenario

namespace trail::scenario {
using namespace trail::specs;
namespace {

TEST(Scenario, LidarsStartFromTheirModelAndTakeOverrides) {
  const Scenario s = ParseScenario(
      "lidars:\n"
      "  - {model: sick_lms291, step_deg: 0.5}\n"
      "  - {model: hokuyo_urg04lx, name: ground, position_m: [0.7, 0, 0.4]}\n",
      "x");
  ASSERT_EQ(s.lidars.size(), 2u);
  EXPECT_EQ(s.lidars[0].name, "sick");
  EXPECT_EQ(s.lidars[0].beams(), 361);
  EXPECT_DOUBLE_EQ(s.lidars[0].max_range_m, 8.0);
  EXPECT_EQ(s.lidars[1].name, "ground");
  EXPECT_DOUBLE_EQ(s.lidars[1].fov_deg, 240.0);
  EXPECT_DOUBLE_EQ(s.lidars[1].position_m.x(), 0.7);
  EXPECT_TRUE(DefaultScenario().lidars.size() >= 2);
}

TEST(Scenario, BadLidarsAreNamed) {
  auto error = [](const std::string& yaml) {
    try {
      ParseScenario(yaml, "rig.yaml");
    } catch (const common::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string model = error("lidars: [{model: velodyne}]\n");
  EXPECT_NE(model.find("rig.yaml:1"), std::string::npos) << model;
  EXPECT_NE(model.find("sick_lms291, hokuyo_urg04lx"), std::string::npos) << model;
  const std::string range = error("lidars: [{model: sick_lms291, max_range_m: 500}]\n");
  EXPECT_NE(range.find("lidars[0].max_range_m"), std::string::npos) << range;
  const std::string twice = error("lidars: [{model: sick_lms291}, {model: sick_lms291}]\n");
  EXPECT_NE(twice.find("lidars[1].name"), std::string::npos) << twice;
  const std::string missing = error("lidars: [{name: front}]\n");
  EXPECT_NE(missing.find("lidars[0].model' is required"), std::string::npos) << missing;
  const std::string unknown = error("lidars: [{model: sick_lms291, colour: red}]\n");
  EXPECT_NE(unknown.find("unknown key 'lidars[0].colour'"), std::string::npos) << unknown;
}

}  // namespace
}  // namespace trail::scenario

namespace trail::scenario {
using namespace trail::specs;
namespace {

// (Contains and ErrorOf are the file's own helpers above: one anonymous
// namespace per file.)

// A folder of scenario files for one test, removed afterwards.
class ScenarioFiles {
 public:
  explicit ScenarioFiles(const std::string& test)
      : dir_(std::filesystem::path(TRAIL_BINARY_DIR) / "test_out" / ("trailbed_scenario_" + test)) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_ / "base");
  }
  ~ScenarioFiles() { std::filesystem::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }

 private:
  std::filesystem::path dir_;
};

std::string LoadError(const std::string& path) {
  try {
    LoadScenario(path);
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, AnIncludedBaseIsOverriddenKeyByKey) {
  const ScenarioFiles files("include");
  files.Write("base/rig.yaml",
              "name: rig\nseed: 4\ncamera: {width: 320, height: 240}\n"
              "lidars: [{model: sick_lms291}, {model: hokuyo_urg04lx}]\nrun: {max_time_s: 60}\n");
  const std::string path = files.Write("night.yaml",
                                       "include: base/rig.yaml\ncamera: {height: 200}\n"
                                       "lidars: [{model: sick_lms291}]\nrun: {mode: restarts}\n");
  const Scenario s = LoadScenario(path);
  EXPECT_EQ(s.name, "night");       // its own file's name, not the base's
  EXPECT_EQ(s.seed, 4u);            // from the base
  EXPECT_EQ(s.camera.width, 320);   // the base's, in a merged map
  EXPECT_EQ(s.camera.height, 200);  // overridden
  ASSERT_EQ(s.lidars.size(), 1u);   // a list replaces the base's
  EXPECT_DOUBLE_EQ(s.run.max_time_s, 60);
  EXPECT_EQ(s.run.mode, RunMode::kRestarts);
  ASSERT_EQ(s.files.size(), 2u);
  EXPECT_TRUE(Contains(s.files[1], "rig.yaml"));
}

TEST(Scenario, IncludeErrorsNameTheFileThatHasThem) {
  const ScenarioFiles files("include_errors");
  files.Write("base/bad_key.yaml", "camera:\n  widht: 3\n");
  const std::string e = LoadError(files.Write("a.yaml", "include: base/bad_key.yaml\n"));
  EXPECT_TRUE(Contains(e, "bad_key.yaml:2")) << e;
  EXPECT_TRUE(Contains(e, "unknown key 'camera.widht'")) << e;
  // Out of range in the base: found on its own line there.
  files.Write("base/bad_value.yaml", "seed: 3\ncamera:\n  width: 3\n");
  const std::string r = LoadError(files.Write("b.yaml", "include: base/bad_value.yaml\nseed: 5\n"));
  EXPECT_TRUE(Contains(r, "bad_value.yaml:3")) << r;
  EXPECT_TRUE(Contains(r, "camera.width")) << r;
  EXPECT_TRUE(Contains(r, "[16, 4096]")) << r;
  const std::string missing = LoadError(files.Write("c.yaml", "seed: 2\ninclude: base/none.yaml\n"));
  EXPECT_TRUE(Contains(missing, "c.yaml:2")) << missing;
  EXPECT_TRUE(Contains(missing, "'base/none.yaml' not found")) << missing;
  files.Write("loop_a.yaml", "include: loop_b.yaml\n");
  const std::string loop = LoadError(files.Write("loop_b.yaml", "include: loop_a.yaml\n"));
  EXPECT_TRUE(Contains(loop, "includes itself")) << loop;
  const std::string type = LoadError(files.Write("d.yaml", "include: {file: x}\n"));
  EXPECT_TRUE(Contains(type, "must be a scenario file or a list of them")) << type;
}

TEST(Scenario, AnOutOfRangeValueNamesItsLine) {
  const std::string e = ErrorOf("seed: 1\nrun:\n  max_time_s: 60\n  tip_over_deg: 120\n");
  EXPECT_TRUE(Contains(e, "test.yaml:4")) << e;
  EXPECT_TRUE(Contains(e, "run.tip_over_deg")) << e;
  EXPECT_TRUE(Contains(e, "(0, 90]")) << e;
  const std::string item = ErrorOf("lidars:\n  - {model: sick_lms291}\n  - {model: hokuyo_urg04lx, max_range_m: 500}\n");
  EXPECT_TRUE(Contains(item, "test.yaml:3")) << item;
}

TEST(Scenario, ADeeplyNestedValueNamesItsLineAndExplicitSeedsAreKept) {
  // Three levels down, and after the stream seeds were looked up (which
  // once rebound the document's root to its `world` map).
  const std::string e = ErrorOf("seed: 1\nworld:\n  trail:\n    width_min_m: -0.5\n");
  EXPECT_TRUE(Contains(e, "test.yaml:4")) << e;
  const Scenario s = ParseScenario("seed: 1\nworld: {seed: 5}\ntracker: {seed: 9, arc: {seed: 11}}\n", "test.yaml");
  EXPECT_EQ(s.world.seed, 5u);
  EXPECT_EQ(s.tracker.seed, 9u);
  EXPECT_EQ(s.arc_tracker.seed, 11u);
  EXPECT_NE(s.kinect_tracker.seed, 11u);  // derived from the scenario's seed
}

TEST(Scenario, SilentGarbageIsAnErrorWithItsLine) {
  EXPECT_TRUE(Contains(ErrorOf(""), "holds no keys"));
  EXPECT_TRUE(Contains(ErrorOf("# only a comment\n"), "holds no keys"));
  EXPECT_TRUE(Contains(ErrorOf("seed: 1\nseed: 2\n"), "test.yaml:2: key 'seed' is given twice"));
  EXPECT_TRUE(Contains(ErrorOf("world:\n  seed: 1\n  seed: 2\n"), "key 'world.seed' is given twice"));
  EXPECT_TRUE(Contains(ErrorOf("seed: 1\n---\nseed: 2\n"), "test.yaml:2: a second YAML document"));
  EXPECT_TRUE(Contains(ErrorOf("robot:\n  footprint_m: [.inf, .inf]\n"), "test.yaml:2: key 'robot.footprint_m[0]'"));
  EXPECT_TRUE(Contains(ErrorOf("camera:\n  position_m: [0, 0, 1e999]\n"), "not a finite number"));
  EXPECT_TRUE(Contains(ErrorOf("expect:\n  autonomous_distance_m: {min: .nan}\n"), "test.yaml:2"));
  EXPECT_TRUE(Contains(ErrorOf("name: caf\xe9\n"), "test.yaml:1: the text is not UTF-8"));
  EXPECT_TRUE(Contains(ErrorOf("seed: ~\n"), "null"));
  EXPECT_TRUE(Contains(ErrorOf("? [a, b]\n: 1\n"), "test.yaml:1: a key under '(top level)' is a list"));
  EXPECT_TRUE(Contains(ErrorOf("world: " + std::string(100, '[') + std::string(100, ']') + "\n"), "nested"));
  // An include whose name no file system can hold is a file not found (fuzz_scenario).
  EXPECT_TRUE(Contains(ErrorOf("include: " + std::string(5000, 'a') + "\n"), "not found"));
  // A quoted ".inf" is text, not a number: a name may be anything safe.
  EXPECT_TRUE(Contains(ErrorOf("name: '.inf'\n"), "name = '.inf' is invalid"));
  EXPECT_EQ(ErrorOf("name: 'x.inf'\n"), "");
}

TEST(Scenario, NamesAreOnePlainPathComponent) {
  for (const char* bad : {"name: ''\n", "name: /tmp/x\n", "name: ../../x\n", "name: a/b\n", "name: .\n",
                          "lidars:\n  - {model: sick_lms291, name: ../scan}\n",
                          "kinects:\n  - {side: left, name: a/b}\n"})
    EXPECT_TRUE(Contains(ErrorOf(bad), "is invalid: must be 1-100 characters")) << bad;
}

TEST(Scenario, AWorldTooLargeForMemoryIsRefusedBeforeItIsMade) {
  const std::string e = ErrorOf("world:\n  sections: [{type: mixed, length_m: 20000}]\n  trail:\n    length_m: 20000\n");
  EXPECT_TRUE(Contains(e, "test.yaml:4: world.trail.length_m = 20000 is invalid: makes a ground grid of")) << e;
  EXPECT_EQ(ErrorOf("world:\n  sections: [{type: mixed, length_m: 2000}]\n  trail:\n    length_m: 2000\n"), "");
}

TEST(Scenario, ExpectationsAreReadStrictly) {
  const Scenario s = ParseScenario(
      "expect:\n  autonomous_distance_m: {min: 300}\n  interventions_per_km: {max: 4}\n"
      "  median_overlap: {min: 0.5, max: 1}\n  failure_reason: [end_of_trail, time_limit]\n",
      "x");
  ASSERT_EQ(s.expect.bounds.size(), 3u);
  EXPECT_EQ(s.expect.bounds[0].metric, Metric::kAutonomousDistance);
  EXPECT_DOUBLE_EQ(*s.expect.bounds[0].min, 300);
  EXPECT_FALSE(s.expect.bounds[0].max);
  EXPECT_DOUBLE_EQ(*s.expect.bounds[1].max, 4);
  EXPECT_EQ(s.expect.failure_reasons, (std::vector<FailureReason>{FailureReason::kEndOfTrail, FailureReason::kTimeLimit}));
  const std::string unknown = ErrorOf("expect:\n  distance: {min: 3}\n");
  EXPECT_TRUE(Contains(unknown, "test.yaml:2")) << unknown;
  EXPECT_TRUE(Contains(unknown, "unknown key 'expect.distance'")) << unknown;
  EXPECT_TRUE(Contains(unknown, "autonomous_distance_m")) << unknown;
  EXPECT_TRUE(Contains(ErrorOf("expect:\n  median_overlap: {min: 0.9, max: 0.5}\n"), "is above max"));
  EXPECT_TRUE(Contains(ErrorOf("expect:\n  median_overlap: {}\n"), "needs min, max or both"));
  EXPECT_TRUE(Contains(ErrorOf("expect:\n  median_overlap: {least: 1}\n"), "unknown key 'expect.median_overlap.least'"));
  const std::string reason = ErrorOf("expect:\n  failure_reason: [crashed]\n");
  EXPECT_TRUE(Contains(reason, "'crashed'")) << reason;
  EXPECT_TRUE(Contains(reason, "end_of_trail")) << reason;
}

TEST(Scenario, RunModesAreChecked) {
  EXPECT_TRUE(Contains(ErrorOf("run: {mode: forever}\n"), "until_failure, restarts, fixed_distance"));
  EXPECT_TRUE(Contains(ErrorOf("run: {mode: fixed_distance}\n"), "run.distance_m"));
  EXPECT_TRUE(Contains(ErrorOf("world: {trail: {length_m: 100}}\nrun: {distance_m: 95}\n"), "start_s_m + distance_m"));
  const Scenario s = ParseScenario("world: {trail: {length_m: 100}}\nrun: {mode: fixed_distance, distance_m: 50}\n", "x");
  EXPECT_EQ(s.run.mode, RunMode::kFixedDistance);
  EXPECT_EQ(s.run.max_interventions, 100);
}

TEST(Scenario, TheReferenceListsEveryKeyWithWhatItAllows) {
  const std::string md = ScenarioReference();
  // Keys from every part, with the rules the validation enforces.
  EXPECT_TRUE(Contains(md, "| `camera.width` | integer | 640 |  | must be in [16, 4096] |")) << md.substr(0, 3000);
  EXPECT_TRUE(Contains(md, "| `run.tip_over_deg` | number | 45 | deg | must be in (0, 90] |"));
  EXPECT_TRUE(Contains(md, "`lidars[].model`"));
  EXPECT_TRUE(Contains(md, "sick_lms291: 8; hokuyo_urg04lx: 4"));  // max_range_m per preset
  EXPECT_TRUE(Contains(md, "`tracker.arc.d_max`"));
  EXPECT_TRUE(Contains(md, "`world.sections[].material`"));
  EXPECT_TRUE(Contains(md, "| `interventions_per_km` |"));
  EXPECT_TRUE(Contains(md, "| `light.sky_model` | name | `manual` |  | one of: manual, preetham |"));
}

}  // namespace
}  // namespace trail::scenario
