#pragma once
/// Many scenarios in one go: each run in its own `trailbed run` process (a
/// crash or a hang is that run's error, the others go on), results written
/// one file per run and atomically (so a killed suite resumes where it
/// stopped), then junit.xml, summary.json and summary.html over them all.

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace trail::batch {

/// Which part of a suite this process runs (`--shard K/N`): the scenarios
/// whose place in the sorted list is K-1 modulo N.
struct Shard {
  int index{0};  // 0-based
  int count{1};

  /// Parses "K/N" (1 <= K <= N); throws std::invalid_argument naming the rule.
  static Shard Parse(const std::string& text);
  bool Holds(size_t position) const { return static_cast<int>(position % static_cast<size_t>(count)) == index; }
};

struct SuiteOptions {
  /// Scenario files to run (folders are searched for *.yaml, not recursively).
  std::vector<std::string> inputs;
  /// Where each run's folder, the per-run results and the summaries go.
  std::string out_dir{"trailbed-out/suite"};
  /// Runs at the same time (processes). >= 1.
  int jobs{1};
  /// Wall time (s) after which a run is killed and counted as an error. > 0.
  double timeout_s{3600};
  Shard shard;
  /// The trailbed executable each run is (default: this process's own).
  std::string trailbed;
  /// Rerun scenarios that already have a result (default: keep them).
  bool rerun{false};
  /// The command whose output out_dir is (its manifest): "suite", or the
  /// sweep or tuning that runs this suite inside its own output.
  std::string command{"suite"};
  /// Worlds per scenario (`--worlds N`); 0: each file's own
  /// `population.worlds`. A scenario of more than one world runs as
  /// <name>.w<seed>, one run per world (PopulationSpec).
  int worlds{0};
  /// `--set KEY=VALUE`: scenario keys (the sweep's syntax: `tracker.particles`,
  /// `lidars[0].max_range_m`) set in every run, on top of each file: a
  /// configuration compared with another over the same worlds. The world's
  /// own keys (name, seed, world.seed, population.*) cannot be set.
  std::vector<std::pair<std::string, std::string>> set;
};

/// `KEY=VALUE` as a --set pair; throws common::InputError naming the option.
std::pair<std::string, std::string> ParseSetting(const std::string& text);

/// How a scenario of a suite came out.
enum class SuiteStatus {
  kPassed,  ///< "passed": ran and met every expectation
  kFailed,  ///< "failed": ran and missed an expectation
  kError,   ///< "error": no report (bad input, a crash, a signal, the time limit)
};
std::string_view Name(SuiteStatus status);

/// One scenario's outcome.
struct SuiteCase {
  std::string name;
  std::string file;
  SuiteStatus status{SuiteStatus::kError};
  /// Why it failed or erred, one line per unmet expectation.
  std::string message;
  /// The run's report.json (null for an error).
  std::string report_json;
  /// Tail of the run's log (stdout and stderr).
  std::string log_tail;
  /// Digest of every file the run reads (the scenario, its includes, its
  /// props' meshes) and of the trailbed executable, so that a resumed suite
  /// reruns a scenario that changed or was built differently.
  std::uint64_t input_digest{0};
  double wall_time_s{0};
  /// Trail length (m), for the ETA.
  double weight{1};
  /// The scenario this run is a world of (its name), the world's seed, and
  /// the fraction of the scenario's worlds that must pass
  /// (population.pass_fraction). A scenario of one world is its own
  /// population.
  std::string population;
  std::uint64_t world_seed{0};
  double pass_fraction{1};
  /// The scenario file the run runs: `file`, or the world's own (written
  /// into <out>/worlds/, an include of `file` with its seed).
  std::string run_file;
};

/// The scenario files `inputs` name, sorted by path (a folder contributes its
/// *.yaml files); throws std::invalid_argument for a missing input or an
/// empty list.
std::vector<std::string> SuiteFiles(const std::vector<std::string>& inputs);

/// Progress as the suite goes: called after every finished run and about
/// once a second while runs go on.
struct SuiteProgress {
  size_t done{0}, total{0}, passed{0}, failed{0}, errors{0}, running{0};
  double elapsed_s{0};
  /// Estimated wall time (s) left; negative until a run has finished.
  double eta_s{-1};
  /// The run that has just finished ("NAME passed", "NAME failed: ...";
  /// empty for a periodic call).
  std::string finished;
};

/// Runs the suite; writes <out>/<name>/ per run (with result.json), then
/// <out>/junit.xml, summary.json and summary.html (each scenario's
/// population figures, population.hpp). A shard takes every N-th run of the
/// suite's worlds, not of its files. Every scenario is loaded
/// (and so checked) before any run starts: a bad file is an error of the
/// whole suite (ScenarioError). Returns the cases in SuiteFiles order.
std::vector<SuiteCase> RunSuite(const SuiteOptions& options,
                                const std::function<void(const SuiteProgress&)>& progress = {});

/// Combines shard folders' summary.json into `out_dir` (junit.xml,
/// summary.json, summary.html); throws std::invalid_argument for a folder
/// without a summary, or a scenario that two shards both ran.
std::vector<SuiteCase> MergeSuites(const std::vector<std::string>& shard_dirs, const std::string& out_dir);

/// Writes junit.xml, summary.json and summary.html for `cases` into `out_dir`.
void WriteSuiteReports(const std::vector<SuiteCase>& cases, const std::string& out_dir, double wall_time_s);

/// The digest of a trailbed executable (the build every result depends on).
std::uint64_t BuildDigest(const std::string& trailbed);

/// A progress line: "[#####-----] 4/10  3 passed, 1 failed, 0 errors  ETA 2m05s".
std::string ProgressLine(const SuiteProgress& p, int bar_width);

}  // namespace trail::batch
