#include <gtest/gtest.h>

#include <cmath>

#include "trail/batch/tune.hpp"

namespace trail::batch {
namespace {

// A smooth bowl with its top at (0.3, -1.2) inside the box.
double Bowl(const std::vector<double>& x) { return 5.0 - std::pow(x[0] - 0.3, 2) - 2.0 * std::pow(x[1] + 1.2, 2); }

TEST(Tune, EveryAlgorithmFindsTheTopOfABowl) {
  const std::vector<TuneParameter> box{{"a", 2.0, -1.0, 3.0, false}, {"b", 0.5, -2.0, 1.0, false}};
  for (const char* algorithm : {"bobyqa", "cobyla", "neldermead", "sbplx", "direct"}) {
    const TuneResult r = Maximise(box, algorithm, 400, 1e-10, Bowl);
    ASSERT_FALSE(r.history.empty());
    EXPECT_DOUBLE_EQ(r.history.front().x[0], 2.0) << algorithm << ": the start is evaluated first";
    EXPECT_NEAR(r.best_x[0], 0.3, 0.02) << algorithm;
    EXPECT_NEAR(r.best_x[1], -1.2, 0.02) << algorithm;
    EXPECT_NEAR(r.best_value, 5.0, 1e-3) << algorithm;
    EXPECT_LE(r.history.size(), 400u) << algorithm;
    for (const TuneEvaluation& e : r.history) EXPECT_LE(e.value, r.best_value) << algorithm;
  }
}

TEST(Tune, TheBestIsNeverWorseThanTheStartAndStaysInTheBox) {
  // A ridge the start sits on: any step is downhill.
  const std::vector<TuneParameter> box{{"a", 0.0, -1.0, 1.0, false}};
  const TuneResult r = Maximise(box, "bobyqa", 10, 0, [](const std::vector<double>& x) { return -std::abs(x[0]); });
  EXPECT_DOUBLE_EQ(r.best_value, 0.0);
  EXPECT_DOUBLE_EQ(r.best_x[0], 0.0);
  // Uphill toward a bound: the optimum is on it, never past it.
  const TuneResult up = Maximise(box, "cobyla", 50, 0, [](const std::vector<double>& x) { return x[0]; });
  EXPECT_NEAR(up.best_x[0], 1.0, 1e-6);
  for (const TuneEvaluation& e : up.history) EXPECT_LE(e.x[0], 1.0);
  // One evaluation: the start alone.
  const TuneResult one = Maximise(box, "sbplx", 1, 0, [](const std::vector<double>& x) { return x[0]; });
  ASSERT_EQ(one.history.size(), 1u);
}

}  // namespace
}  // namespace trail::batch

#include <filesystem>
#include <fstream>

#include "trail/scenario/load.hpp"
#include "trail/batch/sweep.hpp"

namespace trail::batch {
namespace {
using scenario::LoadScenario;
using specs::Scenario;
using specs::SickLms291;

// A sweep or tuning key may name an item of a list the base scenario has
// (through its own include): the override carries the whole list with
// that item changed, the others as they were.
TEST(Sweep, AKeyOfAListItemChangesThatItemOnly) {
  const std::filesystem::path dir = std::filesystem::path(TRAIL_BINARY_DIR) / "test_out" / "sweep_list_key";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "base");
  std::ofstream(dir / "base" / "rig.yaml") << "lidars: [{model: sick_lms291}, {model: hokuyo_urg04lx, name: ground}]\n";
  std::ofstream(dir / "scenario.yaml") << "include: base/rig.yaml\nseed: 3\n";
  const std::string file =
      WriteOverrideScenario((dir / "scenario.yaml").string(), (dir / "out").string(), "point", 7,
                            {{"lidars[1].max_range_m", "3.5"}, {"lidars[1].rate_hz", "5"}, {"light.sun_elevation_deg", "12"}},
                            "", "test", "a test");
  const Scenario s = LoadScenario(file);
  ASSERT_EQ(s.lidars.size(), 2u);
  EXPECT_EQ(s.lidars[0].name, "sick");
  EXPECT_DOUBLE_EQ(s.lidars[0].max_range_m, SickLms291().max_range_m);
  EXPECT_EQ(s.lidars[1].name, "ground");
  EXPECT_DOUBLE_EQ(s.lidars[1].max_range_m, 3.5);
  EXPECT_DOUBLE_EQ(s.lidars[1].rate_hz, 5);
  EXPECT_DOUBLE_EQ(s.light.sun_elevation_deg, 12);
  EXPECT_EQ(s.seed, 7u);
  try {
    WriteOverrideScenario((dir / "scenario.yaml").string(), (dir / "out").string(), "bad", 7,
                          {{"lidars[4].max_range_m", "3"}}, "", "sweep.yaml", "a test");
    ADD_FAILURE() << "no error for a list item the scenario lacks";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lidars[4].max_range_m"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trail::batch
