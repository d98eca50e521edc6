// World generation speed and memory: the default world spec (terrain, trail,
// sections, vegetation, obstacles) at 1 km and 2 km of trail.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include "trail/worlds/world.hpp"

namespace {

void BM_GenerateWorld(benchmark::State& state) {
  trail::worlds::WorldSpec spec;
  spec.trail.length_m = static_cast<double>(state.range(0));
  size_t vertices = 0, instances = 0;
  for (auto _ : state) {
    const trail::worlds::World w = trail::worlds::World::Generate(spec);
    vertices = static_cast<size_t>(w.terrain().nx()) * static_cast<size_t>(w.terrain().ny());
    instances = w.instances().size();
    benchmark::DoNotOptimize(w.Hash());
  }
  state.counters["heightfield_vertices"] = static_cast<double>(vertices);
  state.counters["instances"] = static_cast<double>(instances);
  // Peak resident memory of the process so far (the larger world runs last).
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["peak_rss_MB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
}
// Argument: trail length (m).
BENCHMARK(BM_GenerateWorld)->Arg(1000)->Arg(2000)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
