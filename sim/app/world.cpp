// trailbed world | view | render: a scenario's world, the robot camera's
// view, and every sensor's output at a place on its trail.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "trail/common/files.hpp"
#include "trail/common/output.hpp"
#include "trail/report/world_map.hpp"
#include "trail/sensors/snapshot.hpp"

namespace trail::app {
namespace fs = std::filesystem;

namespace {

void WritePng(const std::string& path, const cv::Mat& image) {
  std::vector<uchar> png;
  if (!cv::imencode(".png", image, png)) throw std::runtime_error(path + ": cannot encode");
  common::WriteFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace

Command AddWorld(CLI::App& app) {
  struct Options {
    std::string scenario, out;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand("world", "Write an overhead map and statistics of a scenario's world");
  cli->add_option("scenario", o->scenario, "Scenario YAML file (default: the embedded default)");
  cli->add_option("--out", o->out, "Output directory (default: trailbed-out/<scenario name>/world)");
  return {cli, [o] {
            const specs::Scenario scenario = ScenarioAt(o->scenario);
            const std::string out = OutputDir(o->out, scenario.name, "world");
            common::OutputFolder folder(out, "world");
            const worlds::World world = worlds::World::Generate(scenario.world);
            report::WriteWorldReport(world, folder.path().string());
            folder.Commit();
            std::printf("world of '%s': %.0f m of trail in %zu sections (hash %llu)\n", scenario.name.c_str(),
                        world.trail().length(), world.sections().size(), static_cast<unsigned long long>(world.Hash()));
            std::printf("map: %s\nstatistics: %s\n", (fs::path(out) / "map.png").string().c_str(),
                        (fs::path(out) / "world.json").string().c_str());
            return 0;
          }};
}

Command AddView(CLI::App& app) {
  struct Options {
    std::string scenario, out, mask;
    double s{10}, lateral{0};
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand("view", "Render the robot camera's view at a point of a scenario's trail");
  cli->add_option("scenario", o->scenario, "Scenario YAML file (default: the embedded default)");
  cli->add_option("--s", o->s, "Arc length along the trail (m)")->required();
  cli->add_option("--lateral", o->lateral, "Offset left of the centreline (m)");
  cli->add_option("--out", o->out, "Output PNG")->required();
  cli->add_option("--mask", o->mask, "Also write the ground-truth trail mask PNG");
  return {cli, [o] {
            const specs::Scenario scenario = ScenarioAt(o->scenario);
            const worlds::World world = worlds::World::Generate(scenario.world);
            const Eigen::Isometry3d X_WV = sensors::StandingPose(world, o->s, o->lateral, "--s");
            render::RenderStats stats;
            const render::RenderedView view = sensors::ForwardView(world, scenario, X_WV, &stats);
            WritePng(o->out, view.bgr);
            if (!o->mask.empty()) WritePng(o->mask, view.trail_mask);
            std::printf("view at s = %.1f m: %ld terrain + %ld mesh triangles -> %s\n", o->s, stats.triangles_drawn,
                        stats.mesh_triangles_drawn, o->out.c_str());
            return 0;
          }};
}

Command AddRender(CLI::App& app) {
  struct Options {
    std::string scenario, out;
    double s{10}, lateral{0};
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand("render", "Write every sensor's output at a point of a scenario's trail");
  cli->add_option("scenario", o->scenario, "Scenario YAML file (default: the embedded default)");
  cli->add_option("--at", o->s, "Arc length along the trail (m)")->required();
  cli->add_option("--lateral", o->lateral, "Offset left of the centreline (m)");
  cli->add_option("--out", o->out, "Output directory (default: trailbed-out/<scenario name>/render)");
  return {cli, [o] {
            const specs::Scenario scenario = ScenarioAt(o->scenario);
            const worlds::World world = worlds::World::Generate(scenario.world);
            sensors::StandingPose(world, o->s, o->lateral);  // checks --at first
            const fs::path out = OutputDir(o->out, scenario.name, "render");
            common::OutputFolder folder(out, "render");
            sensors::WriteSensorSnapshot(world, scenario, o->s, o->lateral, folder.path().string());
            folder.Commit();
            std::printf("sensors at s = %.1f m -> %s\n", o->s, out.string().c_str());
            return 0;
          }};
}

}  // namespace trail::app
