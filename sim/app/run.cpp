// trailbed run [SCENARIO] [--out DIR] [--record]: one closed-loop run.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "trail/common/output.hpp"
#include "trail/common/validation.hpp"
#include "trail/common/progress.hpp"
#include "trail/loop/closed_loop.hpp"

namespace trail::app {

Command AddRun(CLI::App& app) {
  struct Options {
    std::string scenario, out, robot;
    bool record{false};
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand("run", "Run a scenario in closed loop (default: the embedded default scenario)");
  cli->add_option("scenario", o->scenario, "Scenario YAML file");
  cli->add_option("--out", o->out, "Output directory (default: trailbed-out/<scenario name>)");
  cli->add_flag("--record", o->record, "Also write DIR/log: the frames, calibration and odometry trailbed replay reads");
  cli->add_option("--robot", o->robot,
                  "The robot software instead of the scenario's: python:module:Class (robot_software.python)");
  return {cli, [o] {
            specs::Scenario scenario = ScenarioAt(o->scenario);
            scenario.run.record = scenario.run.record || o->record;
            if (!o->robot.empty()) {
              if (o->robot.rfind("python:", 0) != 0)
                throw common::InputError("--robot " + o->robot + ": must be python:module:Class");
              scenario.robot_software.plugin.clear();
              scenario.robot_software.python = o->robot.substr(7);
              common::Within("robot_software", [&] { scenario.robot_software.Validate(); });
            }
            const std::string out = OutputDir(o->out, scenario.name);
            std::printf("trailbed: running scenario '%s' (%s)\n", scenario.name.c_str(),
                        o->scenario.empty() ? "embedded default" : o->scenario.c_str());
            std::fflush(stdout);
            common::ProgressPrinter printer;
            const auto start = std::chrono::steady_clock::now();
            common::OutputFolder folder(out, "run");
            const loop::RunResult r = loop::RunScenario(scenario, folder.path().string(), [&](const loop::RunProgress& p) {
              const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
              const double f = p.fraction();
              char line[200];
              std::snprintf(line, sizeof line, "%s %3.0f%%  %.0f of %.0f m  t = %.0f s  ETA %s",
                            common::Bar(f, 20).c_str(), 100 * f, p.distance_m, p.route_m, p.sim_time_s,
                            common::Duration(f > 0.01 ? wall * (1 - f) / f : -1).c_str());
              printer.Update(line);
            });
            printer.Done();
            folder.Commit();
            std::printf("autonomous distance: %.1f m (stopped by %s after %.1f s simulated)\n", r.autonomous_distance_m,
                        std::string(specs::Name(r.failure_reason)).c_str(), r.sim_time_s);
            if (scenario.run.mode != specs::RunMode::kUntilFailure)
              std::printf("with restarts: %.1f m on its own in %zu segments (longest %.1f m), %d interventions (%.1f per km)\n",
                          r.total_autonomous_distance_m, r.segments.size(), r.longest_segment_m, r.interventions,
                          r.interventions_per_km);
            std::printf("median overlap: %.3f   real-time factor: %.1f (%.1f s wall)\n", r.median_overlap,
                        r.real_time_factor, r.wall_time_s);
            for (const report::ExpectationOutcome& e : r.expectations)
              std::printf("expect %s: %s\n", e.passed ? "met" : "NOT MET", e.message.c_str());
            std::printf("report: %s (and report.html)\n", (std::filesystem::path(out) / "report.json").string().c_str());
            if (scenario.run.record)
              std::printf("log for trailbed replay: %s\n", (std::filesystem::path(out) / "log").string().c_str());
            return r.passed() ? 0 : kExpectationsNotMet;
          }};
}

}  // namespace trail::app
