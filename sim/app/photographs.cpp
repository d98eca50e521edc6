// trailbed find-trail | eval-images | realism: the triangle tracker on
// photographs, and the bed's frames beside them.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "trail/common/files.hpp"
#include "trail/common/output.hpp"
#include "trail/loop/photographs.hpp"
#include "trail/loop/realism.hpp"

namespace trail::app {

namespace {

void AddPhotoOptions(CLI::App* cli, loop::PhotoOptions& o) {
  cli->add_option("--iterations", o.iterations, "Particle filter iterations per image")->check(CLI::Range(1, 100000));
  cli->add_option("--seed", o.seed, "Seed of the particle stream");
}

}  // namespace

Command AddFindTrail(CLI::App& app) {
  struct Options {
    std::vector<std::string> images;
    std::string json;
    loop::PhotoOptions photo;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand("find-trail", "Find the trail triangle in photographs (single-image mode)");
  cli->add_option("images", o->images, "JPEG/PNG files")->required();
  cli->add_option("--json", o->json, "Output JSON file")->required();
  AddPhotoOptions(cli, o->photo);
  return {cli, [o] {
            const std::vector<loop::PhotoEstimate> found = loop::FindTrail(o->images, o->photo);
            for (const loop::PhotoEstimate& e : found)
              std::printf("%s: %s L=%.3f trail=%s\n", e.file.c_str(), e.cue.c_str(), e.likelihood, e.trail ? "yes" : "no");
            common::WriteFileAtomically(o->json, loop::PhotoJson(found));
            std::printf("wrote %s\n", o->json.c_str());
            return 0;
          }};
}

Command AddEvalImages(CLI::App& app) {
  struct Options {
    std::string images, masks, json;
    loop::PhotoOptions photo;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand("eval-images", "Median overlap of single-image triangles with trail masks");
  cli->add_option("--images", o->images, "Directory of photographs")->required();
  cli->add_option("--masks", o->masks, "Directory of masks <stem>.png, trail = RGB 170,170,170")->required();
  cli->add_option("--json", o->json, "Also write per-image results to this JSON file");
  cli->add_option("--overlays", o->photo.overlay_dir, "Write overlay PNGs into this directory");
  AddPhotoOptions(cli, o->photo);
  return {cli, [o] {
            std::optional<common::OutputFolder> overlays;
            loop::PhotoOptions photo = o->photo;
            if (!photo.overlay_dir.empty()) {
              overlays.emplace(photo.overlay_dir, "eval-images");
              photo.overlay_dir = overlays->path().string();
            }
            const loop::PhotoEvaluation r = loop::EvaluatePhotographs(o->images, o->masks, photo);
            for (const loop::PhotoEstimate& e : r.images) {
              if (e.overlap)
                std::printf("%-24s overlap %.3f  %-3s L=%.3f trail=%s\n", e.file.c_str(), *e.overlap, e.cue.c_str(),
                            e.likelihood, e.trail ? "yes" : "no");
              else
                std::printf("%-24s (no trail in mask)  %-3s L=%.3f trail=%s\n", e.file.c_str(), e.cue.c_str(),
                            e.likelihood, e.trail ? "yes" : "no");
            }
            std::printf("\nimages with trail: %d   median overlap: %.3f   (fixed centre-bottom triangle: %.3f)\n",
                        r.trail_images, r.median_overlap, r.median_overlap_fixed_triangle);
            std::printf("trail reported on %d of %d trail images; 'no trail' on %d of %d images without trail\n",
                        r.trail_reported, r.trail_images, r.no_trail_correct, r.no_trail_images);
            if (!o->json.empty()) common::WriteFileAtomically(o->json, loop::PhotoJson(r));
            if (overlays) overlays->Commit();
            return 0;
          }};
}

Command AddRealism(CLI::App& app) {
  auto o = std::make_shared<loop::RealismOptions>();
  CLI::App* cli = app.add_subcommand(
      "realism", "The bed's camera frames beside real photographs: each measure's distributions and their distance");
  cli->add_option("scenarios", o->scenarios, "Scenario files whose frames are compared");
  cli->add_option("--real", o->real_dir, "Photographs with trail masks: DIR/rgb and DIR/masks (the Freiburg layout)")
      ->required();
  cli->add_option("--frames", o->synthetic_dir, "The bed's side as a folder of the same layout, instead of scenarios");
  cli->add_option("--out", o->out_dir, "Output folder (realism.json, realism.html, images.csv)")->required();
  cli->add_option("--worlds", o->sampling.worlds, "Worlds of each scenario (default: its population.worlds)");
  cli->add_option("--frames-per-world", o->sampling.frames_per_world, "Places along each world's trail");
  cli->add_option("--lateral", o->sampling.max_lateral_m, "The camera up to this far off the centreline (m)");
  cli->add_option("--settle", o->sampling.settle_frames, "Frames the camera's exposure settles over at each place");
  cli->add_option("--width", o->width, "Working width (px) both sets are scaled to");
  cli->add_option("--shown", o->shown, "Images of each set shown on the page");
  cli->add_option("--iterations", o->iterations, "The tracker's single-image iterations");
  cli->add_option("--seed", o->seed, "Seed of the tracker's particles");
  return {cli, [o] {
            const loop::RealismResult r = loop::RunRealism(*o);
            std::fputs(loop::RealismText(r).c_str(), stdout);
            std::printf("report: %s\n", (std::filesystem::path(o->out_dir) / "realism.html").string().c_str());
            return 0;
          }};
}

}  // namespace trail::app
