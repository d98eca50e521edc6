// The renderer's cost as instructions, for comparing two builds when the
// machine's speed drifts (it does, by up to 40 % within a session): run
// under callgrind, which counts only the frames between the client
// requests, the same count for the same build and arguments whatever else
// the machine is doing.
//
//   valgrind --tool=callgrind --instr-atstart=no --separate-threads=yes
//       build/bench/render_instructions forest perspective
//
// Thread 1 is the GL thread (vertex work and binning, serial with the
// rasteriser on llvmpipe), the others llvmpipe's rasteriser threads (their
// work shared by the cores): wall time on two cores ~ main + raster / 2.
// Instruction counts do not see cache misses: confirm a gain in wall time
// with interleaved benchmark runs.
//
// Arguments: world (field | forest), view (perspective | fisheye), and the
// perspective image width (height 3/4 of it; default 640). Frames: four
// places 40 m apart, each after ten warm-up frames 0.25 m apart (tiles and
// mesh batches built as in a run), four frames counted at each.
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "trail/sensors/camera.hpp"
#include "trail/sensors/fisheye.hpp"
#include "trail/render/renderer.hpp"
#include "trail/scenario/load.hpp"

int main(int argc, char** argv) {
  const std::string world_name = argc > 1 ? argv[1] : "forest";
  const std::string view_name = argc > 2 ? argv[2] : "perspective";
  const int width = argc > 3 ? std::atoi(argv[3]) : 640;
  if ((world_name != "field" && world_name != "forest") || (view_name != "perspective" && view_name != "fisheye") ||
      width < 64 || width > 4096) {
    std::fprintf(stderr,
                 "usage: render_instructions [field|forest] [perspective|fisheye] [width in 64..4096]\n"
                 "got: %s %s %d\n",
                 world_name.c_str(), view_name.c_str(), width);
    return 2;
  }
  trail::specs::Scenario scenario = trail::scenario::DefaultScenario();
  if (world_name == "forest") scenario.world.sections = {{trail::worlds::SectionType::kForest, 250, std::nullopt, std::nullopt}};
  const trail::worlds::World world = trail::worlds::World::Generate(scenario.world);
  trail::render::Renderer renderer(world, scenario.light);
  trail::specs::CameraSpec camera = scenario.camera;
  camera.width = width;
  camera.height = width * 3 / 4;
  const trail::specs::Intrinsics k = trail::specs::IntrinsicsOf(camera);
  const Eigen::Isometry3d X_VC = trail::specs::CameraMount(scenario.camera);
  std::unique_ptr<trail::sensors::FisheyeCamera> lens;
  if (view_name == "fisheye") lens = std::make_unique<trail::sensors::FisheyeCamera>(scenario.fisheye.lens, 288);
  auto vehicle_at = [&world](double s) {
    Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
    X_WV.translation() = world.GroundAt(world.trail().PointAt(s));
    X_WV.linear() = Eigen::AngleAxisd(world.trail().HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return X_WV;
  };
  unsigned long checksum = 0;
  for (int place = 0; place < 4; ++place) {
    for (int i = 0; i < 14; ++i) {
      const double s = 20 + 40.0 * place + 0.25 * i;
      if (i == 10) CALLGRIND_START_INSTRUMENTATION;
      const Eigen::Isometry3d X_WV = vehicle_at(s);
      renderer.SetRobotPose(X_WV);
      const trail::render::RenderedView view =
          lens ? lens->Render(renderer, X_WV * scenario.fisheye.Mount(true), scenario.fisheye.near_m, 60, 1.6)
               : renderer.Render(X_WV * X_VC, k, scenario.camera.near_m, scenario.camera.far_m);
      checksum += view.bgr.at<cv::Vec3b>(view.bgr.rows / 2, view.bgr.cols / 2)[1];
    }
    CALLGRIND_STOP_INSTRUMENTATION;
  }
  std::printf("16 frames counted (%s, %s, checksum %lu)\n", world_name.c_str(), view_name.c_str(), checksum);
  return 0;
}
