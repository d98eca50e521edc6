#pragma once
/// A scenario over a population of worlds: what each world's run gave, and
/// the population's figures with their 95 % confidence intervals — the
/// distance to the first failure as a Kaplan-Meier survival curve,
/// interventions per km pooled over the worlds, the fraction driven to the
/// end without help, the per-frame tracking errors — so that a verdict does
/// not hinge on one chaotic run. The intervals are percentile bootstraps
/// over worlds with a seeded stream: a report made twice is the same.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "trail/common/inference.hpp"

namespace trail::batch {

struct SuiteCase;

/// Bootstrap resamples of every interval.
inline constexpr int kBootstrapResamples = 2000;

/// What one world's run gave (read from its report.json).
struct WorldRun {
  std::string name;        // the run's name (<scenario>.w<seed>)
  std::uint64_t seed{0};   // its world seed
  /// "passed", "failed" or "error" (no report: a crash, the time limit).
  std::string status;
  bool has_report{false};
  /// Arc length (m) to the first failure, and whether it was one: false
  /// when the first segment ended at the end of the route or the time
  /// limit (censored there, for the survival curve).
  double first_failure_m{0};
  bool failed{false};
  /// Autonomous distance (m) over every segment, and the restarts.
  double driven_m{0};
  int interventions{0};
  /// Reached the end of its route without a single intervention.
  bool unaided{false};
  /// Per-frame medians of the run (NaN when it has none).
  double median_overlap{0}, median_abs_lateral_m{0}, median_abs_heading_error_deg{0};
};

/// The world run of a suite case (its report, or an error without one).
WorldRun WorldRunOf(const SuiteCase& c);

/// The paired figures compared world by world, in this order: their keys
/// in summary.json and compare.json, with the direction that is better.
struct PairedMetric {
  const char* name;
  const char* unit;
  bool higher_is_better;
  /// The smallest change that matters (in its unit): the floor of the
  /// scale that makes scenarios' differences comparable when pooled.
  double resolution;
};
const std::vector<PairedMetric>& PairedMetrics();
/// The value of paired metric `name` for one world (NaN when it has none).
double PairedValue(const WorldRun& w, const std::string& name);

/// The mean of `values` with its 95 % percentile-bootstrap interval
/// (kBootstrapResamples draws from a stream seeded with `seed`).
common::Interval MeanWithInterval(const std::vector<double>& values, std::uint64_t seed);

/// A proportion's 95 % interval (Wilson's score interval, 1927): unlike a
/// bootstrap it does not collapse to a point when every world passed.
common::Interval WilsonInterval(int successes, int n, double z = 1.959963984540054);

/// A population's figures.
struct PopulationSummary {
  std::string name;   // the scenario's
  std::string file;   // its file
  int worlds{0};
  int passed{0}, failed{0}, errors{0};
  double pass_fraction_required{1};
  /// "passed" (at least pass_fraction_required of the worlds passed, none
  /// erred), "failed" or "error".
  std::string status;
  /// Kaplan-Meier median and quartiles of the first failure (m; NaN when
  /// the curve does not fall that far, its interval's hi then infinite).
  common::Interval first_failure_median_m, first_failure_q1_m, first_failure_q3_m;
  std::vector<common::SurvivalStep> survival;
  double longest_m{0};
  /// Restarts per km over all worlds' kilometres, and km between restarts.
  common::Interval interventions_per_km, km_between_interventions;
  common::Interval unaided_fraction;
  /// Means over the worlds of each run's per-frame medians.
  common::Interval median_overlap, median_abs_lateral_m, median_abs_heading_error_deg;
  std::vector<WorldRun> runs;
};

/// The figures of `runs` (a scenario's worlds, in seed order). The
/// bootstrap stream is seeded from the scenario's name.
PopulationSummary Summarise(const std::string& name, const std::string& file, const std::vector<WorldRun>& runs,
                            double pass_fraction_required);

/// The suite's cases grouped by scenario (SuiteCase::population), in the
/// order of their first case, each summarised. A scenario run on one world
/// is a population of one.
std::vector<PopulationSummary> Populations(const std::vector<SuiteCase>& cases);

/// As summary.json carries it (non-finite values as null).
nlohmann::json ToJson(const PopulationSummary& p);

/// A one-line verdict: "7 of 10 worlds passed (80 % needed): passed".
std::string VerdictLine(const PopulationSummary& p);

/// An SVG of survival curves (one per entry, with its label and colour),
/// distance on x, the fraction still going on y.
struct CurveSeries {
  std::string label;
  std::string colour;
  std::vector<common::SurvivalStep> steps;
  double longest{0};
};
std::string SurvivalSvg(const std::vector<CurveSeries>& curves, int width = 420, int height = 260);

}  // namespace trail::batch
