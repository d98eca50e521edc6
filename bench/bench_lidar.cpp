// Lidar speed: one SICK LMS 291 scan (181 beams, 4.4 mrad divergence: five
// rays per beam) and one Hokuyo URG-04LX scan (667 beams) along a dense
// meadow (field: tall grass beside the tread, 6 grass tufts per m^2) and a
// forest section, the robot at 1 m/s (cells baked as they come in range
// included) over the same 80 m in every run (6000 SICK scans; a faster
// build does not scan other places); and baking the cells around a new
// place from scratch. `range_digest` sums every scan's ranges weighted by
// beam: a change meant to be pure speed must leave it as it was.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "trail/sensors/lidar.hpp"
#include "trail/scenario/load.hpp"

namespace {

using trail::sensors::Lidar;
using trail::sensors::RayScene;

trail::worlds::World Section(trail::worlds::SectionType type) {
  trail::specs::Scenario scenario = trail::scenario::DefaultScenario();
  scenario.world.trail.length_m = 300;
  scenario.world.sections = {{type, 300, std::nullopt, std::nullopt}};
  if (type == trail::worlds::SectionType::kField) scenario.world.vegetation.field.grass_tufts_per_m2 = 6;  // dense meadow
  return trail::worlds::World::Generate(scenario.world);
}

Eigen::Isometry3d VehicleAt(const trail::worlds::World& world, double s) {
  const Eigen::Vector2d p = world.trail().PointAt(s);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(p.x(), p.y(), world.terrain().HeightAt(p.x(), p.y()));
  X.linear() = Eigen::AngleAxisd(world.trail().HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

void RunScans(benchmark::State& state, const trail::specs::LidarSpec& spec) {
  const auto type = static_cast<trail::worlds::SectionType>(state.range(0));
  const trail::worlds::World world = Section(type);
  RayScene scene(world);
  Lidar lidar(spec, 1);
  // The robot at 1 m/s: the scanner moves 1 / rate metres between scans,
  // from 10 m to 90 m and round again.
  const double ds = 1.0 / spec.rate_hz;
  const long per_lap = std::lround(80.0 / ds);
  long k = 0;
  long hits = 0, beams = 0;
  double digest = 0;  // the scans' ranges weighted by beam: the same scans give the same digest
  for (auto _ : state) {
    const double s = 10 + static_cast<double>(k++ % per_lap) * ds;
    const auto scan = lidar.Scan(scene, VehicleAt(world, s), 0.0);
    for (size_t i = 0; i < scan.ranges.size(); ++i) {
      hits += scan.ranges[i] > 0 && scan.ranges[i] < scan.range_max_m;
      digest += static_cast<double>(i + 1) * scan.ranges[i];
    }
    beams += static_cast<long>(scan.ranges.size());
  }
  state.counters["range_digest"] = digest;
  state.counters["returns"] = static_cast<double>(hits) / static_cast<double>(beams);
  state.counters["rebuilds"] = scene.rebuilds();
  state.counters["window_tris"] = static_cast<double>(scene.triangles_in_window());
}

void BM_SickScan(benchmark::State& state) { RunScans(state, trail::specs::SickLms291()); }
void BM_SickScanOneRayPerBeam(benchmark::State& state) {
  auto s = trail::specs::SickLms291();
  s.beam_divergence_mrad = 0;
  RunScans(state, s);
}
void BM_HokuyoScan(benchmark::State& state) { RunScans(state, trail::specs::HokuyoUrg04lx()); }

void BM_RayCellsFromScratch(benchmark::State& state) {
  const trail::worlds::World world = Section(static_cast<trail::worlds::SectionType>(state.range(0)));
  double s = 10;
  int cells = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto scene = std::make_unique<RayScene>(world);  // loads the meshes: not timed
    state.ResumeTiming();
    scene->Prepare(VehicleAt(world, s).translation(), 8.5);
    cells = scene->cells_in_window();
    s = s > 200 ? 10 : s + 60;
  }
  state.counters["cells"] = cells;
}

// Argument: section type (0 field, 2 forest).
// One lap of SICK scans per run (6000); the Hokuyo's 10 Hz covers 80 m in 800.
BENCHMARK(BM_SickScan)->Arg(static_cast<int>(trail::worlds::SectionType::kField))
    ->Arg(static_cast<int>(trail::worlds::SectionType::kForest))->Unit(benchmark::kMicrosecond)->Iterations(6000);
BENCHMARK(BM_SickScanOneRayPerBeam)->Arg(static_cast<int>(trail::worlds::SectionType::kField))->Unit(benchmark::kMicrosecond)
    ->Iterations(6000);
BENCHMARK(BM_HokuyoScan)->Arg(static_cast<int>(trail::worlds::SectionType::kField))
    ->Arg(static_cast<int>(trail::worlds::SectionType::kForest))->Unit(benchmark::kMicrosecond)->Iterations(800);
BENCHMARK(BM_RayCellsFromScratch)->Arg(static_cast<int>(trail::worlds::SectionType::kField))
    ->Arg(static_cast<int>(trail::worlds::SectionType::kForest))->Unit(benchmark::kMillisecond);

}  // namespace
