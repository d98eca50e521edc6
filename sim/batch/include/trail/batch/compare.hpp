#pragma once
/// `trailbed compare BASE CANDIDATE`: two suite outputs over the same
/// worlds (two builds, or two configurations) compared world by world. Each
/// scenario's paired metrics (population.hpp, PairedMetrics) get the paired
/// differences' bootstrap interval and Wilcoxon's signed-rank test; the
/// p-values of every scenario and metric are adjusted together (Holm), and
/// a metric, a scenario and the whole comparison are called better, worse
/// or the same (no detectable difference).

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "trail/batch/population.hpp"

namespace trail::batch {

/// One metric of one scenario compared.
struct MetricComparison {
  std::string metric;
  std::string unit;
  bool higher_is_better{true};
  /// Worlds where both runs have the metric.
  int n{0};
  double base_mean{0}, candidate_mean{0};
  /// Candidate minus base: its mean with a bootstrap interval, and the
  /// Hodges-Lehmann median of the signed-rank test.
  common::Interval mean_difference;
  double median_difference{0};
  /// The differences' standard deviation (0 for one world).
  double sd_difference{0};
  /// Worlds where the two differ at all (the signed-rank test's n).
  int differing{0};
  double p_value{1}, p_adjusted{1};
  /// "better", "worse" or "same": better or worse when the test is
  /// significant after the correction and the shift (the Hodges-Lehmann
  /// median difference) is at least `resolution`, the smallest change that
  /// matters (PairedMetric::resolution; for the pooled tests a fifth of a
  /// scale unit, Cohen's small effect). A significant shift below it is
  /// "same", marked below_resolution.
  std::string verdict{"same"};
  double resolution{0};
  bool below_resolution{false};
  /// The smallest shift of the mean this population detects with 80 %
  /// power at the corrected level (normal approximation from the scatter of
  /// the differences); infinite when even a change of every world in one
  /// direction could not reach it (too few worlds for the number of tests).
  double detectable{0};
};

struct ScenarioComparison {
  std::string name;
  std::string verdict{"same"};
  /// Worlds run by both, and the names only one of them ran.
  int paired{0};
  std::vector<std::string> unpaired;
  std::string base_status, candidate_status;
  /// Paired worlds whose run erred (a crash, the time limit: no report, so
  /// no metric to pair). A candidate that errs in more of them than the
  /// base is worse, whatever its metrics say.
  int base_errors{0}, candidate_errors{0};
  std::vector<MetricComparison> metrics;
  /// For the page: both populations.
  PopulationSummary base, candidate;
};

struct Comparison {
  std::string verdict{"same"};
  double alpha{0.05};
  /// Every test made (the overall ones and each scenario's), adjusted
  /// together.
  int tests{0};
  /// Each metric over every paired world of every scenario: the
  /// differences in units of their scenario's scale (the standard
  /// deviation of the metric over the scenario's worlds, base and candidate
  /// together, at least the metric's resolution), so that one test sees a
  /// change too small for any scenario's few worlds. Means and differences
  /// here are in those units.
  std::vector<MetricComparison> overall;
  std::vector<ScenarioComparison> scenarios;
  /// Scenarios only one of the two ran.
  std::vector<std::string> unmatched;
};

/// The populations of a suite's output folder (its summary.json) or of a
/// baseline folder (baseline.json); throws common::InputError naming the
/// file for anything that is neither.
std::vector<PopulationSummary> ReadPopulations(const std::string& suite_dir);

/// Compares `candidate` against `base` at family-wise level `alpha`.
/// Throws common::InputError when no scenario and world is in both.
Comparison Compare(const std::vector<PopulationSummary>& base, const std::vector<PopulationSummary>& candidate,
                   double alpha = 0.05);

/// Writes `dir` as a baseline (an output folder of the command
/// "baseline", replaced whole): baseline.json with `provenance` (what made
/// it: build, date, population) and every population's worlds — only what
/// the runs determine, no wall times, so a re-based baseline's diff shows
/// what changed.
void WriteBaseline(const std::vector<SuiteCase>& cases, const std::string& dir, const nlohmann::json& provenance);

/// How often `n` worlds per scenario would have reached the comparison's
/// verdict: for each size, `draws` seeded random choices of n of each
/// scenario's paired worlds (without replacement; the same worlds for base
/// and candidate), each compared as Compare does. A statement about these
/// populations' worlds: at the full size it is the comparison itself.
struct DetectionRate {
  int worlds{0};
  /// Draws made (1 where n is every paired world: there is one choice).
  int draws{0};
  /// Fraction of the draws whose overall verdict was worse / better.
  double worse{0}, better{0};
  /// Per scenario, the fraction of draws calling it worse / better.
  std::vector<std::pair<std::string, std::pair<double, double>>> scenarios;
  /// Per metric, the fraction of draws in which it was called worse /
  /// better anywhere (pooled or in a scenario): which metrics carry the
  /// verdict.
  std::vector<std::pair<std::string, std::pair<double, double>>> metrics;
};

/// DetectionRate for each of `sizes` (each in [2, the fewest paired worlds
/// of any scenario]; throws common::InputError otherwise).
std::vector<DetectionRate> DetectionByPopulation(const std::vector<PopulationSummary>& base,
                                                 const std::vector<PopulationSummary>& candidate,
                                                 const std::vector<int>& sizes, int draws, double alpha = 0.05);
nlohmann::json ToJson(const std::vector<DetectionRate>& rates);
std::string DetectionText(const std::vector<DetectionRate>& rates);

/// compare.json: {"verdict": ..., "scenarios": [...]}.
nlohmann::json ToJson(const Comparison& c);
/// The page: a verdict table, paired survival curves and a scatter of each
/// world's first failure, base against candidate; `rates` (when given) as
/// a table of detection by population size.
std::string ComparisonHtml(const Comparison& c, const std::string& base_label, const std::string& candidate_label,
                           const std::vector<DetectionRate>& rates = {});
/// The text a person reads: one line per scenario, a line per metric that
/// moved, the overall verdict.
std::string ComparisonText(const Comparison& c);

}  // namespace trail::batch
