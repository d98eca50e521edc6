#pragma once
/// Controller tuning: a real derivative-free optimiser (NLopt) changes
/// planner and tracker keys to maximise the mean of a metric over a set of
/// scenarios and seeds. Each evaluation is a suite (every run its own
/// process, -j at a time, resumable), so a killed tuning run resumes too:
/// the optimiser's path is deterministic and finished evaluations are kept.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "trail/batch/suite.hpp"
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

struct TuneResult {
  std::vector<TuneEvaluation> history;  // in the optimiser's order; [0] is the start
  std::vector<double> best_x;
  double best_value{0};
  /// NLopt's reason for stopping.
  std::string stopped_by;
};

/// Maximises `objective` over the box of `parameters` from their start
/// values with `algorithm`, at most `max_evaluations` calls, the first at
/// the start (so the best is never worse than the start).
TuneResult Maximise(const std::vector<TuneParameter>& parameters, const std::string& algorithm, int max_evaluations,
                    double tolerance, const std::function<double(const std::vector<double>&)>& objective);

/// Runs the tuning: each evaluation's runs in <out>/evals/NNN (a suite),
/// then tune.json (history, best), convergence.png / .svg, tune.html and,
/// per scenario, <out>/tuned/<name>_tuned.yaml with the best values.
/// `progress` is called after each evaluation with its number, itself and
/// the best value so far.
TuneResult RunTune(const TuneSpec& spec, SuiteOptions suite,
                   const std::function<void(int evaluation, const TuneEvaluation&, double best)>& progress = {});

}  // namespace trail::batch
