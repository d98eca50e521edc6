// Tracker speed: one sequence-mode frame of seed 000's tracker at 80x60
// (Lab conversion, k-means for the three cues warm-started from the last
// frame, one generation of 100 particles x 3 cues), on rendered frames of
// the default world; and single-image mode (100 iterations) for scale.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "trail/sim/renderer.hpp"
#include "trail/sim/scenario.hpp"
#include "trail/tracker/triangle_tracker.hpp"

namespace {

std::vector<cv::Mat> Frames(cv::Size size) {
  const trail::sim::Scenario sc = trail::sim::DefaultScenario();
  const trail::worlds::World world = trail::worlds::World::Generate(sc.world);
  trail::sim::Renderer renderer(world, sc.light);
  const trail::sim::Intrinsics k = trail::sim::IntrinsicsOf(sc.camera);
  std::vector<cv::Mat> frames;
  for (double s = 5; s < 65; s += 0.5) {  // 10 Hz at walking pace, roughly
    Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
    X_WV.translation() = world.GroundAt(world.trail().PointAt(s));
    X_WV.linear() = Eigen::AngleAxisd(world.trail().HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    cv::Mat bgr = renderer.Render(X_WV * trail::sim::CameraMount(sc.camera), k, 0.05, 400).bgr;
    if (bgr.size() != size) cv::resize(bgr, bgr, size, 0, 0, cv::INTER_AREA);
    frames.push_back(bgr);
  }
  return frames;
}

// Arguments: the input image size (the filter always works at 80x60).
void BM_TrackerSequenceFrame(benchmark::State& state) {
  const auto frames = Frames({static_cast<int>(state.range(0)), static_cast<int>(state.range(1))});
  trail::tracker::TriangleTracker tracker(trail::sim::DefaultScenario().tracker);
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(tracker.Track(frames[i++ % frames.size()]).likelihood);
}
BENCHMARK(BM_TrackerSequenceFrame)->Args({80, 60})->Args({640, 480})->Unit(benchmark::kMillisecond);

void BM_TrackerSingleImage100Iterations(benchmark::State& state) {
  const auto frames = Frames({640, 480});
  trail::tracker::TriangleTracker tracker;
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(tracker.FindInImage(frames[i++ % frames.size()]).likelihood);
}
BENCHMARK(BM_TrackerSingleImage100Iterations)->Unit(benchmark::kMillisecond);

}  // namespace
