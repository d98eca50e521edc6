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
  const trail::sim::Intrinsics k = trail::sim::IntrinsicsOf(scenario.camera);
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
BENCHMARK(BM_RenderDefaultWorld)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
