// trailbed replay LOG [--scenario FILE] [--out DIR]: the robot software
// open-loop over a recorded (or a real robot's) log.

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "trail/common/output.hpp"
#include "trail/loop/replay.hpp"
#include "trail/scenario/load.hpp"

namespace trail::app {

Command AddReplay(CLI::App& app) {
  struct Options {
    std::string log, scenario, out;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli =
      app.add_subcommand("replay", "Run the robot software open-loop over a recorded log (images + calibration + odometry)");
  cli->add_option("log", o->log, "Log folder (as trailbed run --record writes, or a real robot's)")->required();
  cli->add_option("--scenario", o->scenario, "Scenario whose robot software and options to use");
  cli->add_option("--out", o->out, "Output folder (default: LOG/replay)");
  return {cli, [o] {
            // The scenario's options, or the defaults of the log's tracker.
            specs::Scenario scenario;
            if (!o->scenario.empty()) scenario = scenario::LoadScenario(o->scenario);
            else scenario.tracker_kind = loop::LogTracker(o->log);
            const std::string out = o->out.empty() ? (std::filesystem::path(o->log) / "replay").string() : o->out;
            common::OutputFolder folder(out, "replay");
            const loop::ReplayResult r = loop::ReplayLog(o->log, scenario, folder.path().string());
            folder.Commit();
            std::printf("replayed %d frames with the %s tracker: trail reported on %d, %.2f ms a frame\n", r.frames,
                        std::string(specs::Name(scenario.tracker_kind)).c_str(), r.reported,
                        1000 * r.tracker_s_per_frame);
            if (r.median_overlap >= 0) std::printf("median overlap with the truth: %.3f\n", r.median_overlap);
            if (r.median_dx_error_m >= 0)
              std::printf("median errors: dx %.3f m, theta %.2f deg, w %.3f m\n", r.median_dx_error_m,
                          r.median_theta_error_deg, r.median_w_error_m);
            std::printf("estimates: %s\n", (std::filesystem::path(out) / "replay.csv").string().c_str());
            return 0;
          }};
}

}  // namespace trail::app
