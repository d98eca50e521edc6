// trailbed eval [SCENARIO] [--tracker arc|kinect] [--worlds N] [-j N]: the
// arc tracker's Table I (Rasmussen et al. 2011) or the Kinect tracker's cue
// sets, offline, on one world or pooled over a population of worlds.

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
    std::string scenario, out;
    loop::EvalPopulationOptions eval;
    bool scenario_ranges{false};
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand(
      "eval", "Three cue sets against the truth: the arc tracker's Table I, or the Kinect tracker's cue sets");
  cli->add_option("scenario", o->scenario, "Scenario YAML file (default: the embedded default)");
  cli->add_option("--out", o->out, "Output directory (default: trailbed-out/<scenario name>/eval)");
  cli->add_option("--step", o->eval.eval.step_m, "Frame spacing along the trail (m)");
  cli->add_option("--length", o->eval.eval.length_m, "Trail length to evaluate from the start (m; default: all)");
  cli->add_option("--weave", o->eval.eval.weave_m, "The driver's weave about the centreline (m)");
  cli->add_option("--tracker", o->eval.tracker,
                  "arc: Table I (L_appear, L_structure, both); kinect: the Kinect tracker (L_colour, L_structure, weighted)")
      ->check(CLI::IsMember({"arc", "kinect"}));
  cli->add_option("--worlds", o->eval.worlds,
                  "Worlds of the scenario from its population.first_seed (default: its population.worlds), pooled");
  cli->add_option("-j,--jobs", o->eval.jobs, "Worlds evaluated at the same time, a process each");
  cli->add_flag("--scenario-ranges", o->scenario_ranges,
                "Use the scenario's tracker.arc range and limits instead of Table I's (d_max 2 m, kappa 0)");
  return {cli, [o] {
            loop::EvalPopulationOptions options = o->eval;
            options.eval.table1_setting = !o->scenario_ranges;
            options.Validate();
            const bool kinect = options.tracker == "kinect";
            // The embedded default is one world, evaluated here; a file's
            // worlds are its population's.
            std::string name;
            if (o->scenario.empty()) {
              if (options.worlds > 1)
                throw common::InputError("--worlds " + std::to_string(options.worlds) +
                                         ": give a scenario file (the embedded default is one world)");
              name = ScenarioAt("").name;
            } else {
              name = ScenarioAt(o->scenario).name;
            }
            const std::filesystem::path out = OutputDir(o->out, name, "eval");
            common::OutputFolder folder(out, "eval");
            std::printf("trailbed: evaluating the %s tracker on '%s' (frames every %.3g m)\n", kinect ? "Kinect" : "arc",
                        name.c_str(), options.eval.step_m);
            loop::EvalPopulationResult r;
            if (o->scenario.empty()) {
              const specs::Scenario scenario = ScenarioAt("");
              loop::EvalWorld w;
              w.name = scenario.name;
              w.seed = scenario.world.seed;
              w.result = kinect ? loop::EvaluateKinectTracker(scenario, options.eval)
                                : loop::EvaluateArcTracker(scenario, options.eval);
              r.scenario = scenario.name;
              r.frames = w.result.frames;
              r.evaluated_m = w.result.evaluated_m;
              r.wall_time_s = w.result.wall_time_s;
              r.worlds.push_back(std::move(w));
              r.rows = loop::PoolEvalRows(r.worlds);
            } else {
              // Each world's frames go beside the output until it is whole.
              r = loop::EvaluatePopulation(o->scenario, options, (folder.path() / "worlds").string(),
                                           [](int done, int total) {
                                             std::printf("  %d of %d worlds evaluated\n", done, total);
                                             std::fflush(stdout);
                                           });
            }
            std::fputs(loop::EvalPopulationText(r).c_str(), stdout);
            common::WriteFileAtomically(folder.path() / "eval.json", loop::EvalPopulationJson(r, options));
            folder.Commit();
            std::printf("%d frames over %.1f m of %zu world%s in %.1f s; table: %s\n", r.frames, r.evaluated_m,
                        r.worlds.size(), r.worlds.size() == 1 ? "" : "s", r.wall_time_s,
                        (out / "eval.json").string().c_str());
            return 0;
          }};
}

}  // namespace trail::app
