// Tracker speed: one sequence-mode frame of the triangle tracker at 80x60
// (Lab conversion, k-means for the three cues warm-started from the last
// frame, one generation of 100 particles x 3 cues), on rendered frames of
// the default world; and single-image mode (100 iterations) for scale.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include <array>
#include <cstring>
#include <filesystem>
#include <limits>

#include "trail/sensors/fisheye.hpp"
#include "trail/sensors/kinect.hpp"
#include "trail/render/renderer.hpp"
#include "trail/scenario/load.hpp"
#include "trail/tracker/arc_tracker.hpp"
#include "trail/tracker/kinect_tracker.hpp"
#include "trail/tracker/stereo_structure.hpp"
#include "trail/tracker/triangle_tracker.hpp"

namespace {

std::vector<cv::Mat> Frames(cv::Size size) {
  const trail::specs::Scenario sc = trail::scenario::DefaultScenario();
  const trail::worlds::World world = trail::worlds::World::Generate(sc.world);
  trail::render::Renderer renderer(world, sc.light);
  const trail::specs::Intrinsics k = trail::specs::IntrinsicsOf(sc.camera);
  std::vector<cv::Mat> frames;
  for (double s = 5; s < 65; s += 0.5) {  // 10 Hz at walking pace, roughly
    Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
    X_WV.translation() = world.GroundAt(world.trail().PointAt(s));
    X_WV.linear() = Eigen::AngleAxisd(world.trail().HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    cv::Mat bgr = renderer.Render(X_WV * trail::specs::CameraMount(sc.camera), k, 0.05, 400).bgr;
    if (bgr.size() != size) cv::resize(bgr, bgr, size, 0, 0, cv::INTER_AREA);
    frames.push_back(bgr);
  }
  return frames;
}

// Arguments: the input image size (the filter always works at 80x60).
void BM_TrackerSequenceFrame(benchmark::State& state) {
  const auto frames = Frames({static_cast<int>(state.range(0)), static_cast<int>(state.range(1))});
  trail::tracker::TriangleTracker tracker(trail::scenario::DefaultScenario().tracker);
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

// The arc tracker: one frame (resize to 160x120, Lab and k-means of
// the forward half's ground pixels for the three cues, 200 particles
// predicted by odometry and weighed) on the left fisheye's rendered views
// along the default world's trail, calibrated from the file the bed writes.
void BM_ArcTrackerFrame(benchmark::State& state) {
  const trail::specs::Scenario sc = trail::scenario::DefaultScenario();
  const trail::worlds::World world = trail::worlds::World::Generate(sc.world);
  trail::render::Renderer renderer(world, sc.light);
  const trail::specs::FisheyeRigSpec& rig = sc.fisheye;
  trail::sensors::FisheyeCamera lens(rig.lens, rig.cube_face_px);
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
  trail::sensors::SaveFisheyeCalibration(rig.lens, rig.Mount(true), calib.string());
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

// The default world's fisheye pair (left, right pictures) rendered at arc
// lengths s0, s0 + step, ... below s1, the robot drawn where it stands.
std::vector<std::array<cv::Mat, 2>> FisheyePairsAlongTheDefaultTrail(double s0, double s1, double step) {
  const trail::specs::Scenario sc = trail::scenario::DefaultScenario();
  const trail::worlds::World world = trail::worlds::World::Generate(sc.world);
  trail::render::Renderer renderer(world, sc.light);
  const trail::specs::FisheyeRigSpec& rig = sc.fisheye;
  trail::sensors::FisheyeCamera lens(rig.lens, rig.cube_face_px);
  std::vector<std::array<cv::Mat, 2>> pairs;
  for (double s = s0; s < s1; s += step) {
    Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
    X_WV.translation() = world.GroundAt(world.trail().PointAt(s));
    X_WV.linear() = Eigen::AngleAxisd(world.trail().HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    renderer.SetRobotPose(X_WV);
    const auto atlases =
        lens.RenderFaces(renderer, {X_WV * rig.Mount(true), X_WV * rig.Mount(false)}, rig.near_m, rig.far_m, {1.6, 1.6});
    pairs.push_back({lens.Remap(atlases[0]).bgr, lens.Remap(atlases[1]).bgr});
  }
  return pairs;
}

// Rasmussen et al. 2011's structure cue for one fisheye pair: rectify both forward
// halves to 480x320, SGBM (64 disparities, 5 px blocks, 3-way), reproject
// to a 5 cm height grid; on rendered pairs along the default trail.
void BM_StereoStructure(benchmark::State& state) {
  const trail::specs::FisheyeRigSpec rig = trail::scenario::DefaultScenario().fisheye;
  const std::vector<std::array<cv::Mat, 2>> pairs = FisheyePairsAlongTheDefaultTrail(5, 25, 2);
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  trail::sensors::SaveFisheyeCalibration(rig.lens, rig.Mount(true), (dir / "bench_stereo_left.yaml").string());
  trail::sensors::SaveFisheyeCalibration(rig.lens, rig.Mount(false), (dir / "bench_stereo_right.yaml").string());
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

namespace {

// The Kinect paper's pair at dusk along the default trail (both Kinects' colour and
// measured depth, 320x240), and their calibrations as the bed writes them.
struct KinectSequence {
  std::vector<std::vector<trail::tracker::KinectImage>> frames;
  std::vector<trail::tracker::PinholeCamera> cameras;
};
const KinectSequence& DuskKinectFrames() {
  static const KinectSequence sequence = [] {
    trail::specs::Scenario sc = trail::scenario::DefaultScenario();
    sc.light.sun_elevation_deg = 2;
    sc.light.sun_intensity = 0.12;
    sc.light.sky_intensity = 0.08;
    const trail::worlds::World world = trail::worlds::World::Generate(sc.world);
    trail::render::Renderer renderer(world, sc.light);
    trail::sensors::Kinect left(trail::specs::KinectLeft(), 1), right(trail::specs::KinectRight(), 2);
    KinectSequence out;
    out.cameras = {trail::sensors::CalibrationOf(left.spec()), trail::sensors::CalibrationOf(right.spec())};
    for (double s = 5; s < 14; s += 0.075) {
      Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
      X_WV.translation() = world.GroundAt(world.trail().PointAt(s));
      X_WV.linear() = Eigen::AngleAxisd(world.trail().HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      renderer.SetRobotPose(X_WV);
      const auto pair = trail::sensors::Kinect::CaptureTogether(renderer, X_WV, {&left, &right}, {&right, &left});
      out.frames.push_back({{pair[0].bgr, pair[0].depth}, {pair[1].bgr, pair[1].depth}});
    }
    return out;
  }();
  return sequence;
}

}  // namespace

// The Kinect paper's maps of one pair: joint k-means of both pictures at 160x120,
// every pixel placed in the 0.1 m grid, PCL's k = 25 normals of the depth
// points (two threads), height and normal MAD windows.
void BM_KinectMaps(benchmark::State& state) {
  const KinectSequence& seq = DuskKinectFrames();
  trail::tracker::KinectTrackerOptions options;
  options.map.threads = static_cast<int>(state.range(0));
  trail::tracker::KinectTracker tracker(seq.cameras, options);
  size_t i = 0;
  double points = 0;
  for (auto _ : state) {
    tracker.Prepare(seq.frames[i++ % seq.frames.size()]);
    points += static_cast<double>(tracker.maps().points.size());
  }
  state.counters["depth_points"] = points / static_cast<double>(state.iterations());
  // FNV-1a over the structure maps' bits of the first 20 pairs: a change
  // meant to be pure speed must leave it as it was (read it with
  // --benchmark_format=json).
  std::uint64_t digest = 0xcbf29ce484222325ull;
  auto fold = [&digest](const std::vector<float>& values) {
    for (float v : values) {
      std::uint32_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      digest = (digest ^ bits) * 0x100000001b3ull;
    }
  };
  trail::tracker::KinectTracker fresh(seq.cameras, options);
  for (size_t f = 0; f < 20; ++f) {
    fresh.Prepare(seq.frames[f]);
    fold(fresh.maps().height_mad);
    fold(fresh.maps().normal_mad);
  }
  state.counters["maps_digest"] = static_cast<double>(digest & 0xffffffu);
}
BENCHMARK(BM_KinectMaps)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The normals alone (PCL, k = 25) on one pair's depth points.
void BM_KinectNormals(benchmark::State& state) {
  const KinectSequence& seq = DuskKinectFrames();
  trail::tracker::KinectTracker tracker(seq.cameras);
  tracker.Prepare(seq.frames[0]);
  const std::vector<Eigen::Vector3f> points = tracker.maps().points;
  for (auto _ : state)
    benchmark::DoNotOptimize(trail::tracker::NormalVerticals(points, 25, static_cast<int>(state.range(0))).data());
  state.counters["points"] = static_cast<double>(points.size());
}
BENCHMARK(BM_KinectNormals)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// One whole frame of the Kinect tracker: the maps and 200 particles
// predicted by odometry and weighed on them.
void BM_KinectTrackerFrame(benchmark::State& state) {
  const KinectSequence& seq = DuskKinectFrames();
  trail::tracker::KinectTracker tracker(seq.cameras);
  size_t i = 0;
  double found = 0;
  for (auto _ : state) {
    const auto e = tracker.Update(seq.frames[i++ % seq.frames.size()], {0.075, 0.0, 0.0});
    found += e.arc.trail ? 1 : 0;
  }
  state.counters["trail_found"] = found / static_cast<double>(state.iterations());
}
BENCHMARK(BM_KinectTrackerFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

// The left Kinect's first dusk frame as an organised 160x120 cloud in the
// vehicle frame (NaN where there is no depth), as the tracker builds it.
std::vector<Eigen::Vector3f> LeftKinectGrid() {
  const KinectSequence& seq = DuskKinectFrames();
  const auto& cam = seq.cameras[0];
  const cv::Mat& depth = seq.frames[0][0].depth;
  std::vector<Eigen::Vector3f> grid(160 * 120, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) {
      const float z = depth.at<float>(2 * v + 1, 2 * u + 1);
      if (z <= 0) continue;
      const Eigen::Vector3d r = cam.Ray({2.0 * u + 1, 2.0 * v + 1});
      grid[static_cast<size_t>(v * 160 + u)] = (cam.X_VC * (r / r.z() * z)).cast<float>();
    }
  return grid;
}

// The same with PCL's organised search on each camera's pixel grid.
void BM_KinectNormalsOrganised(benchmark::State& state) {
  const std::vector<Eigen::Vector3f> grid = LeftKinectGrid();
  for (auto _ : state) {
    for (int c = 0; c < 2; ++c)
      benchmark::DoNotOptimize(
          trail::tracker::OrganizedNormalVerticals(grid, 160, 120, 25, static_cast<int>(state.range(0))).data());
  }
}
BENCHMARK(BM_KinectNormalsOrganised)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same with the window search (9x9 pixels) the tracker uses.
void BM_KinectNormalsWindow(benchmark::State& state) {
  const std::vector<Eigen::Vector3f> grid = LeftKinectGrid();
  for (auto _ : state) {
    for (int c = 0; c < 2; ++c)
      benchmark::DoNotOptimize(
          trail::tracker::WindowNormalVerticals(grid, 160, 120, 25, 4, static_cast<int>(state.range(0))).data());
  }
}
BENCHMARK(BM_KinectNormalsWindow)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The arc tracker with every cue at once (Rasmussen et al. 2011 could not run
// appearance and stereo together at 8 Hz): appearance on the left lens,
// stereo structure on the pair, the lidar penalty for a few obstacle hits;
// one whole frame on two threads (SGBM's), on rendered pairs along the
// default trail.
void BM_ArcTrackerAllCues(benchmark::State& state) {
  const trail::specs::FisheyeRigSpec rig = trail::scenario::DefaultScenario().fisheye;
  const double step = 0.094;  // 0.75 m/s at 8 Hz
  const std::vector<std::array<cv::Mat, 2>> pairs = FisheyePairsAlongTheDefaultTrail(5, 8, step);
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  trail::sensors::SaveFisheyeCalibration(rig.lens, rig.Mount(true), (dir / "bench_all_left.yaml").string());
  trail::sensors::SaveFisheyeCalibration(rig.lens, rig.Mount(false), (dir / "bench_all_right.yaml").string());
  const auto left = trail::tracker::FisheyeModel::Load((dir / "bench_all_left.yaml").string());
  const auto right = trail::tracker::FisheyeModel::Load((dir / "bench_all_right.yaml").string());
  std::filesystem::remove(dir / "bench_all_left.yaml");
  std::filesystem::remove(dir / "bench_all_right.yaml");
  trail::tracker::ArcTrackerOptions options;
  options.structure_weight = 1.0;
  options.lidar_weight = 1.0;
  trail::tracker::ArcTracker tracker(left, right, options);
  const std::vector<Eigen::Vector2d> obstacles{{3.0, 1.2}, {3.1, 1.25}, {4.5, -1.4}, {2.2, -1.0}};
  cv::setNumThreads(2);
  size_t i = 0;
  double found = 0;
  for (auto _ : state) {
    const auto& p = pairs[i++ % pairs.size()];
    tracker.SetObstacles(obstacles);
    found += tracker.Update(p[0], p[1], {step, 0.0, 0.0}).trail ? 1 : 0;
  }
  cv::setNumThreads(-1);
  state.counters["trail_found"] = found / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ArcTrackerAllCues)->Unit(benchmark::kMillisecond)->UseRealTime();
