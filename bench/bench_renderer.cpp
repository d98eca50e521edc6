// Renderer speed: one 640x480 frame of the default world, seen from the
// robot's camera at several places along the trail.
#include <benchmark/benchmark.h>

#include "trail/sim/renderer.hpp"
#include "trail/sim/scenario.hpp"

namespace {

void BM_RenderDefaultWorld(benchmark::State& state) {
  const trail::sim::Scenario scenario = trail::sim::DefaultScenario();
  const trail::worlds::World world = trail::worlds::World::Generate(scenario.world);
  trail::sim::Renderer renderer(world, scenario.light);
  trail::sim::CameraSpec camera = scenario.camera;
  camera.width = static_cast<int>(state.range(0));
  camera.height = static_cast<int>(state.range(1));
  const trail::sim::Intrinsics k = trail::sim::IntrinsicsOf(camera);
  const Eigen::Isometry3d X_VC = trail::sim::CameraMount(scenario.camera);
  std::vector<Eigen::Isometry3d> poses;
  for (double s = 5; s < world.trail().length() - 10; s += 20) {
    Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
    X_WV.translation() = world.GroundAt(world.trail().PointAt(s));
    X_WV.linear() = Eigen::AngleAxisd(world.trail().HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    poses.push_back(X_WV * X_VC);
  }
  size_t i = 0;
  long triangles = 0;
  for (auto _ : state) {
    auto view = renderer.Render(poses[i++ % poses.size()], k, scenario.camera.near_m, scenario.camera.far_m);
    benchmark::DoNotOptimize(view.bgr.data);
    triangles += renderer.stats().triangles_drawn;
  }
  state.counters["triangles"] = static_cast<double>(triangles) / static_cast<double>(state.iterations());
}
// Arguments: image width and height (the figure is 640x480).
BENCHMARK(BM_RenderDefaultWorld)->Args({640, 480})->Args({320, 240})->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

}  // namespace
