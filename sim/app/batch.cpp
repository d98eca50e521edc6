// trailbed suite | sweep | tune | merge: many runs, each its own
// `trailbed run` process.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "trail/batch/suite.hpp"
#include "trail/batch/sweep.hpp"
#include "trail/batch/tune.hpp"
#include "trail/common/progress.hpp"

namespace trail::app {
namespace fs = std::filesystem;

namespace {

// The outcome lines of a suite, and its exit code: 0 all passed, 3 some
// failed or erred.
int SuiteOutcome(const std::vector<batch::SuiteCase>& cases, const std::string& out) {
  size_t passed = 0;
  for (const batch::SuiteCase& c : cases) {
    passed += c.status == batch::SuiteStatus::kPassed;
    if (c.status != batch::SuiteStatus::kPassed)
      std::printf("%s %s: %s\n", c.status == batch::SuiteStatus::kFailed ? "FAILED" : "ERROR ", c.name.c_str(),
                  c.message.c_str());
  }
  std::printf("%zu of %zu scenarios passed; junit: %s, summary: %s\n", passed, cases.size(),
              (fs::path(out) / "junit.xml").string().c_str(), (fs::path(out) / "summary.html").string().c_str());
  return passed == cases.size() ? 0 : kExpectationsNotMet;
}

// The options of the commands that run many runs; `shard`: also --shard
// and --rerun.
void AddRunnerOptions(CLI::App* cmd, batch::SuiteOptions& o, const std::string& out_default, std::string* shard) {
  cmd->add_option("-j,--jobs", o.jobs, "Runs at the same time")->check(CLI::Range(1, 256));
  cmd->add_option("--out", o.out_dir, "Output folder (default: " + out_default + ")");
  cmd->add_option("--timeout", o.timeout_s, "Wall time (s) after which a run is killed (an error; scores 0 in tune)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--trailbed", o.trailbed, "The trailbed executable each run is (default: this one)");
  if (!shard) return;
  cmd->add_option("--shard", *shard, "Run only shard K of N (K/N): every N-th run in a fixed order");
  cmd->add_flag("--rerun", o.rerun, "Rerun runs that already have a result in --out");
}

// The options with the shard parsed and the executable found.
batch::SuiteOptions Completed(batch::SuiteOptions o, const std::string& shard) {
  if (!shard.empty()) o.shard = batch::Shard::Parse(shard);
  if (o.trailbed.empty()) o.trailbed = fs::read_symlink("/proc/self/exe").string();
  return o;
}

// Progress lines of a suite or sweep.
std::function<void(const batch::SuiteProgress&)> Progress(common::ProgressPrinter& printer, const std::string& what) {
  return [&printer, what](const batch::SuiteProgress& p) {
    printer.Update(what + " " + batch::ProgressLine(p, 20), p.finished.empty() ? "" : what + ": " + p.finished);
  };
}

}  // namespace

std::vector<Command> AddBatch(CLI::App& app) {
  std::vector<Command> commands;
  {
    struct Options {
      batch::SuiteOptions suite;
      std::string shard;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cli = app.add_subcommand("suite", "Run many scenarios, each in its own process; junit.xml + summary");
    cli->add_option("inputs", o->suite.inputs, "Scenario files or folders of *.yaml")->required();
    AddRunnerOptions(cli, o->suite, "trailbed-out/suite", &o->shard);
    commands.push_back({cli, [o] {
                          const batch::SuiteOptions options = Completed(o->suite, o->shard);
                          common::ProgressPrinter printer;
                          const auto cases = batch::RunSuite(options, Progress(printer, "suite"));
                          printer.Done();
                          return SuiteOutcome(cases, options.out_dir);
                        }});
  }
  {
    struct Options {
      std::string file, shard;
      batch::SuiteOptions suite;
    };
    auto o = std::make_shared<Options>();
    o->suite.out_dir.clear();
    CLI::App* cli = app.add_subcommand("sweep", "Vary scenario keys over a grid or random samples, plot the metric");
    cli->add_option("file", o->file, "Sweep YAML file")->required();
    AddRunnerOptions(cli, o->suite, "trailbed-out/sweep_<name>", &o->shard);
    commands.push_back({cli, [o] {
                          batch::SuiteOptions options = Completed(o->suite, o->shard);
                          const batch::SweepSpec spec = batch::LoadSweep(o->file);
                          if (options.out_dir.empty()) options.out_dir = OutputDir("", "sweep_" + spec.name);
                          common::ProgressPrinter printer;
                          const auto cases = batch::RunSweep(spec, options, Progress(printer, "sweep"));
                          printer.Done();
                          size_t errors = 0;
                          for (const auto& c : cases) errors += c.status == batch::SuiteStatus::kError;
                          std::printf("sweep '%s': %zu runs (%zu errors) of %s; report: %s\n", spec.name.c_str(),
                                      cases.size(), errors, std::string(specs::Info(spec.metric).name).c_str(),
                                      (fs::path(options.out_dir) / "sweep.html").string().c_str());
                          return errors == 0 ? 0 : kExpectationsNotMet;
                        }});
  }
  {
    struct Options {
      std::string file;
      batch::SuiteOptions suite;
    };
    auto o = std::make_shared<Options>();
    o->suite.out_dir.clear();
    CLI::App* cli = app.add_subcommand("tune", "Maximise a metric over scenarios and seeds by changing keys (NLopt)");
    cli->add_option("file", o->file, "Tuning YAML file")->required();
    AddRunnerOptions(cli, o->suite, "trailbed-out/tune_<name>", nullptr);
    commands.push_back({cli, [o] {
                          batch::SuiteOptions options = Completed(o->suite, "");
                          const batch::TuneSpec spec = batch::LoadTune(o->file);
                          if (options.out_dir.empty()) options.out_dir = OutputDir("", "tune_" + spec.name);
                          const std::string objective(specs::Info(spec.objective).name);
                          std::printf("trailbed: tuning '%s' (%s, at most %d evaluations of %zu runs each)\n",
                                      spec.name.c_str(), spec.algorithm.c_str(), spec.max_evaluations,
                                      spec.scenarios.size() * spec.seeds.size());
                          std::fflush(stdout);
                          const auto start = std::chrono::steady_clock::now();
                          const batch::TuneResult r =
                              batch::RunTune(spec, options, [&](int n, const batch::TuneEvaluation& e, double best) {
                                const double wall =
                                    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
                                std::string values;
                                for (size_t k = 0; k < spec.parameters.size(); ++k) {
                                  char buf[96];
                                  std::snprintf(buf, sizeof buf, "%s%s=%.4g", k ? ", " : "",
                                                spec.parameters[k].key.c_str(), e.x[k]);
                                  values += buf;
                                }
                                // Every evaluation is a line (a person reads the
                                // optimiser's path); the ETA assumes every
                                // evaluation takes as long as those so far.
                                std::fprintf(stderr, "tune: evaluation %d/%d  %s -> %.4g (best %.4g)  ETA %s\n", n + 1,
                                             spec.max_evaluations, values.c_str(), e.value, best,
                                             common::Duration(wall / (n + 1) * (spec.max_evaluations - n - 1)).c_str());
                              });
                          std::printf("best mean %s: %.4g (start %.4g) after %zu evaluations (%s)\n",
                                      objective.c_str(), r.best_value, r.history.front().value, r.history.size(),
                                      r.stopped_by.c_str());
                          for (size_t k = 0; k < spec.parameters.size(); ++k)
                            std::printf("  %s: %.6g\n", spec.parameters[k].key.c_str(), r.best_x[k]);
                          std::printf("report: %s; tuned scenarios in %s\n",
                                      (fs::path(options.out_dir) / "tune.html").string().c_str(),
                                      (fs::path(options.out_dir) / "tuned").string().c_str());
                          return 0;
                        }});
  }
  {
    struct Options {
      std::vector<std::string> dirs;
      std::string out;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cli = app.add_subcommand("merge", "Combine the output folders of a suite's (or a sweep's) shards");
    cli->add_option("folders", o->dirs, "Shard output folders")->required();
    cli->add_option("--out", o->out, "Merged output folder")->required();
    commands.push_back({cli, [o] {
                          bool sweep = false;
                          const auto cases = batch::MergeShards(o->dirs, o->out, &sweep);
                          if (sweep) std::printf("sweep report: %s\n", (fs::path(o->out) / "sweep.html").string().c_str());
                          return SuiteOutcome(cases, o->out);
                        }});
  }
  return commands;
}

}  // namespace trail::app
