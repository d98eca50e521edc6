#pragma once
/// Controller tuning: a real derivative-free optimiser (NLopt) changes
/// planner and tracker keys to maximise the mean of a metric over a set of
/// scenarios and seeds. Each evaluation is a suite (every run its own
/// process, -j at a time, resumable), so a killed tuning run resumes too:
/// the optimiser's path is deterministic and finished evaluations are kept.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "trail/batch/suite.hpp"
#include "trail/common/inference.hpp"
#include "trail/specs/metrics.hpp"

namespace trail::batch {

/// One tuned key: its start value and bounds.
struct TuneParameter {
  std::string key;
  double start{0}, min{0}, max{1};
  /// Round to an integer when writing the scenario (e.g. particles).
  bool integer{false};
};

/// A tuning file (strict YAML, errors name the file, the line and the key).
struct TuneSpec {
  std::string name;
  /// Scenario files (absolute, or relative to the tuning file).
  std::vector<std::string> scenarios;
  std::vector<std::uint64_t> seeds{1};
  /// World seeds held out of the tuning (`holdout_seeds`, none of them in
  /// `seeds`): the start and the best are run on them afterwards, and the
  /// best is written as tuned only when it is significantly better there.
  std::vector<std::uint64_t> holdout_seeds;
  /// The metric maximised: its mean over every scenario and seed.
  specs::Metric objective{specs::Metric::kAutonomousDistance};
  /// NLopt's derivative-free algorithm: bobyqa, cobyla, neldermead, sbplx
  /// (local, bounded) or direct (DIRECT-L, global).
  std::string algorithm{"bobyqa"};
  int max_evaluations{20};
  /// Stop when an evaluation improves the objective by less than this.
  double tolerance{1e-3};
  std::vector<TuneParameter> parameters;
  /// Scenario keys fixed for every run (YAML text of a map; "" for none).
  std::string overrides;
  std::string file;
};

/// Reads a tuning file; throws ScenarioError naming the file, line and key.
TuneSpec LoadTune(const std::string& path);

/// One evaluation of the objective.
struct TuneEvaluation {
  std::vector<double> x;
  double value{0};
  /// Runs that erred count as 0 in the mean; how many did.
  int errors{0};
};

/// The best against the start on the held-out worlds: per scenario and
/// held-out seed, the objective's difference (best - start).
struct HoldoutCheck {
  int pairs{0};
  double start_mean{0}, best_mean{0};
  /// The mean difference with its 95 % bootstrap interval, and the
  /// two-sided signed-rank p-value.
  common::Interval difference;
  double p_value{1};
  /// Better on the held-out worlds at the 5 % level.
  bool confirmed{false};
};

struct TuneResult {
  std::vector<TuneEvaluation> history;  // in the optimiser's order; [0] is the start
  std::vector<double> best_x;
  double best_value{0};
  /// NLopt's reason for stopping.
  std::string stopped_by;
  /// With holdout_seeds: the check (tuned scenarios are written only when
  /// it confirms the best).
  std::optional<HoldoutCheck> holdout;
};

/// Maximises `objective` over the box of `parameters` from their start
/// values with `algorithm`, at most `max_evaluations` calls, the first at
/// the start (so the best is never worse than the start).
TuneResult Maximise(const std::vector<TuneParameter>& parameters, const std::string& algorithm, int max_evaluations,
                    double tolerance, const std::function<double(const std::vector<double>&)>& objective);

/// Runs the tuning: each evaluation's runs in <out>/evals/NNN (a suite),
/// then tune.json (history, best), convergence.png / .svg, tune.html and,
/// per scenario, <out>/tuned/<name>_tuned.yaml with the best values — with
/// holdout_seeds only when the held-out runs (<out>/holdout/start, best)
/// confirm it.
/// `progress` is called after each evaluation with its number, itself and
/// the best value so far.
TuneResult RunTune(const TuneSpec& spec, SuiteOptions suite,
                   const std::function<void(int evaluation, const TuneEvaluation&, double best)>& progress = {});

/// What the held-out check found, one sentence (or that there was none).
std::string HoldoutLine(const TuneSpec& spec, const TuneResult& result);

}  // namespace trail::batch
