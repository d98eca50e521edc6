#pragma once
/// Stress sweeps: one scenario with any of its keys varied over a grid or
/// random samples, each point run with several seeds (every run its own
/// process, through the suite runner: -j, time limits, shards, resume), and
/// the metric plotted against each parameter (PNG and SVG in sweep.html).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "trail/batch/suite.hpp"
#include "trail/scenario/overrides.hpp"
#include "trail/specs/metrics.hpp"

namespace trail::batch {

/// One varied key (scenario/overrides.hpp).
using SweepParameter = scenario::VariedKey;
using scenario::WriteOverrideScenario;

/// A sweep file (strict YAML: unknown keys and bad values are errors naming
/// the file, the line and the key).
struct SweepSpec {
  std::string name;
  /// The base scenario file (absolute, or relative to the sweep file).
  std::string scenario;
  /// A metric of the run's report (the registry, specs::Metrics()).
  specs::Metric metric{specs::Metric::kAutonomousDistance};
  /// grid: every combination of the parameters' values; random: `samples`
  /// points drawn uniformly (ranges) or among the values (lists).
  std::string design{"grid"};
  int samples{10};
  /// Seed of the random design's stream.
  std::uint64_t seed{1};
  /// Each point is run once per scenario seed.
  std::vector<std::uint64_t> seeds{1};
  std::vector<SweepParameter> parameters;
  /// Scenario keys fixed for every run (YAML text of a map; "" for none).
  std::string overrides;
  /// The file it came from.
  std::string file;
};

/// Reads a sweep file; throws ScenarioError naming the file, line and key.
SweepSpec LoadSweep(const std::string& path);

/// One run of a sweep: a point of the design and a seed.
struct SweepRun {
  std::string name;                  // run (and scenario) name
  int point{0};                      // index of the design point
  std::vector<std::string> values;   // one per parameter
  std::uint64_t seed{1};
};

/// The design, in a fixed order (the same on every machine and shard).
std::vector<SweepRun> PlanSweep(const SweepSpec& spec);

/// Writes each run's scenario file into `dir` (an include of the base with
/// the run's values and seed) and returns their paths, in plan order.
/// Every file is loaded, so that a bad key fails before anything runs.
std::vector<std::string> WriteSweepScenarios(const SweepSpec& spec, const std::vector<SweepRun>& plan,
                                             const std::string& dir);

/// Runs the sweep: scenarios into <out>/scenarios, runs (a suite) into
/// <out>, then sweep.json, sweep.html and one plot per parameter
/// (plot_<key>.png / .svg). Returns the suite's cases.
std::vector<SuiteCase> RunSweep(const SweepSpec& spec, SuiteOptions suite,
                                const std::function<void(const SuiteProgress&)>& progress = {});

/// Writes sweep.json, sweep.html and the plots from `cases` (a sweep's or
/// its merged shards'); reads the plan from <out>/sweep_plan.json.
void WriteSweepReport(const std::vector<SuiteCase>& cases, const std::string& out_dir);

/// Merges the folders of a suite's or a sweep's shards into `out_dir`
/// (MergeSuites; for a sweep also its plan and sweep.html). `*sweep` (when
/// given) says whether they were a sweep's.
std::vector<SuiteCase> MergeShards(const std::vector<std::string>& shard_dirs, const std::string& out_dir,
                                   bool* sweep = nullptr);

}  // namespace trail::batch
