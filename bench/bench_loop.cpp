// Whole-loop speed: the whole default scenario (world generation, GL set-up,
// then render + track + plan + physics + metrics until it ends); reports the
// real-time factor = simulated time / wall time.
#include <benchmark/benchmark.h>

#include "trail/scenario/load.hpp"
#include "trail/loop/closed_loop.hpp"

namespace {

void BM_DefaultScenario(benchmark::State& state) {
  const trail::specs::Scenario sc = trail::scenario::DefaultScenario();
  double sim = 0, wall = 0, render = 0, track = 0, physics = 0;
  for (auto _ : state) {
    const trail::loop::RunResult r = trail::loop::RunScenario(sc, "");
    sim += r.sim_time_s;
    wall += r.wall_time_s;
    render += r.stages.render_s;
    track += r.stages.tracker_s;
    physics += r.stages.physics_s;
  }
  state.counters["real_time_factor"] = sim / wall;
  state.counters["sim_time_s"] = sim / static_cast<double>(state.iterations());
  state.counters["render_ms_per_frame"] = 1e3 * render / (sim * sc.camera.rate_hz);
  state.counters["tracker_ms_per_frame"] = 1e3 * track / (sim * sc.camera.rate_hz);
  state.counters["physics_us_per_step"] = 1e6 * physics / (sim * sc.run.physics_rate_hz);
}
BENCHMARK(BM_DefaultScenario)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
