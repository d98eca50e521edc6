// trailbed suite | sweep | tune | merge: many runs, each its own
// `trailbed run` process.

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "trail/batch/compare.hpp"
#include "trail/batch/population.hpp"
#include "trail/batch/suite.hpp"
#include "trail/batch/sweep.hpp"
#include "trail/batch/tune.hpp"
#include "trail/common/files.hpp"
#include "trail/common/json_text.hpp"
#include "trail/common/output.hpp"
#include "trail/common/progress.hpp"
#include "trail/loop/dataset.hpp"

namespace trail::app {
namespace fs = std::filesystem;

namespace {

// The outcome lines of a suite, and its exit code: 0 every scenario passed
// (for one of many worlds: its population did), 3 some failed or erred.
int SuiteOutcome(const std::vector<batch::SuiteCase>& cases, const std::string& out) {
  const std::vector<batch::PopulationSummary> populations = batch::Populations(cases);
  size_t passed = 0;
  for (const batch::PopulationSummary& p : populations) {
    passed += p.status == "passed";
    const bool many = p.worlds > 1;
    if (many) std::printf("%s: %s\n", p.name.c_str(), batch::VerdictLine(p).c_str());
    for (const batch::SuiteCase& c : cases) {
      if (c.population != p.name && !(c.population.empty() && c.name == p.name)) continue;
      if (c.status == batch::SuiteStatus::kPassed) continue;
      std::printf("%s%s %s: %s\n", many ? "  " : "", c.status == batch::SuiteStatus::kFailed ? "FAILED" : "ERROR ",
                  c.name.c_str(), c.message.c_str());
    }
  }
  std::printf("%zu of %zu scenarios passed (%zu runs); junit: %s, summary: %s\n", passed, populations.size(),
              cases.size(), (fs::path(out) / "junit.xml").string().c_str(),
              (fs::path(out) / "summary.html").string().c_str());
  return passed == populations.size() ? 0 : kExpectationsNotMet;
}

// The suite's command line as far as it decides the results.
std::string CommandLine(const batch::SuiteOptions& options) {
  std::string c = "trailbed suite";
  if (options.worlds > 0) c += " --worlds " + std::to_string(options.worlds);
  for (const auto& [key, value] : options.set) c += " --set " + key + "=" + value;
  return c;
}

// What a baseline records of how it was made.
nlohmann::json Provenance(const batch::SuiteOptions& options, const std::vector<batch::SuiteCase>& cases) {
  char build[32];
  std::snprintf(build, sizeof build, "%016llx", static_cast<unsigned long long>(batch::BuildDigest(options.trailbed)));
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  nlohmann::json worlds = nlohmann::json::object();
  for (const batch::PopulationSummary& p : batch::Populations(cases)) {
    std::uint64_t first = p.runs.empty() ? 0 : p.runs.front().seed;
    worlds[p.name] = {{"worlds", p.worlds}, {"first_seed", first}};
  }
  return {{"build_digest", build},
          {"created_utc", date},
          {"command", CommandLine(options)},
          {"populations", worlds}};
}

// --worlds N of a sweep or a tuning: N world seeds in place of the file's.
void AddWorldsOption(CLI::App* cmd, int& worlds, const std::string& what) {
  cmd->add_option("--worlds", worlds, "Run every point on N worlds: the file's " + what +
                                          " become N seeds from its first one")
      ->check(CLI::Range(1, 1000));
}

std::vector<std::uint64_t> Worlds(std::uint64_t first, int n) {
  std::vector<std::uint64_t> seeds;
  for (int k = 0; k < n; ++k) seeds.push_back(first + static_cast<std::uint64_t>(k));
  return seeds;
}

// Prints the comparison and writes its JSON and page where asked.
void WriteComparison(const batch::Comparison& c, const std::string& base, const std::string& candidate,
                     const std::string& json, const std::string& html,
                     const std::vector<batch::DetectionRate>& rates = {}) {
  std::fputs(batch::ComparisonText(c).c_str(), stdout);
  if (!rates.empty()) std::fputs(batch::DetectionText(rates).c_str(), stdout);
  if (!json.empty()) {
    nlohmann::json j = batch::ToJson(c);
    if (!rates.empty()) j["detection_by_population"] = batch::ToJson(rates);
    common::WriteFileAtomically(json, common::JsonText(j));
  }
  if (!html.empty()) common::WriteFileAtomically(html, batch::ComparisonHtml(c, base, candidate, rates));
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
      std::string shard, against, rebase;
      std::vector<std::string> set;
      double alpha{0.05};
    };
    auto o = std::make_shared<Options>();
    CLI::App* cli = app.add_subcommand("suite", "Run many scenarios, each in its own process; junit.xml + summary");
    cli->add_option("inputs", o->suite.inputs, "Scenario files or folders of *.yaml")->required();
    AddRunnerOptions(cli, o->suite, "trailbed-out/suite", &o->shard);
    cli->add_option("--worlds", o->suite.worlds,
                    "Run every scenario on N worlds (seeds from population.first_seed; default: each file's "
                    "population.worlds)")
        ->check(CLI::Range(1, 1000));
    cli->add_option("--against", o->against,
                    "A baseline (or a suite's output) to compare with world by world: exit 4 on a significant "
                    "regression (compare.json, compare.html in --out)");
    cli->add_option("--rebase", o->rebase, "Write the results as a new baseline into this folder");
    cli->add_option("--set", o->set,
                    "KEY=VALUE: set a scenario key in every run (repeatable; e.g. tracker.particles=25), to compare "
                    "a configuration with --against over the same worlds");
    cli->add_option("--alpha", o->alpha, "Family-wise significance level of --against")->check(CLI::Range(1e-6, 0.5));
    commands.push_back({cli, [o] {
                          batch::SuiteOptions options = Completed(o->suite, o->shard);
                          for (const std::string& text : o->set) options.set.push_back(batch::ParseSetting(text));
                          // Both are checked before hours of runs.
                          std::vector<batch::PopulationSummary> base;
                          if (!o->against.empty()) base = batch::ReadPopulations(o->against);
                          if (!o->rebase.empty()) common::RequireReplaceable(o->rebase, "baseline");
                          common::ProgressPrinter printer;
                          const auto cases = batch::RunSuite(options, Progress(printer, "suite"));
                          printer.Done();
                          const int outcome = SuiteOutcome(cases, options.out_dir);
                          if (!o->rebase.empty()) {
                            batch::WriteBaseline(cases, o->rebase, Provenance(options, cases));
                            std::printf("baseline: %s\n", (fs::path(o->rebase) / "baseline.json").string().c_str());
                          }
                          if (o->against.empty()) return outcome;
                          const batch::Comparison c = batch::Compare(base, batch::Populations(cases), o->alpha);
                          WriteComparison(c, o->against, options.out_dir, (fs::path(options.out_dir) / "compare.json").string(),
                                          (fs::path(options.out_dir) / "compare.html").string());
                          return c.verdict == "worse" ? kWorse : outcome;
                        }});
  }
  {
    struct Options {
      std::string file, shard;
      batch::SuiteOptions suite;
      int worlds{0};
    };
    auto o = std::make_shared<Options>();
    o->suite.out_dir.clear();
    CLI::App* cli = app.add_subcommand("sweep", "Vary scenario keys over a grid or random samples, plot the metric");
    cli->add_option("file", o->file, "Sweep YAML file")->required();
    AddRunnerOptions(cli, o->suite, "trailbed-out/sweep_<name>", &o->shard);
    AddWorldsOption(cli, o->worlds, "seeds");
    commands.push_back({cli, [o] {
                          batch::SuiteOptions options = Completed(o->suite, o->shard);
                          batch::SweepSpec spec = batch::LoadSweep(o->file);
                          if (o->worlds > 0) spec.seeds = Worlds(spec.seeds.front(), o->worlds);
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
      int worlds{0};
    };
    auto o = std::make_shared<Options>();
    o->suite.out_dir.clear();
    CLI::App* cli = app.add_subcommand("tune", "Maximise a metric over scenarios and seeds by changing keys (NLopt)");
    cli->add_option("file", o->file, "Tuning YAML file")->required();
    AddRunnerOptions(cli, o->suite, "trailbed-out/tune_<name>", nullptr);
    AddWorldsOption(cli, o->worlds, "training seeds (seeds)");
    commands.push_back({cli, [o] {
                          batch::SuiteOptions options = Completed(o->suite, "");
                          batch::TuneSpec spec = batch::LoadTune(o->file);
                          if (o->worlds > 0) {
                            spec.seeds = Worlds(spec.seeds.front(), o->worlds);
                            for (std::uint64_t seed : spec.holdout_seeds)
                              if (std::find(spec.seeds.begin(), spec.seeds.end(), seed) != spec.seeds.end())
                                throw common::InputError("--worlds " + std::to_string(o->worlds) + ": training seed " +
                                                         std::to_string(seed) + " is also in " + o->file +
                                                         "'s holdout_seeds (held-out worlds must be new to the tuning)");
                          }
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
                          std::printf("%s\n", batch::HoldoutLine(spec, r).c_str());
                          const bool tuned = !r.holdout || r.holdout->confirmed;
                          std::printf("report: %s%s%s\n", (fs::path(options.out_dir) / "tune.html").string().c_str(),
                                      tuned ? "; tuned scenarios in " : "",
                                      tuned ? (fs::path(options.out_dir) / "tuned").string().c_str() : "");
                          return 0;
                        }});
  }
  {
    struct Options {
      std::string base, candidate, json, html;
      double alpha{0.05};
      std::vector<int> power;
      int draws{200};
    };
    auto o = std::make_shared<Options>();
    CLI::App* cli = app.add_subcommand(
        "compare", "Compare two suites' results world by world: better, worse or the same (exit 4 when worse)");
    cli->add_option("base", o->base, "The base: a suite's output folder or a baseline")->required();
    cli->add_option("candidate", o->candidate, "The candidate: a suite's output folder or a baseline")->required();
    cli->add_option("--json", o->json, "Write the comparison as JSON here");
    cli->add_option("--html", o->html, "Write the comparison's page here");
    cli->add_option("--alpha", o->alpha, "Family-wise significance level")->check(CLI::Range(1e-6, 0.5));
    cli->add_option("--power", o->power,
                    "Population sizes (e.g. 4,6,8): how often that many of each scenario's worlds, drawn at random, "
                    "reach a verdict")
        ->delimiter(',');
    cli->add_option("--draws", o->draws, "Random draws of worlds per size for --power")->check(CLI::Range(1, 100000));
    commands.push_back({cli, [o] {
                          const auto base = batch::ReadPopulations(o->base);
                          const auto candidate = batch::ReadPopulations(o->candidate);
                          const batch::Comparison c = batch::Compare(base, candidate, o->alpha);
                          const std::vector<batch::DetectionRate> rates =
                              o->power.empty() ? std::vector<batch::DetectionRate>()
                                               : batch::DetectionByPopulation(base, candidate, o->power, o->draws,
                                                                              o->alpha);
                          WriteComparison(c, o->base, o->candidate, o->json, o->html, rates);
                          return c.verdict == "worse" ? kWorse : 0;
                        }});
  }
  {
    struct Options {
      std::vector<std::string> dirs;
      std::string out;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cli = app.add_subcommand("merge", "Combine the output folders of a suite's, a sweep's or a data set's shards");
    cli->add_option("folders", o->dirs, "Shard output folders")->required();
    cli->add_option("--out", o->out, "Merged output folder")->required();
    commands.push_back({cli, [o] {
                          if (!o->dirs.empty() && loop::IsDatasetFolder(o->dirs.front())) {
                            const loop::DatasetSummary s = loop::MergeDatasets(o->dirs, o->out);
                            std::printf("%d worlds, %ld frames; index: %s\n", s.worlds, s.frames,
                                        (fs::path(o->out) / "index.csv").string().c_str());
                            return 0;
                          }
                          bool sweep = false;
                          const auto cases = batch::MergeShards(o->dirs, o->out, &sweep);
                          if (sweep) std::printf("sweep report: %s\n", (fs::path(o->out) / "sweep.html").string().c_str());
                          return SuiteOutcome(cases, o->out);
                        }});
  }
  return commands;
}

}  // namespace trail::app
