#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "trail/sim/scenario.hpp"

namespace trail::sim {
namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseScenario(yaml, "test.yaml");
  } catch (const ScenarioError& e) {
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
  EXPECT_EQ(s.camera.width, 640);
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
  EXPECT_TRUE(Contains(ErrorOf("world: {season: spring}\n"), "one of: summer, winter"));
}

TEST(Scenario, BrokenYamlAndMissingFile) {
  const std::string e = ErrorOf("world: [unclosed\n");
  EXPECT_TRUE(Contains(e, "YAML syntax error")) << e;
  EXPECT_TRUE(Contains(ErrorOf("- just\n- a list\n"), "must be a map"));
  try {
    LoadScenario("no/such/scenario.yaml");
    FAIL();
  } catch (const ScenarioError& err) {
    EXPECT_TRUE(Contains(err.what(), "no/such/scenario.yaml: scenario file not found")) << err.what();
  }
}

}  // namespace
}  // namespace trail::sim
