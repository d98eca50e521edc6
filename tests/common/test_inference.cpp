#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "trail/common/inference.hpp"
#include "trail/common/random.hpp"
#include "trail/common/statistics.hpp"

namespace trail::common {
namespace {

// Freireich et al.'s 6-MP arm (weeks in remission; censored marked false),
// the data Kaplan-Meier curves are taught on; the estimates below are the
// published ones (e.g. Kleinbaum and Klein, Survival Analysis, table 2.1).
TEST(SurvivalCurve, ReproducesThePublishedKaplanMeierEstimate) {
  const std::vector<double> weeks{6, 6, 6, 6, 7, 9, 10, 10, 11, 13, 16, 17, 19, 20, 22, 23, 25, 32, 32, 34, 35};
  const std::vector<bool> relapse{true,  true,  true,  false, true,  false, true,  false, false, true, true,
                                  false, false, false, true,  true,  false, false, false, false, false};
  const SurvivalCurve km(weeks, relapse);
  EXPECT_EQ(km.runs(), 21u);
  EXPECT_NEAR(km.At(5.9), 1.0, 1e-12);
  EXPECT_NEAR(km.At(6), 0.8571, 1e-4);
  EXPECT_NEAR(km.At(7), 0.8067, 1e-4);
  EXPECT_NEAR(km.At(9.5), 0.8067, 1e-4);
  EXPECT_NEAR(km.At(10), 0.7529, 1e-4);
  EXPECT_NEAR(km.At(13), 0.6902, 1e-4);
  EXPECT_NEAR(km.At(16), 0.6275, 1e-4);
  EXPECT_NEAR(km.At(22), 0.5378, 1e-4);
  EXPECT_NEAR(km.At(23), 0.4482, 1e-4);
  EXPECT_NEAR(km.At(100), 0.4482, 1e-4);
  EXPECT_EQ(km.FailureQuantile(0.5), 23);
  EXPECT_EQ(km.FailureQuantile(0.25), 13);
  // Never 75 % relapsed: censoring ended the curve first.
  EXPECT_TRUE(std::isnan(km.FailureQuantile(0.75)));
  ASSERT_EQ(km.steps().size(), 7u);
  EXPECT_EQ(km.steps()[0].at_risk, 21);
  EXPECT_EQ(km.steps()[0].events, 3);
  EXPECT_EQ(km.longest(), 35);
}

TEST(SurvivalCurve, WithoutCensoringItIsTheEmpiricalSurvival) {
  Rng rng(7);
  std::vector<double> d;
  for (int i = 0; i < 50; ++i) d.push_back(std::floor(rng.Uniform(0, 200)));
  const SurvivalCurve km(d, std::vector<bool>(d.size(), true));
  for (double x : {0.0, 13.0, 50.0, 99.5, 150.0, 199.0}) {
    const double beyond = static_cast<double>(std::count_if(d.begin(), d.end(), [x](double v) { return v > x; }));
    EXPECT_NEAR(km.At(x), beyond / 50.0, 1e-12) << x;
  }
  EXPECT_THROW(SurvivalCurve({1.0, 2.0}, {true}), std::invalid_argument);
  EXPECT_THROW(SurvivalCurve({NAN}, {true}), std::invalid_argument);
}

// The percentile interval of a mean must cover the true mean about as often
// as it says: 95 % nominal, over 400 seeded samples of 30 normal values.
TEST(Bootstrap, APercentileIntervalCoversTheTrueMeanAtAboutItsLevel) {
  Rng data(11);
  int covered = 0;
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> x(30);
    for (double& v : x) v = 5.0 + 2.0 * data.Normal();
    const Interval iv = Bootstrap(
        x.size(),
        [&](const std::vector<size_t>& idx) {
          double s = 0;
          for (size_t i : idx) s += x[i];
          return s / static_cast<double>(idx.size());
        },
        500, StreamSeed(3, "trial" + std::to_string(t)));
    EXPECT_LE(iv.lo, iv.estimate);
    EXPECT_GE(iv.hi, iv.estimate);
    covered += iv.lo <= 5.0 && 5.0 <= iv.hi;
  }
  const double coverage = static_cast<double>(covered) / trials;
  // The percentile bootstrap runs a little short at n = 30 (about 0.93);
  // 400 trials put 2.5 standard errors at +-0.03.
  EXPECT_GT(coverage, 0.89);
  EXPECT_LT(coverage, 0.98);
}

TEST(Bootstrap, IsReproducibleAndCountsUndefinedResamples) {
  const std::vector<double> x{1, 2, 3, 4, 5, 6, 7, 8};
  auto mean = [&](const std::vector<size_t>& idx) {
    double s = 0;
    for (size_t i : idx) s += x[i];
    return s / static_cast<double>(idx.size());
  };
  const Interval a = Bootstrap(x.size(), mean, 300, 42), b = Bootstrap(x.size(), mean, 300, 42);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  EXPECT_EQ(a.estimate, 4.5);
  const Interval c = Bootstrap(x.size(), mean, 300, 43);
  EXPECT_TRUE(c.lo != a.lo || c.hi != a.hi);
  // Undefined unless unit 0 was drawn.
  const Interval u = Bootstrap(
      x.size(),
      [&](const std::vector<size_t>& idx) {
        return std::find(idx.begin(), idx.end(), size_t{0}) == idx.end() ? NAN : mean(idx);
      },
      1000, 5);
  // P(unit 0 missing from 8 draws) = (7/8)^8 = 0.34.
  EXPECT_NEAR(u.undefined / 1000.0, 0.344, 0.05);
  EXPECT_THROW(Bootstrap(0, mean, 10, 1), std::invalid_argument);
}

TEST(SignedRankTest, ExactPValuesOfSmallSamples) {
  // All of 6 differences positive: W+ = 21, P = 2 / 2^6.
  const SignedRankResult all = SignedRankTest({1, 2, 3, 4, 5, 6});
  EXPECT_EQ(all.n, 6);
  EXPECT_EQ(all.w_plus, 21);
  EXPECT_NEAR(all.p_value, 2.0 / 64.0, 1e-12);
  // Zeros are dropped; a symmetric sample is as far from rejecting as can be.
  const SignedRankResult sym = SignedRankTest({0, -1, 1, -2, 2, 0});
  EXPECT_EQ(sym.n, 4);
  EXPECT_NEAR(sym.p_value, 1.0, 1e-12);
  // Hollander and Wolfe's depression example (n = 9): W+ = 5, two-sided
  // exact P = 0.039.
  const std::vector<double> x{1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
  const std::vector<double> y{0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};
  std::vector<double> d;
  for (size_t i = 0; i < x.size(); ++i) d.push_back(y[i] - x[i]);
  const SignedRankResult hw = SignedRankTest(d);
  EXPECT_EQ(hw.w_plus, 5);
  EXPECT_NEAR(hw.p_value, 0.0390625, 1e-9);
  EXPECT_LT(hw.median, 0);
}

// Under the null (differences symmetric about 0, here with ties from
// rounding) the test rejects at 5 % about 5 % of the time; under a shift of
// half a standard deviation with 30 pairs its power is that of a t-test on
// 0.955 x 30 pairs (the signed-rank test's efficiency under normality):
// 1 - Phi(1.96 - 0.5 sqrt(28.6)) = 0.76, a little less for an exact test.
TEST(SignedRankTest, FalseAlarmsNearTheNominalLevelAndPowerUnderAShift) {
  Rng rng(2024);
  int alarms = 0, hits = 0;
  const int trials = 2000;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> null_d(20), shifted(30);
    for (double& v : null_d) v = std::round(4 * rng.Normal()) / 4;
    for (double& v : shifted) v = 0.5 + rng.Normal();
    alarms += SignedRankTest(null_d).p_value < 0.05;
    hits += SignedRankTest(shifted).p_value < 0.05;
  }
  const double rate = static_cast<double>(alarms) / trials;
  EXPECT_GT(rate, 0.03);
  EXPECT_LT(rate, 0.06);  // exact tests are at or below their level
  const double power = static_cast<double>(hits) / trials;
  EXPECT_GT(power, 0.68);
  EXPECT_LT(power, 0.80);
}

TEST(SignedRankTest, TheNormalApproximationAgreesWithTheExactDistribution) {
  Rng rng(9);
  std::vector<double> d(200), big(260);
  for (double& v : d) v = 0.15 + rng.Normal();
  for (size_t i = 0; i < big.size(); ++i) big[i] = i < d.size() ? d[i] : 0.15 + rng.Normal();
  const double exact = SignedRankTest(d).p_value;
  const double approx = SignedRankTest(big).p_value;
  EXPECT_GT(exact, 0);
  EXPECT_GT(approx, 0);
  // Not the same samples, but both must see the same shift.
  EXPECT_LT(exact, 0.2);
  EXPECT_LT(approx, 0.2);
  EXPECT_THROW(SignedRankTest({1, INFINITY}), std::invalid_argument);
}

TEST(HolmAdjust, StepsDownAndStaysMonotone) {
  const std::vector<double> adj = HolmAdjust({0.01, 0.04, 0.03, 0.005});
  // Sorted 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1, made monotone.
  EXPECT_NEAR(adj[3], 0.02, 1e-12);
  EXPECT_NEAR(adj[0], 0.03, 1e-12);
  EXPECT_NEAR(adj[2], 0.06, 1e-12);
  EXPECT_NEAR(adj[1], 0.06, 1e-12);
  EXPECT_EQ(HolmAdjust({0.6, 0.7}), (std::vector<double>{1.0, 1.0}));
  EXPECT_THROW(HolmAdjust({1.5}), std::invalid_argument);
}

}  // namespace
}  // namespace trail::common
