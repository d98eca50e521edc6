// Physics speed: one 200 Hz step of the RMP 400 driving along the trail of
// a world of 250 m (the default) and of 2 km, with its colliders (trunks,
// rocks, logs near the trail) and the per-wheel surface lookups.
#include <benchmark/benchmark.h>

#include "trail/physics/robot.hpp"
#include "trail/scenario/load.hpp"

namespace {

void BM_PhysicsStep(benchmark::State& state) {
  trail::specs::Scenario scenario = trail::scenario::DefaultScenario();
  scenario.world.trail.length_m = static_cast<double>(state.range(0));
  scenario.world.sections.clear();  // random field / mixed / forest sections
  const trail::worlds::World world = trail::worlds::World::Generate(scenario.world);
  const auto& trail = world.trail();
  trail::physics::Physics physics(world, scenario.robot, trail.PointAt(5), trail.HeadingAt(5), 200);
  physics.SetCommand(1.0, 0.0);
  long steps = 0;
  for (auto _ : state) {
    physics.Step();
    // Steer gently back towards the centreline now and then, as a planner would.
    if (++steps % 20 == 0) {
      const Eigen::Isometry3d X = physics.VehiclePose();
      const auto tp = trail.Nearest(X.translation().head<2>());
      const double yaw = std::atan2(X.linear()(1, 0), X.linear()(0, 0));
      physics.SetCommand(1.0, std::clamp(-0.8 * tp.lateral + 1.5 * std::remainder(tp.heading - yaw, 2 * M_PI), -0.6, 0.6));
    }
  }
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["solids"] = static_cast<double>(world.solids().size());
}
// Argument: trail length (m).
BENCHMARK(BM_PhysicsStep)->Arg(250)->Arg(2000)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

}  // namespace
