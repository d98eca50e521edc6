// Whole-loop speed: a whole scenario (world generation, GL set-up, then
// render + track + plan + physics + metrics until it ends): the default
// scenario (the triangle tracker's camera, SICK and Hokuyo) and the
// regression rig (summer_mixed, in restarts mode for a fixed 120 s), and the
// default scenario with its tracker loaded as a plugin; and the Kinect rig
// (night_kinects, 120 s).
// Reports the real-time factor = simulated time / wall time, and simulated
// seconds per core-second (the process's CPU time, every thread's): what a
// population of runs costs on a machine kept busy.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include "trail/scenario/load.hpp"
#include "trail/loop/closed_loop.hpp"

namespace {

double ProcessCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void Run(benchmark::State& state, const trail::specs::Scenario& sc) {
  double sim = 0, wall = 0, cpu = 0, render = 0, track = 0, physics = 0, lidar = 0;
  for (auto _ : state) {
    const double cpu0 = ProcessCpuSeconds();
    const trail::loop::RunResult r = trail::loop::RunScenario(sc, "");
    cpu += ProcessCpuSeconds() - cpu0;
    sim += r.sim_time_s;
    wall += r.wall_time_s;
    render += r.stages.render_s;
    track += r.stages.tracker_s;
    physics += r.stages.physics_s;
    lidar += r.stages.lidar_s;
  }
  state.counters["real_time_factor"] = sim / wall;
  state.counters["sim_s_per_core_s"] = sim / cpu;
  state.counters["sim_time_s"] = sim / static_cast<double>(state.iterations());
  state.counters["render_ms_per_frame"] = 1e3 * render / (sim * sc.camera.rate_hz);
  state.counters["tracker_ms_per_frame"] = 1e3 * track / (sim * sc.camera.rate_hz);
  state.counters["physics_us_per_step"] = 1e6 * physics / (sim * sc.run.physics_rate_hz);
  state.counters["lidar_s"] = lidar / static_cast<double>(state.iterations());
}

void BM_DefaultScenario(benchmark::State& state) { Run(state, trail::scenario::DefaultScenario()); }

void BM_RegressionRig(benchmark::State& state) {
  trail::specs::Scenario sc = trail::scenario::LoadScenario(TRAIL_SOURCE_DIR "/scenarios/regression/summer_mixed.yaml");
  sc.run.mode = trail::specs::RunMode::kRestarts;
  sc.run.max_time_s = 120;
  sc.run.overlay_every_s = 0;
  Run(state, sc);
}

// The regression suite's Kinect rig (night_kinects: the Kinect pair at
// 10 Hz, the Kinect tracker steering at 8 Hz, restarts, a fixed 120 s): its
// two Kinect scenarios take about half of the regression population's time.
void BM_KinectRig(benchmark::State& state) {
  trail::specs::Scenario sc = trail::scenario::LoadScenario(TRAIL_SOURCE_DIR "/scenarios/regression/night_kinects.yaml");
  sc.run.max_time_s = 120;
  sc.run.overlay_every_s = 0;
  Run(state, sc);
}

// The same scenario with the same tracker as a plugin (triangle_plugin.cpp):
// what the loader and its guarded calls cost.
void BM_DefaultScenarioThroughAPlugin(benchmark::State& state) {
  trail::specs::Scenario sc = trail::scenario::DefaultScenario();
  sc.robot_software.plugin = TRAIL_TRIANGLE_PLUGIN;
  sc.robot_software.config.json = "{\"seed\": " + std::to_string(sc.tracker.seed) + "}";
  Run(state, sc);
}

BENCHMARK(BM_DefaultScenario)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_DefaultScenarioThroughAPlugin)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_RegressionRig)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_KinectRig)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
