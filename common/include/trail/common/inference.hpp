#pragma once
/// Statistics over populations of runs: survival curves of the distance to
/// the first failure, bootstrap confidence intervals, the paired
/// signed-rank test and a correction for testing many hypotheses at once.
/// Every random draw comes from a seeded Rng, so a report made twice is the
/// same.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace trail::common {

/// One step of a Kaplan-Meier curve: at `distance`, `events` of the
/// `at_risk` runs still going failed, and the estimated probability of
/// going beyond it is `survival`.
struct SurvivalStep {
  double distance{0};
  int at_risk{0};
  int events{0};
  double survival{1};
};

/// The Kaplan-Meier product-limit estimate (Kaplan and Meier 1958) of
/// S(d) = P(the first failure lies beyond d), from each run's distance and
/// whether it ended by a failure (true) or was censored there (false: it
/// reached the end of its trail, or its time ran out, without failing).
/// A censored run at the distance of a failure counts as still at risk
/// there, the usual convention.
class SurvivalCurve {
 public:
  SurvivalCurve(const std::vector<double>& distance, const std::vector<bool>& failed);

  /// S(d): a step function, right-continuous, 1 before the first failure.
  double At(double d) const;
  /// The distance by which a fraction `p` of runs have failed: the smallest
  /// step distance with S <= 1 - p (p = 0.5: the median). NaN when the
  /// curve never falls that far (too many runs censored first).
  double FailureQuantile(double p) const;
  const std::vector<SurvivalStep>& steps() const { return steps_; }
  /// The longest distance observed, failed or censored.
  double longest() const { return longest_; }
  size_t runs() const { return runs_; }

 private:
  std::vector<SurvivalStep> steps_;
  double longest_{0};
  size_t runs_{0};
};

/// A statistic with a two-sided confidence interval.
struct Interval {
  double estimate{0};
  double lo{0};
  double hi{0};
  /// Resamples on which the statistic was undefined (NaN), left out.
  int undefined{0};
};

/// Percentile bootstrap (Efron 1979) of `statistic` over n units (worlds):
/// `resamples` draws of n indices with replacement from a stream seeded
/// with `seed`; the interval is the (1 - level) / 2 and (1 + level) / 2
/// quantiles of the statistic over the draws. `statistic` receives the
/// drawn indices (repeats included) and may return NaN where it is not
/// defined; `estimate` is its value on the indices 0..n-1.
Interval Bootstrap(size_t n, const std::function<double(const std::vector<size_t>&)>& statistic, int resamples,
                   std::uint64_t seed, double level = 0.95);

/// Wilcoxon's signed-rank test (1945) of paired differences against a
/// distribution symmetric about zero. Zero differences are dropped
/// (Wilcoxon's own rule); ties among the rest get their mean rank. The
/// p-value is two-sided and exact — from the permutation distribution of
/// the rank sum, ties included — up to 200 non-zero differences, beyond
/// that by the normal approximation with the tie correction.
struct SignedRankResult {
  int n{0};               // non-zero differences
  double w_plus{0};       // sum of the ranks of the positive differences
  double p_value{1};      // two-sided
  double median{0};       // Hodges-Lehmann estimate: median of the Walsh averages
};
SignedRankResult SignedRankTest(const std::vector<double>& differences);

/// Holm's step-down adjustment (1979) of p-values for testing them all at
/// once: an adjusted p below alpha keeps the family-wise error rate at
/// alpha. In the order given.
std::vector<double> HolmAdjust(const std::vector<double>& p_values);

}  // namespace trail::common
