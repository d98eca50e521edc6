// trailbed dataset: labelled camera frames of many varied worlds.

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "trail/batch/suite.hpp"
#include "trail/common/progress.hpp"
#include "trail/loop/dataset.hpp"

namespace trail::app {

Command AddDataset(CLI::App& app) {
  struct Options {
    loop::DatasetOptions dataset;
    std::string size, shard;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand(
      "dataset", "Labelled frames of varied worlds: pictures, trail masks, depth and truth (the Freiburg layout)");
  loop::DatasetOptions& d = o->dataset;
  cli->add_option("scenarios", d.scenarios, "Scenario files (world i is made from file i mod their number)")->required();
  cli->add_option("--frames", d.frames, "Frames in the whole set")->required();
  cli->add_option("--out", d.out_dir, "Output folder (rgb/, masks/, depth/, index.csv, index.json, dataset.json)")
      ->required();
  cli->add_option("--vary", d.vary_file, "YAML file of the keys each world draws: vary: [{key, range} or {key, values}]");
  cli->add_option("--frames-per-world", d.frames_per_world, "Places along each world's trail");
  cli->add_option("--size", o->size, "The camera's picture size WxH (default: each scenario's)");
  cli->add_option("--seed", d.seed, "Seed of the draws, the worlds and the places");
  cli->add_option("--lateral", d.max_lateral_m, "The camera up to this far off the centreline (m)");
  cli->add_option("--heading", d.max_heading_deg, "The robot's heading up to this far off the trail's (deg)");
  cli->add_option("--settle", d.settle_frames, "Frames the exposure settles over at each world's first place");
  cli->add_option("--format", d.image_format, "Pictures as jpg or png");
  cli->add_option("--jpeg-quality", d.jpeg_quality, "JPEG quality (1-100)");
  cli->add_option("--shard", o->shard, "K/N: make every N-th world, from the K-th");
  cli->add_flag("--rerun", d.rerun, "Make again the worlds an earlier run finished");
  cli->add_option("-j,--jobs", d.jobs, "Worlds made at the same time, a process each (default: one per core)")
      ->check(CLI::Range(0, 256));
  return {cli, [o] {
            loop::DatasetOptions options = o->dataset;
            if (!o->size.empty()) {
              int w = 0, h = 0;
              char tail = 0;
              if (std::sscanf(o->size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0)
                throw common::InputError("--size '" + o->size + "' must be WxH, e.g. 640x480");
              options.width = w;
              options.height = h;
            }
            if (!o->shard.empty()) {
              const batch::Shard s = batch::Shard::Parse(o->shard);
              options.shard_index = s.index;
              options.shard_count = s.count;
            }
            common::ProgressPrinter printer;
            int worlds_seen = 0;
            const loop::DatasetSummary s = loop::WriteDataset(options, [&](const loop::DatasetProgress& p) {
              const double fraction =
                  p.frames_total > 0 ? static_cast<double>(p.frames_done) / static_cast<double>(p.frames_total) : 1.0;
              char line[200];
              std::snprintf(line, sizeof line, "dataset %s %ld/%ld frames, %d/%d worlds (%d kept)  elapsed %s  ETA %s",
                            common::Bar(fraction, 20).c_str(), p.frames_done, p.frames_total, p.worlds_done,
                            p.worlds_total, p.worlds_kept, common::Duration(p.elapsed_s).c_str(),
                            common::Duration(p.eta_s).c_str());
              // A finished world is an event: seen in a log too, not only
              // on a terminal.
              std::string event;
              if (p.worlds_done != worlds_seen)
                event = "dataset: " + std::to_string(p.worlds_done) + " of " + std::to_string(p.worlds_total) +
                        " worlds done, " + std::to_string(p.frames_done) + " frames";
              worlds_seen = p.worlds_done;
              printer.Update(line, event);
            });
            printer.Done();
            std::printf("%d worlds, %ld frames (%d worlds kept from an earlier run); made %ld frames in %.1f s (%.1f "
                        "frames/s, %d processes)\nindex: %s\n",
                        s.worlds, s.frames, s.worlds_kept, s.frames_made, s.wall_s,
                        s.wall_s > 0 ? static_cast<double>(s.frames_made) / s.wall_s : 0.0, s.processes,
                        (std::filesystem::path(options.out_dir) / "index.csv").string().c_str());
            return 0;
          }};
}

}  // namespace trail::app
