#pragma once
// The subcommands of `trailbed`, one file each: each adds its options to
// the command line and returns what runs it. They parse, call the
// libraries and print; the logic is in the libraries.

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "trail/specs/scenario.hpp"

namespace trail::app {

/// Exit codes: 0 done (every expectation met), 3 done but an expectation
/// missed (or a suite's run failed or erred), 2 bad input, 1 any other error.
constexpr int kExpectationsNotMet = 3;
/// 4: `compare` (or `suite --against`) found the candidate significantly worse.
constexpr int kWorse = 4;

struct Command {
  CLI::App* cli{nullptr};
  std::function<int()> run;
};

Command AddRun(CLI::App& app);
Command AddReplay(CLI::App& app);
Command AddWorld(CLI::App& app);
Command AddView(CLI::App& app);
Command AddRender(CLI::App& app);
Command AddFindTrail(CLI::App& app);
Command AddEvalImages(CLI::App& app);
Command AddRealism(CLI::App& app);
Command AddDataset(CLI::App& app);
Command AddEval(CLI::App& app);
Command AddCheck(CLI::App& app);
Command AddReference(CLI::App& app);
std::vector<Command> AddBatch(CLI::App& app);  // suite, sweep, tune, compare, merge

/// The scenario at `path`, or the embedded default one when it is empty.
specs::Scenario ScenarioAt(const std::string& path);
/// "trailbed-out/<a>/<b>" unless `dir` is given.
std::string OutputDir(const std::string& dir, const std::string& a, const std::string& b = "");

}  // namespace trail::app
