// trailbed eval [SCENARIO] [--tracker arc|kinect]: the arc tracker's Table I
// (Rasmussen et al. 2011) or the Kinect tracker's cue sets, offline.

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "trail/common/files.hpp"
#include "trail/common/output.hpp"
#include "trail/common/validation.hpp"
#include "trail/loop/eval.hpp"

namespace trail::app {

Command AddEval(CLI::App& app) {
  struct Options {
    std::string scenario, out, tracker{"arc"};
    loop::ArcEvalOptions eval;
    bool scenario_ranges{false};
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand(
      "eval", "Three cue sets against the truth: the arc tracker's Table I, or the Kinect tracker's cue sets");
  cli->add_option("scenario", o->scenario, "Scenario YAML file (default: the embedded default)");
  cli->add_option("--out", o->out, "Output directory (default: trailbed-out/<scenario name>/eval)");
  cli->add_option("--step", o->eval.step_m, "Frame spacing along the trail (m)");
  cli->add_option("--length", o->eval.length_m, "Trail length to evaluate from the start (m; default: all)");
  cli->add_option("--weave", o->eval.weave_m, "The driver's weave about the centreline (m)");
  cli->add_option("--tracker", o->tracker,
                  "arc: Table I (L_appear, L_structure, both); kinect: the Kinect tracker (L_colour, L_structure, weighted)")
      ->check(CLI::IsMember({"arc", "kinect"}));
  cli->add_flag("--scenario-ranges", o->scenario_ranges,
                "Use the scenario's tracker.arc range and limits instead of Table I's (d_max 2 m, kappa 0)");
  return {cli, [o] {
            const specs::Scenario scenario = ScenarioAt(o->scenario);
            loop::ArcEvalOptions options = o->eval;
            options.table1_setting = !o->scenario_ranges;
            options.Validate();
            const std::filesystem::path out = OutputDir(o->out, scenario.name, "eval");
            common::OutputFolder folder(out, "eval");
            const bool kinect = o->tracker == "kinect";
            std::printf("trailbed: evaluating the %s tracker on '%s' (frames every %.3g m)\n", kinect ? "Kinect" : "arc",
                        scenario.name.c_str(), options.step_m);
            loop::ArcEvalResult r;
            try {
              r = kinect ? loop::EvaluateKinectTracker(scenario, options) : loop::EvaluateArcTracker(scenario, options);
            } catch (const common::InputError& e) {
              // A scenario the evaluation cannot use: name its file.
              throw common::InputError((o->scenario.empty() ? std::string("the default scenario") : o->scenario) + ": " +
                                       e.what());
            }
            std::printf("%-8s %-22s %7s %8s %10s %8s %8s\n", "section", "cues", "frames", "overlap", "theta deg", "dx m",
                        "w m");
            for (const loop::ArcEvalRow& row : r.rows)
              std::printf("%-8s %-22s %7d %8.3f %10.2f %8.3f %8.3f\n", row.section.c_str(), row.cues.c_str(), row.frames,
                          row.median_overlap, row.median_theta_error_deg, row.median_dx_error_m, row.median_w_error_m);
            common::WriteFileAtomically(folder.path() / "eval.json", loop::EvalJson(r, scenario.name, o->tracker, options));
            folder.Commit();
            std::printf("%d frames over %.1f m in %.1f s; table: %s\n", r.frames, r.evaluated_m, r.wall_time_s,
                        (out / "eval.json").string().c_str());
            return 0;
          }};
}

}  // namespace trail::app
