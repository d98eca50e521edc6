#include <gtest/gtest.h>

#include <cmath>

#include "trail/sim/tune.hpp"

namespace trail::sim {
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
}  // namespace trail::sim
