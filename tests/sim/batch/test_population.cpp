#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "trail/batch/compare.hpp"
#include "trail/batch/population.hpp"
#include "trail/common/random.hpp"
#include "trail/common/validation.hpp"

namespace trail::batch {
namespace {

// A world that ran: its first failure (or none before `end`), restarts over
// `driven` metres, and its per-frame medians.
WorldRun World(std::uint64_t seed, double first_failure, bool failed, double driven, int interventions,
               double overlap = 0.9, double lateral = 0.05, double heading = 1.0) {
  WorldRun w;
  w.name = "s.w" + std::to_string(seed);
  w.seed = seed;
  w.status = "passed";
  w.has_report = true;
  w.first_failure_m = first_failure;
  w.failed = failed;
  w.driven_m = driven;
  w.interventions = interventions;
  w.unaided = !failed && interventions == 0;
  w.median_overlap = overlap;
  w.median_abs_lateral_m = lateral;
  w.median_abs_heading_error_deg = heading;
  return w;
}

TEST(Population, TheFiguresOfAKnownPopulation) {
  // Five worlds fail at 10, 20, 30, 40, 50 m; five reach the end (100 m)
  // without one. Kaplan-Meier: S falls by 0.1 at each failure, so the
  // median (S <= 0.5) is at 50 m and the first quartile at 30 m; the third
  // quartile is never reached.
  std::vector<WorldRun> runs;
  for (int k = 0; k < 5; ++k) runs.push_back(World(k + 1, 10.0 * (k + 1), true, 100, 2));
  for (int k = 5; k < 10; ++k) runs.push_back(World(k + 1, 100, false, 100, 0));
  const PopulationSummary p = Summarise("s", "s.yaml", runs, 0.8);
  EXPECT_DOUBLE_EQ(p.first_failure_median_m.estimate, 50.0);
  EXPECT_DOUBLE_EQ(p.first_failure_q1_m.estimate, 30.0);
  EXPECT_TRUE(std::isinf(p.first_failure_q3_m.estimate)) << "the curve never falls to 0.25";
  EXPECT_LE(p.first_failure_median_m.lo, 50.0);
  EXPECT_GE(p.first_failure_median_m.hi, 50.0);
  // 10 restarts over 1 km, pooled.
  EXPECT_DOUBLE_EQ(p.interventions_per_km.estimate, 10.0);
  EXPECT_DOUBLE_EQ(p.km_between_interventions.estimate, 0.1);
  EXPECT_LT(p.interventions_per_km.lo, 10.0);
  EXPECT_GT(p.interventions_per_km.hi, 10.0);
  EXPECT_DOUBLE_EQ(p.unaided_fraction.estimate, 0.5);
  // Every world passed: 10 of 10 >= 80 %.
  EXPECT_EQ(p.status, "passed");
  EXPECT_DOUBLE_EQ(p.median_overlap.estimate, 0.9);
}

TEST(Population, WilsonsIntervalMatchesItsTable) {
  // 8 of 10 (Newcombe 1998, table I: 0.4902-0.9433); 0 of 10: 0-0.2775.
  const common::Interval a = WilsonInterval(8, 10);
  EXPECT_NEAR(a.lo, 0.4902, 5e-4);
  EXPECT_NEAR(a.hi, 0.9433, 5e-4);
  const common::Interval b = WilsonInterval(0, 10);
  EXPECT_DOUBLE_EQ(b.lo, 0.0);
  EXPECT_NEAR(b.hi, 0.2775, 5e-4);
}

TEST(Population, PassesOnTheRequiredFractionOfWorldsAndErrsOnAnError) {
  std::vector<WorldRun> runs;
  for (int k = 0; k < 10; ++k) runs.push_back(World(k + 1, 100, false, 100, 0));
  for (int k = 0; k < 2; ++k) runs[static_cast<size_t>(k)].status = "failed";
  EXPECT_EQ(Summarise("s", "", runs, 0.8).status, "passed") << "8 of 10 at 80 %";
  runs[2].status = "failed";
  EXPECT_EQ(Summarise("s", "", runs, 0.8).status, "failed") << "7 of 10 at 80 %";
  EXPECT_EQ(Summarise("s", "", runs, 0.7).status, "passed");
  runs[3].status = "error";
  runs[3].has_report = false;
  const PopulationSummary p = Summarise("s", "", runs, 0.1);
  EXPECT_EQ(p.status, "error") << "an error is never hidden by the others";
  EXPECT_EQ(p.errors, 1);
}

TEST(Population, TheSameRunsGiveTheSameIntervals) {
  std::vector<WorldRun> runs;
  common::Rng rng(7);
  for (int k = 0; k < 12; ++k) runs.push_back(World(k + 1, 5 + 90 * rng.Uniform(), true, 100, 1 + k % 3));
  const nlohmann::json a = ToJson(Summarise("s", "", runs, 1)), b = ToJson(Summarise("s", "", runs, 1));
  EXPECT_EQ(a.dump(), b.dump());
  // Another scenario's name draws another stream: the intervals differ.
  EXPECT_NE(ToJson(Summarise("t", "", runs, 1))["interventions_per_km"].dump(), a["interventions_per_km"].dump());
}

// A population of `n` worlds whose first failures scatter over 20-80 m and
// whose overlaps scatter about 0.85, from `seed`.
std::vector<WorldRun> Scattered(int n, std::uint64_t seed) {
  common::Rng rng(seed);
  std::vector<WorldRun> runs;
  for (int k = 0; k < n; ++k)
    runs.push_back(World(static_cast<std::uint64_t>(k + 1), 20 + 60 * rng.Uniform(), true, 200, 3,
                         0.8 + 0.1 * rng.Uniform(), 0.05 + 0.05 * rng.Uniform(), 1 + rng.Uniform()));
  return runs;
}

TEST(Compare, IdenticalPopulationsAreTheSame) {
  const std::vector<PopulationSummary> a{Summarise("s", "", Scattered(12, 1), 1)};
  const Comparison c = Compare(a, a);
  EXPECT_EQ(c.verdict, "same");
  ASSERT_EQ(c.scenarios.size(), 1u);
  for (const MetricComparison& m : c.scenarios[0].metrics) {
    EXPECT_EQ(m.differing, 0) << m.metric;
    EXPECT_DOUBLE_EQ(m.p_value, 1.0) << m.metric;
  }
}

TEST(Compare, APlantedRegressionIsWorseAndAnImprovementBetter) {
  // Every world's first failure 8 m sooner, with a little scatter.
  const std::vector<WorldRun> base = Scattered(12, 2);
  std::vector<WorldRun> worse = base, better = base;
  common::Rng rng(3);
  for (size_t k = 0; k < base.size(); ++k) {
    worse[k].first_failure_m -= 8 + 2 * rng.Uniform();
    better[k].median_overlap += 0.03 + 0.01 * rng.Uniform();
  }
  const std::vector<PopulationSummary> b{Summarise("s", "", base, 1)};
  const Comparison w = Compare(b, {Summarise("s", "", worse, 1)});
  EXPECT_EQ(w.verdict, "worse");
  EXPECT_EQ(w.scenarios[0].metrics[0].metric, "autonomous_distance_m");
  EXPECT_EQ(w.scenarios[0].metrics[0].verdict, "worse");
  EXPECT_LT(w.scenarios[0].metrics[0].mean_difference.hi, 0);
  EXPECT_EQ(Compare(b, {Summarise("s", "", better, 1)}).verdict, "better");
  // The same shift as an improvement of the distance: better.
  EXPECT_EQ(Compare({Summarise("s", "", worse, 1)}, b).verdict, "better");
}

TEST(Compare, ASignificantShiftBelowTheResolutionIsTheSame) {
  // Every world 2 cm farther: consistent (p tiny) but below the 1 m that
  // matters for a first-failure distance.
  const std::vector<WorldRun> base = Scattered(12, 4);
  std::vector<WorldRun> nudged = base;
  for (WorldRun& w : nudged) w.first_failure_m += 0.02;
  const Comparison c = Compare({Summarise("s", "", base, 1)}, {Summarise("s", "", nudged, 1)});
  EXPECT_EQ(c.verdict, "same");
  EXPECT_TRUE(c.scenarios[0].metrics[0].below_resolution);
  EXPECT_LT(c.scenarios[0].metrics[0].p_adjusted, 0.05);
}

TEST(Compare, TooFewWorldsCannotDetectAnything) {
  // Six worlds, five metrics: the smallest p a signed-rank test of 6 can
  // give (2/64) is above 0.05 / 5, so nothing is detectable, however large.
  const std::vector<WorldRun> base = Scattered(6, 5);
  std::vector<WorldRun> worse = base;
  for (WorldRun& w : worse) w.first_failure_m -= 15;
  const Comparison c = Compare({Summarise("s", "", base, 1)}, {Summarise("s", "", worse, 1)});
  EXPECT_EQ(c.verdict, "same");
  EXPECT_TRUE(std::isinf(c.scenarios[0].metrics[0].detectable));
}

TEST(Compare, TheFalseAlarmRateOfNullChangesIsAtMostItsLevel) {
  // A null change: each world's metrics jitter symmetrically (as a build
  // that differs in invisible ways makes a chaotic loop jitter), three
  // scenarios of 12 worlds. The whole comparison may call it worse or
  // better at most alpha of the time (Holm keeps the family-wise rate).
  int alarms = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    std::vector<PopulationSummary> a, b;
    for (int s = 0; s < 3; ++s) {
      const std::string name = "s" + std::to_string(s);
      const std::vector<WorldRun> base = Scattered(12, static_cast<std::uint64_t>(1000 * t + s));
      std::vector<WorldRun> jittered = base;
      common::Rng rng(static_cast<std::uint64_t>(77 + 1000 * t + s));
      for (WorldRun& w : jittered) {
        w.first_failure_m += 20 * (rng.Uniform() - 0.5);
        w.median_overlap += 0.04 * (rng.Uniform() - 0.5);
        w.median_abs_lateral_m += 0.04 * (rng.Uniform() - 0.5);
        w.median_abs_heading_error_deg += 0.6 * (rng.Uniform() - 0.5);
        w.interventions += rng.Uniform() < 0.5 ? 1 : -1;
      }
      a.push_back(Summarise(name, "", base, 1));
      b.push_back(Summarise(name, "", jittered, 1));
    }
    alarms += Compare(a, b).verdict != "same";
  }
  RecordProperty("alarms", alarms);
  // The nominal 0.05 with room for 200 trials' sampling error (sd 0.015).
  EXPECT_LE(alarms, static_cast<int>(0.08 * trials)) << alarms << " of " << trials;
}

TEST(Compare, APooledShiftTooSmallForEachScenarioIsFoundOverAll) {
  // Eight scenarios of eight worlds: a shift of 0.4 of the worlds' scatter
  // in every world is too weak for any scenario's test after the
  // correction, and plain over all 64 pairs.
  std::vector<PopulationSummary> a, b;
  for (int s = 0; s < 8; ++s) {
    const std::vector<WorldRun> base = Scattered(8, static_cast<std::uint64_t>(50 + s));
    std::vector<WorldRun> worse = base;
    common::Rng rng(static_cast<std::uint64_t>(90 + s));
    for (WorldRun& w : worse) w.first_failure_m -= 7 + 10 * (rng.Uniform() - 0.5);
    a.push_back(Summarise("s" + std::to_string(s), "", base, 1));
    b.push_back(Summarise("s" + std::to_string(s), "", worse, 1));
  }
  const Comparison c = Compare(a, b);
  EXPECT_EQ(c.verdict, "worse");
  ASSERT_FALSE(c.overall.empty());
  EXPECT_EQ(c.overall[0].verdict, "worse");
  EXPECT_EQ(c.overall[0].n, 64);
  for (const ScenarioComparison& s : c.scenarios) EXPECT_EQ(s.verdict, "same") << s.name << ": too few worlds alone";
}

TEST(Compare, ACandidateWhoseRunsErrIsWorse) {
  // Its errors leave no metrics to pair; the crashes themselves are the
  // regression. Every world erred: still a verdict, not "nothing to compare".
  const std::vector<WorldRun> base = Scattered(12, 8);
  std::vector<WorldRun> crashing = base;
  for (size_t k = 0; k < crashing.size(); ++k)
    if (k % 4 == 0) {
      crashing[k].status = "error";
      crashing[k].has_report = false;
    }
  const Comparison c = Compare({Summarise("s", "", base, 1)}, {Summarise("s", "", crashing, 1)});
  EXPECT_EQ(c.verdict, "worse");
  EXPECT_EQ(c.scenarios[0].candidate_errors, 3);
  for (WorldRun& w : crashing) {
    w.status = "error";
    w.has_report = false;
  }
  EXPECT_EQ(Compare({Summarise("s", "", base, 1)}, {Summarise("s", "", crashing, 1)}).verdict, "worse");
  // The same errors on both sides are no change.
  EXPECT_EQ(Compare({Summarise("s", "", crashing, 1)}, {Summarise("s", "", crashing, 1)}).verdict, "same");
}

TEST(Compare, UnpairedWorldsAndScenariosAreListedNotCompared) {
  std::vector<WorldRun> base = Scattered(10, 6), cand = base;
  cand.pop_back();
  cand.push_back(World(99, 50, true, 200, 3));
  const Comparison c = Compare({Summarise("s", "", base, 1), Summarise("only_base", "", base, 1)},
                               {Summarise("s", "", cand, 1)});
  ASSERT_EQ(c.scenarios.size(), 1u);
  EXPECT_EQ(c.scenarios[0].paired, 9);
  EXPECT_EQ(c.scenarios[0].unpaired.size(), 2u);
  ASSERT_EQ(c.unmatched.size(), 1u);
  EXPECT_NE(c.unmatched[0].find("only_base"), std::string::npos);
  EXPECT_THROW(Compare({Summarise("a", "", base, 1)}, {Summarise("b", "", base, 1)}), common::InputError);
}

TEST(Detection, APlantedRegressionIsFoundMoreOftenWithMoreWorlds) {
  // Two scenarios of 16 worlds, every first failure 6-10 m sooner. Three
  // worlds a scenario cannot reach any verdict: even the pooled test's six
  // pairs give p of at least 2/2^6, above Holm's strictest step over the
  // 15 tests (0.05 / 15). All 16 is the comparison itself: worse.
  std::vector<PopulationSummary> a, b;
  for (int s = 0; s < 2; ++s) {
    const std::vector<WorldRun> base = Scattered(16, static_cast<std::uint64_t>(20 + s));
    std::vector<WorldRun> worse = base;
    common::Rng rng(static_cast<std::uint64_t>(40 + s));
    for (WorldRun& w : worse) w.first_failure_m -= 6 + 4 * rng.Uniform();
    a.push_back(Summarise("s" + std::to_string(s), "", base, 1));
    b.push_back(Summarise("s" + std::to_string(s), "", worse, 1));
  }
  const std::vector<DetectionRate> r = DetectionByPopulation(a, b, {3, 6, 10, 16}, 100);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].worse, 0.0) << "3 worlds a scenario";
  EXPECT_EQ(r[3].draws, 1) << "every world: one choice";
  EXPECT_EQ(r[3].worse, 1.0);
  EXPECT_EQ(r[3].worse, Compare(a, b).verdict == "worse" ? 1.0 : 0.0);
  for (size_t k = 1; k < r.size(); ++k) EXPECT_GE(r[k].worse, r[k - 1].worse) << r[k].worlds << " worlds";
  EXPECT_GT(r[2].worse, 0.5) << "10 of 16 worlds mostly suffice for a shift this consistent";
  for (const DetectionRate& d : r) EXPECT_EQ(d.better, 0.0);
  ASSERT_EQ(r[2].scenarios.size(), 2u);
  EXPECT_EQ(r[2].scenarios[0].first, "s0");
  // The first failure carries the verdict, nothing else moved.
  for (const auto& [metric, wb] : r[3].metrics)
    EXPECT_EQ(wb.first, metric == "autonomous_distance_m" ? 1.0 : 0.0) << metric;
  // Seeded: the same figures again.
  const std::vector<DetectionRate> again = DetectionByPopulation(a, b, {3, 6, 10, 16}, 100);
  for (size_t k = 0; k < r.size(); ++k) EXPECT_EQ(again[k].worse, r[k].worse);
}

TEST(Detection, NullChangesAreRarelyCalledAnythingAtAnySize) {
  // Symmetric jitter only: the draws' false-alarm rate stays near its level.
  std::vector<PopulationSummary> a, b;
  for (int s = 0; s < 3; ++s) {
    const std::vector<WorldRun> base = Scattered(14, static_cast<std::uint64_t>(60 + s));
    std::vector<WorldRun> jittered = base;
    common::Rng rng(static_cast<std::uint64_t>(70 + s));
    for (WorldRun& w : jittered) {
      w.first_failure_m += 20 * (rng.Uniform() - 0.5);
      w.median_overlap += 0.04 * (rng.Uniform() - 0.5);
    }
    a.push_back(Summarise("s" + std::to_string(s), "", base, 1));
    b.push_back(Summarise("s" + std::to_string(s), "", jittered, 1));
  }
  for (const DetectionRate& d : DetectionByPopulation(a, b, {6, 10, 14}, 200)) {
    RecordProperty("alarms_at_" + std::to_string(d.worlds), std::to_string(d.worse + d.better));
    EXPECT_LE(d.worse + d.better, 0.15) << d.worlds << " worlds";
  }
}

TEST(Detection, ASizeBeyondThePairedWorldsIsBadInput) {
  const std::vector<PopulationSummary> a{Summarise("s", "", Scattered(8, 1), 1)};
  EXPECT_THROW(DetectionByPopulation(a, a, {9}, 10), common::InputError);
  EXPECT_THROW(DetectionByPopulation(a, a, {1}, 10), common::InputError);
  EXPECT_THROW(DetectionByPopulation(a, a, {4}, 0), common::InputError);
  try {
    DetectionByPopulation(a, a, {12}, 10);
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("[2, 8]"), std::string::npos) << e.what();
  }
}

TEST(Compare, AFolderWithoutASummaryIsBadInputNamingIt) {
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "compare_not_a_suite";
  std::filesystem::create_directories(dir);
  try {
    ReadPopulations(dir.string());
    FAIL() << "no summary";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
  }
  std::ofstream(dir / "summary.json") << "{\"cases\": []}";
  try {
    ReadPopulations(dir.string());
    FAIL() << "no populations";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("populations"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trail::batch
