// Tracker speed: one sequence-mode frame of seed 000's tracker at 80x60
// (Lab conversion, k-means for the three cues warm-started from the last
// frame, one generation of 100 particles x 3 cues), on rendered frames of
// the default world; and single-image mode (100 iterations) for scale.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include <array>
#include <filesystem>

#include "trail/sim/fisheye.hpp"
#include "trail/sim/renderer.hpp"
#include "trail/sim/scenario.hpp"
#include "trail/tracker/arc_tracker.hpp"
#include "trail/tracker/stereo_structure.hpp"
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

// Seed 001's arc tracker: one frame (resize to 160x120, Lab and k-means of
// the forward half's ground pixels for the three cues, 200 particles
// predicted by odometry and weighed) on the left fisheye's rendered views
// along the default world's trail, calibrated from the file the bed writes.
void BM_ArcTrackerFrame(benchmark::State& state) {
  const trail::sim::Scenario sc = trail::sim::DefaultScenario();
  const trail::worlds::World world = trail::worlds::World::Generate(sc.world);
  trail::sim::Renderer renderer(world, sc.light);
  const trail::sim::FisheyeRigSpec& rig = sc.fisheye;
  trail::sim::FisheyeCamera lens(rig.lens, rig.cube_face_px);
  std::vector<cv::Mat> frames;
  const double step = 0.075;  // 0.75 m/s at 10 Hz
  for (double s = 5; s < 14; s += step) {
    Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
    X_WV.translation() = world.GroundAt(world.trail().PointAt(s));
    X_WV.linear() = Eigen::AngleAxisd(world.trail().HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    renderer.SetRobotPose(X_WV);
    frames.push_back(lens.Render(renderer, X_WV * rig.Mount(true), rig.near_m, rig.far_m, 1.6).bgr);
  }
  const std::filesystem::path calib = std::filesystem::temp_directory_path() / "bench_arc_fisheye_left.yaml";
  trail::sim::SaveFisheyeCalibration(rig.lens, rig.Mount(true), calib.string());
  const trail::tracker::FisheyeModel model = trail::tracker::FisheyeModel::Load(calib.string());
  std::filesystem::remove(calib);
  trail::tracker::ArcTracker tracker(model);
  size_t i = 0;
  double found = 0;
  for (auto _ : state) {
    const auto e = tracker.Update(frames[i++ % frames.size()], {step, 0.0, 0.0});
    found += e.trail ? 1 : 0;
  }
  state.counters["ground_px"] = static_cast<double>(tracker.ground().points().size());
  state.counters["trail_found"] = found / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ArcTrackerFrame)->Unit(benchmark::kMillisecond);

// Seed 001's structure cue for one fisheye pair: rectify both forward
// halves to 480x320, SGBM (64 disparities, 5 px blocks, 3-way), reproject
// to a 5 cm height grid; on rendered pairs along the default trail.
void BM_StereoStructure(benchmark::State& state) {
  const trail::sim::Scenario sc = trail::sim::DefaultScenario();
  const trail::worlds::World world = trail::worlds::World::Generate(sc.world);
  trail::sim::Renderer renderer(world, sc.light);
  const trail::sim::FisheyeRigSpec& rig = sc.fisheye;
  trail::sim::FisheyeCamera lens(rig.lens, rig.cube_face_px);
  std::vector<std::array<cv::Mat, 2>> pairs;
  for (double s = 5; s < 25; s += 2) {
    Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
    X_WV.translation() = world.GroundAt(world.trail().PointAt(s));
    X_WV.linear() = Eigen::AngleAxisd(world.trail().HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    renderer.SetRobotPose(X_WV);
    const auto atlases =
        lens.RenderFaces(renderer, {X_WV * rig.Mount(true), X_WV * rig.Mount(false)}, rig.near_m, rig.far_m, {1.6, 1.6});
    pairs.push_back({lens.Remap(atlases[0]).bgr, lens.Remap(atlases[1]).bgr});
  }
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  trail::sim::SaveFisheyeCalibration(rig.lens, rig.Mount(true), (dir / "bench_stereo_left.yaml").string());
  trail::sim::SaveFisheyeCalibration(rig.lens, rig.Mount(false), (dir / "bench_stereo_right.yaml").string());
  const trail::tracker::StereoRig stereo(trail::tracker::FisheyeModel::Load((dir / "bench_stereo_left.yaml").string()),
                                         trail::tracker::FisheyeModel::Load((dir / "bench_stereo_right.yaml").string()));
  std::filesystem::remove(dir / "bench_stereo_left.yaml");
  std::filesystem::remove(dir / "bench_stereo_right.yaml");
  cv::setNumThreads(static_cast<int>(state.range(0)));
  size_t i = 0;
  for (auto _ : state) {
    const auto& p = pairs[i++ % pairs.size()];
    benchmark::DoNotOptimize(stereo.Compute(p[0], p[1]).heights.height.data);
  }
  cv::setNumThreads(-1);
}
BENCHMARK(BM_StereoStructure)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
