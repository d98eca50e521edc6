#include <gtest/gtest.h>

#include <algorithm>
#include <utility>
#include <vector>
#include <cstdio>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "trail/sensors/camera.hpp"
#include "trail/sensors/fisheye.hpp"
#include "trail/scenario/load.hpp"
#include "trail/tracker/arc_tracker.hpp"
#include "trail/tracker/fisheye_model.hpp"
#include "trail/tracker/stereo_structure.hpp"
#include "../helpers.hpp"

namespace trail::sensors {
using namespace trail::specs;
using namespace trail::render;
using namespace trail::scenario;

namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

FisheyeLensSpec Lens(LensModel model) {
  FisheyeLensSpec lens;
  lens.model = model;
  if (model == LensModel::kKannalaBrandt) lens.kb = {-0.02, 0.004, -0.0005, 0.00002};
  if (model == LensModel::kScaramuzza) lens.pol = FitScaramuzza(lens.focal_px, lens.focal_px * 92.5 * kDeg);
  return lens;
}

constexpr LensModel kModels[] = {LensModel::kEquidistant, LensModel::kEquisolid, LensModel::kKannalaBrandt,
                                 LensModel::kScaramuzza};

TEST(FisheyeLens, RayAndProjectionAreInverse) {
  for (LensModel model : kModels) {
    const FisheyeLensSpec lens = Lens(model);
    int checked = 0;
    for (int v = 0; v < lens.height; v += 23)
      for (int u = 0; u < lens.width; u += 29) {
        Eigen::Vector3d ray;
        if (!FisheyeRay(lens, u, v, &ray)) continue;
        Eigen::Vector2d uv;
        ASSERT_TRUE(FisheyeProject(lens, 3.0 * ray, &uv)) << Name(model);
        EXPECT_NEAR(uv.x(), u, 1e-6) << Name(model);
        EXPECT_NEAR(uv.y(), v, 1e-6) << Name(model);
        ++checked;
      }
    EXPECT_GT(checked, 300) << Name(model);
  }
}

TEST(FisheyeLens, EquidistantAndKannalaBrandtMatchOpenCV) {
  for (LensModel model : {LensModel::kEquidistant, LensModel::kKannalaBrandt}) {
    const FisheyeLensSpec lens = Lens(model);
    const cv::Matx33d K(lens.focal_px, 0, lens.CentreX(), 0, lens.focal_px, lens.CentreY(), 0, 0, 1);
    const cv::Vec4d D(lens.kb[0], lens.kb[1], lens.kb[2], lens.kb[3]);
    std::vector<cv::Point3d> points;
    for (double theta = 2; theta < 89; theta += 7)
      for (double phi = -170; phi < 180; phi += 40)
        points.emplace_back(std::sin(theta * kDeg) * std::cos(phi * kDeg), std::sin(theta * kDeg) * std::sin(phi * kDeg),
                            std::cos(theta * kDeg));
    std::vector<cv::Point2d> cv_uv;
    cv::fisheye::projectPoints(points, cv_uv, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D);
    for (size_t i = 0; i < points.size(); ++i) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(FisheyeProject(lens, {points[i].x, points[i].y, points[i].z}, &uv));
      EXPECT_NEAR(uv.x(), cv_uv[i].x, 1e-6) << Name(model) << " point " << i;
      EXPECT_NEAR(uv.y(), cv_uv[i].y, 1e-6) << Name(model) << " point " << i;
    }
  }
  // Beyond 90 degrees off the axis OpenCV's model does not apply; the
  // equidistant mapping goes on linearly.
  const FisheyeLensSpec lens = Lens(LensModel::kEquidistant);
  Eigen::Vector2d uv;
  ASSERT_TRUE(FisheyeProject(lens, {std::sin(92 * kDeg), 0, std::cos(92 * kDeg)}, &uv));
  EXPECT_NEAR(uv.x() - lens.CentreX(), lens.focal_px * 92 * kDeg, 1e-9);
  EXPECT_FALSE(FisheyeProject(lens, {std::sin(93 * kDeg), 0, std::cos(93 * kDeg)}, &uv));  // past 185 / 2
}

TEST(FisheyeLens, TheTrackersModelReadsTheCalibrationAndAgrees) {
  const fs::path dir = fs::path(::testing::TempDir()) / "trailbed_fisheye_calib";
  fs::create_directories(dir);
  const FisheyeRigSpec rig;
  for (LensModel model : kModels) {
    const FisheyeLensSpec lens = Lens(model);
    const std::string path = (dir / (std::string(Name(model)) + ".yaml")).string();
    SaveFisheyeCalibration(lens, rig.Mount(true), path);
    const tracker::FisheyeModel robot = tracker::FisheyeModel::Load(path);
    EXPECT_TRUE(robot.X_VC.isApprox(rig.Mount(true), 1e-12));
    double worst = 0;
    for (double theta = 0; theta <= 92.5; theta += 2.5)
      for (double phi = -180; phi < 180; phi += 15) {
        const Eigen::Vector3d ray(std::sin(theta * kDeg) * std::cos(phi * kDeg),
                                  std::sin(theta * kDeg) * std::sin(phi * kDeg), std::cos(theta * kDeg));
        Eigen::Vector2d sim_uv;
        ASSERT_TRUE(FisheyeProject(lens, ray, &sim_uv));
        const auto uv = robot.Project(ray);
        ASSERT_TRUE(uv.has_value()) << Name(model) << " theta " << theta;
        worst = std::max(worst, (*uv - sim_uv).norm());
        // And back: the tracker's ray of the sim's pixel.
        const auto back = robot.Ray(sim_uv);
        ASSERT_TRUE(back.has_value());
        Eigen::Vector2d again;
        ASSERT_TRUE(FisheyeProject(lens, *back, &again));
        worst = std::max(worst, (again - sim_uv).norm());
      }
    EXPECT_LE(worst, 0.5) << Name(model) << ": the tracker's reading is off by up to " << worst << " px";
  }
}

TEST(FisheyeLens, BadCalibrationFilesAreNamed) {
  const fs::path dir = fs::path(::testing::TempDir()) / "trailbed_fisheye_bad";
  fs::create_directories(dir);
  const std::string path = (dir / "bad.yaml").string();
  std::ofstream(path) << "%YAML:1.0\nmodel: pinhole\n";
  try {
    tracker::FisheyeModel::Load(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("key 'model' must be one of"), std::string::npos) << e.what();
  }
  EXPECT_THROW(tracker::FisheyeModel::Load((dir / "missing.yaml").string()), std::runtime_error);
}

using testing::WriteMarkerObj;

TEST(FisheyeRender, MarkersAppearWhereTheLensPutsThem) {
  const fs::path dir = fs::path(::testing::TempDir()) / "trailbed_fisheye_markers";
  fs::create_directories(dir);
  worlds::WorldSpec spec = testing::FlatBareSpec();
  // Markers around the lens (at s = 10 + 0.6, 1.15 m up): straight below
  // to above the lens' horizon (92 degrees off its axis).
  struct Marker {
    double s, lateral, height;
  };
  const std::vector<Marker> markers = {{11.4, 0.3, 0.0},  {12.6, -0.9, 0.05}, {9.0, 1.4, 0.3},
                                       {13.5, 1.5, 0.8},  {8.0, -2.0, 1.0},   {14.0, 0.0, 1.23},
                                       {7.4, 0.4, 1.2}, {7.5, 0.5, 0.6}};
  for (size_t i = 0; i < markers.size(); ++i) {
    const fs::path mesh = dir / ("marker" + std::to_string(i) + ".obj");
    WriteMarkerObj(mesh, 0.035, markers[i].height);
    spec.props.push_back({mesh.string(), markers[i].s, markers[i].lateral, 0.0, 1.0});
  }
  const worlds::World world = worlds::World::Generate(spec);
  LightSpec light;
  light.sun_elevation_deg = 60;
  Renderer renderer(world, light);
  FisheyeRigSpec rig;
  FisheyeCamera camera(rig.lens, rig.cube_face_px);
  const Eigen::Isometry3d X_WV = testing::VehicleOnTrail(world, 10.0);
  const Eigen::Isometry3d X_WC = X_WV * rig.Mount(true);
  const RenderedView view = camera.Render(renderer, X_WC, rig.near_m, rig.far_m, 1.6);
  // Red blobs.
  cv::Mat red(view.bgr.size(), CV_8UC1);
  for (int y = 0; y < red.rows; ++y)
    for (int x = 0; x < red.cols; ++x) {
      const cv::Vec3b c = view.bgr.at<cv::Vec3b>(y, x);
      red.at<std::uint8_t>(y, x) = c[2] > 60 && c[2] > 3 * c[1] && c[2] > 3 * c[0] ? 255 : 0;
    }
  const FisheyeLensSpec& lens = rig.lens;
  const cv::Matx33d K(lens.focal_px, 0, lens.CentreX(), 0, lens.focal_px, lens.CentreY(), 0, 0, 1);
  int beyond_90 = 0;
  for (size_t i = 0; i < markers.size(); ++i) {
    const worlds::Instance& in = world.instances()[i];
    const Eigen::Vector3d centre = in.position.cast<double>() + Eigen::Vector3d(0, 0, markers[i].height);
    const Eigen::Vector3d p_C = X_WC.inverse() * centre;
    Eigen::Vector2d expected;
    ASSERT_TRUE(FisheyeProject(lens, p_C, &expected)) << "marker " << i;
    // The blob around the expected place.
    const cv::Rect box(static_cast<int>(expected.x()) - 15, static_cast<int>(expected.y()) - 15, 31, 31);
    const cv::Rect roi = box & cv::Rect(0, 0, red.cols, red.rows);
    const cv::Moments mom = cv::moments(red(roi), true);
    ASSERT_GT(mom.m00, 3) << "marker " << i << " not seen near " << expected.transpose();
    const Eigen::Vector2d found(roi.x + mom.m10 / mom.m00, roi.y + mom.m01 / mom.m00);
    EXPECT_LE((found - expected).norm(), 1.0) << "marker " << i << " at " << found.transpose() << ", lens says "
                                              << expected.transpose();
    const double theta = std::atan2(p_C.head<2>().norm(), p_C.z()) / kDeg;
    if (theta > 90) {
      ++beyond_90;
      continue;
    }
    // In front of the lens plane: OpenCV's Kannala-Brandt projection (k = 0) agrees.
    std::vector<cv::Point2d> cv_uv;
    cv::fisheye::projectPoints(std::vector<cv::Point3d>{{p_C.x(), p_C.y(), p_C.z()}}, cv_uv, cv::Vec3d(0, 0, 0),
                               cv::Vec3d(0, 0, 0), K, cv::Vec4d(0, 0, 0, 0));
    EXPECT_LE((found - Eigen::Vector2d(cv_uv[0].x, cv_uv[0].y)).norm(), 1.0) << "marker " << i;
  }
  EXPECT_GE(beyond_90, 2);
}

TEST(FisheyeRender, TheRobotsChassisIsInTheRearHalf) {
  worlds::WorldSpec spec;
  spec.trail.length_m = 40;
  spec.vegetation.enabled = false;
  const worlds::World world = worlds::World::Generate(spec);
  Renderer renderer(world, LightSpec{});
  FisheyeRigSpec rig;
  FisheyeCamera camera(rig.lens, 256);
  const Eigen::Isometry3d X_WV = testing::VehicleOnTrail(world, 10.0);
  const RenderedView bare = camera.Render(renderer, X_WV * rig.Mount(true), rig.near_m, rig.far_m, 1.6, true);
  renderer.SetRobotPose(X_WV);
  const RenderedView with = camera.Render(renderer, X_WV * rig.Mount(true), rig.near_m, rig.far_m, 1.6, true);
  // The chassis (0.56 m high) is nearer than the ground: ranges shrink behind the lens.
  int nearer_rear = 0, nearer_front = 0;
  for (int y = 0; y < with.depth.rows; ++y)
    for (int x = 0; x < with.depth.cols; ++x) {
      const float a = bare.depth.at<float>(y, x), b = with.depth.at<float>(y, x);
      if (a > 0 && b > 0 && b < a - 0.2f) (x < with.depth.cols / 2 ? nearer_rear : nearer_front) += 1;
    }
  EXPECT_GT(nearer_rear, 5000);
  EXPECT_LT(nearer_front, nearer_rear / 10);
  // Straight below the lens (its axis) the range is the height above the ground.
  const float below = bare.depth.at<float>(static_cast<int>(rig.lens.CentreY()), static_cast<int>(rig.lens.CentreX()));
  EXPECT_NEAR(below, rig.position_m.z(), 0.03);
}

// The pair's calibrations as the tracker reads them: written by the bed's
// SaveFisheyeCalibration, loaded by tracker::FisheyeModel.
std::pair<tracker::FisheyeModel, tracker::FisheyeModel> CalibratedPair(const FisheyeRigSpec& rig) {
  // Named after the test: tests run in parallel processes.
  const auto dir = std::filesystem::path(TRAIL_BINARY_DIR) / "test_out";
  std::filesystem::create_directories(dir);
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  std::array<tracker::FisheyeModel, 2> m;
  for (int side = 0; side < 2; ++side) {
    const auto file = dir / ("trailbed_" + test + (side == 0 ? "_left.yaml" : "_right.yaml"));
    SaveFisheyeCalibration(rig.lens, rig.Mount(side == 0), file.string());
    m[static_cast<size_t>(side)] = tracker::FisheyeModel::Load(file.string());
    std::filesystem::remove(file);
  }
  return {m[0], m[1]};
}

TEST(FisheyeRender, StereoHeightsShowTheTreadBelowTheGrassBesideIt) {
  // Rasmussen et al. 2011's structure cue on the bed's fisheye pair: the forward halves
  // rectified and matched (SGBM), heights on a ground grid. On the default
  // field trail the tread lies in its trough, the ground beside it stands
  // above (Rasmussen et al. 2011: "only a few inches"); the height snakes prefer the true
  // region (measured: 0.053 at the truth, at most -0.002 shifted or resized).
  const Scenario sc = DefaultScenario();
  worlds::WorldSpec spec = sc.world;
  spec.trail.length_m = 40;
  const worlds::World world = worlds::World::Generate(spec);
  Renderer renderer(world, sc.light);
  const FisheyeRigSpec& rig = sc.fisheye;
  FisheyeCamera lens(rig.lens, rig.cube_face_px);
  const auto [left, right] = CalibratedPair(rig);
  const tracker::StereoRig stereo(left, right);
  EXPECT_NEAR(stereo.baseline_m(), rig.baseline_m, 1e-9);
  const double s = 12.0;
  const Eigen::Isometry3d X_WV = testing::VehicleOnTrail(world, s);
  renderer.SetRobotPose(X_WV);
  const auto views = lens.RenderFaces(renderer, {X_WV * rig.Mount(true), X_WV * rig.Mount(false)}, rig.near_m,
                                      rig.far_m, {1.6, 1.6});
  const tracker::StereoRig::Result r = stereo.Compute(lens.Remap(views[0]).bgr, lens.Remap(views[1]).bgr);
  const worlds::Trail& trail = world.trail();
  std::vector<double> tread, beside;
  const Eigen::Isometry3d X_VW = X_WV.inverse();
  for (double d = 1.5; d <= 4.0; d += 0.1) {
    const double h = trail.HeadingAt(s + d), w = trail.WidthAt(s + d);
    const Eigen::Vector2d c = trail.PointAt(s + d), n(-std::sin(h), std::cos(h));
    for (const double l : {-0.2 * w, 0.0, 0.2 * w}) {
      const Eigen::Vector3d p = X_VW * world.GroundAt(c + l * n);
      if (const auto z = r.heights.At(p.x(), p.y())) tread.push_back(*z);
    }
    for (const double side : {-1.0, 1.0}) {
      const Eigen::Vector3d p = X_VW * world.GroundAt(c + side * (0.5 * w + 0.25) * n);
      if (const auto z = r.heights.At(p.x(), p.y())) beside.push_back(*z);
    }
  }
  ASSERT_GT(tread.size(), 40u);
  ASSERT_GT(beside.size(), 20u);
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const double tread_z = median(tread), beside_z = median(beside);
  // Measured: tread -0.049 m (its 4 cm trough and the grain), 0.25 m
  // beside it +0.011 m.
  EXPECT_NEAR(tread_z, -0.04, 0.03);
  EXPECT_GT(beside_z, tread_z + 0.03);
  // The height snakes: the true state against shifted and resized ones.
  const tracker::TrailState truth{trail.WidthAt(s), 0.0, 0.0, 0.0};
  const tracker::StructureOptions so;
  const double at_truth = tracker::HeightSnakes(r.heights, truth, 0.5, 4.0, so);
  EXPECT_GT(at_truth, 0.02);
  for (const tracker::TrailState& off : {tracker::TrailState{truth.w, 0.0, 0.5, 0.0},
                                         tracker::TrailState{truth.w, 0.0, -0.5, 0.0},
                                         tracker::TrailState{truth.w * 1.8, 0.0, 0.0, 0.0},
                                         tracker::TrailState{truth.w * 0.5, 0.0, 0.0, 0.0}}) {
    EXPECT_LT(tracker::HeightSnakes(r.heights, off, 0.5, 4.0, so), at_truth) << off.dx << " " << off.w;
  }
}

// The arc tracker on the bed's own fisheye views, calibrated from the
// files the bed writes: the default world's field trail, the robot weaving
// 0.25 m about the centreline at 0.075 m a frame (0.75 m/s at 10 Hz) for
// 9 m, odometry the true motion. Median absolute errors of dx, theta, w
// after 15 frames to converge.
struct FollowErrors {
  double dx{0}, theta{0}, w{0};
  int frames{0}, reported{0};
};
FollowErrors FollowTheRenderedTrail(const tracker::ArcTrackerOptions& options, bool stereo) {
  const Scenario sc = DefaultScenario();
  worlds::WorldSpec spec = sc.world;
  spec.trail.length_m = 40;
  const worlds::World world = worlds::World::Generate(spec);
  Renderer renderer(world, sc.light);
  const FisheyeRigSpec& rig = sc.fisheye;
  FisheyeCamera lens(rig.lens, rig.cube_face_px);
  const auto [left, right] = CalibratedPair(rig);
  tracker::ArcTracker arc = stereo ? tracker::ArcTracker(left, right, options) : tracker::ArcTracker(left, options);
  const worlds::Trail& trail = world.trail();
  auto pose = [&](double s) {
    const double l = 0.25 * std::sin(0.6 * s);
    const double h = trail.HeadingAt(s);
    const Eigen::Vector2d p = trail.PointAt(s) + l * Eigen::Vector2d(-std::sin(h), std::cos(h));
    return Eigen::Vector3d(p.x(), p.y(), h + std::atan(0.15 * std::cos(0.6 * s)));
  };
  std::vector<double> dx_err, theta_err, w_err;
  FollowErrors out;
  const double step = 0.075;
  Eigen::Vector3d last = pose(5.0);
  for (int f = 0; 5.0 + f * step <= 14.0; ++f) {
    const double s = 5.0 + f * step;
    const Eigen::Vector3d now = pose(s);
    Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
    X_WV.translation() = world.GroundAt(now.head<2>());
    X_WV.linear() = Eigen::AngleAxisd(now.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    renderer.SetRobotPose(X_WV);
    const auto atlases = lens.RenderFaces(renderer, {X_WV * rig.Mount(true), X_WV * rig.Mount(false)}, rig.near_m,
                                          rig.far_m, {1.6, 1.6});
    const double c = std::cos(last.z()), sn = std::sin(last.z());
    const Eigen::Vector2d d = now.head<2>() - last.head<2>();
    const tracker::PlanarMotion motion{c * d.x() + sn * d.y(), -sn * d.x() + c * d.y(),
                                       std::remainder(now.z() - last.z(), 2 * std::numbers::pi)};
    last = now;
    const tracker::ArcEstimate e =
        arc.Update(lens.Remap(atlases[0]).bgr, stereo ? lens.Remap(atlases[1]).bgr : cv::Mat(), motion);
    if (f < 15) continue;  // converging
    // The truth as the bed reports it: the centreline's offset left of the
    // robot and its direction relative to the robot's heading.
    const worlds::TrailPoint here = trail.Nearest(now.head<2>(), s - 2, s + 2);
    dx_err.push_back(std::abs(e.state.dx + here.lateral));
    theta_err.push_back(std::abs(std::remainder(e.state.theta - (here.heading - now.z()), 2 * std::numbers::pi)));
    w_err.push_back(std::abs(e.state.w - here.width));
    ++out.frames;
    out.reported += e.trail;
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  out.dx = median(dx_err);
  out.theta = median(theta_err);
  out.w = median(w_err);
  return out;
}

TEST(FisheyeRender, TheArcTrackerFollowsTheRenderedTrailWithOdometry) {
  // Appearance alone (the live robot's cue). Measured: median errors dx
  // 0.036 m, theta 0.033 rad, w 0.055 m.
  tracker::ArcTrackerOptions options;
  options.seed = 3;
  const FollowErrors e = FollowTheRenderedTrail(options, false);
  ASSERT_GT(e.frames, 90);
  EXPECT_EQ(e.reported, e.frames);
  EXPECT_LT(e.dx, 0.1);
  EXPECT_LT(e.theta, 0.08);
  EXPECT_LT(e.w, 0.15);
}

TEST(FisheyeRender, TheArcTrackerFollowsTheTrailOnStereoStructureAlone) {
  // Structure alone: no colour used at all, only the stereo heights of the
  // tread's trough against the ground beside it (Rasmussen et al. 2011, IV). Measured:
  // median errors dx 0.117 m, theta 0.096 rad, w 0.22 m; every frame
  // reported as trail.
  tracker::ArcTrackerOptions options;
  options.seed = 3;
  options.appearance_weight = 0;
  options.structure_weight = 1;
  // L_structure / structure_scale_m (0.5 m): a 5 mm height step.
  options.confidence_threshold = 0.01;
  const FollowErrors e = FollowTheRenderedTrail(options, true);
  ASSERT_GT(e.frames, 90);
  EXPECT_LT(e.dx, 0.2);
  EXPECT_LT(e.theta, 0.15);
  EXPECT_LT(e.w, 0.4);
  EXPECT_GT(e.reported, e.frames * 9 / 10);
}

}  // namespace
}  // namespace trail::sensors

namespace trail::sensors {
using namespace trail::specs;
using namespace trail::render;
using namespace trail::scenario;
namespace {

using testing::WriteMarkerObj;

TEST(PerspectiveRender, ABrownConradyLensPutsMarkersWhereTheTrackerAndOpenCVDo) {
  const fs::path dir = fs::path(::testing::TempDir()) / "trailbed_distortion_markers";
  fs::create_directories(dir);
  worlds::WorldSpec spec = testing::FlatBareSpec();
  // Markers ahead of the camera (at s = 10 + 0.45, 1 m up), to the corners.
  struct Marker {
    double s, lateral, height;
  };
  const std::vector<Marker> markers = {{15.0, 0.0, 1.0},  {14.0, 1.9, 2.2}, {14.0, -1.9, 2.2},
                                       {14.0, 1.9, 0.15}, {14.5, -2.1, 0.2}, {18.0, 2.8, 1.0}};
  for (size_t i = 0; i < markers.size(); ++i) {
    const fs::path mesh = dir / ("m" + std::to_string(i) + ".obj");
    WriteMarkerObj(mesh, 0.05, markers[i].height);
    spec.props.push_back({mesh.string(), markers[i].s, markers[i].lateral, 0.0, 1.0});
  }
  const worlds::World world = worlds::World::Generate(spec);
  // The sun low behind the camera (the trail runs east), so each marker is
  // lit evenly on the side it shows.
  LightSpec light;
  light.sun_azimuth_deg = 270;
  light.sun_elevation_deg = 8;
  Renderer renderer(world, light);
  CameraSpec cam;
  cam.pitch_deg = 0;
  cam.distortion = {-0.28, 0.09, 0.0012, -0.0008, 0.0};
  PerspectiveCamera camera(cam);
  const tracker::PinholeCamera calibration = CalibrationOf(cam);  // what the robot reads
  const Eigen::Isometry3d X_WV = testing::VehicleOnTrail(world, 10.0);
  const Eigen::Isometry3d X_WC = X_WV * CameraMount(cam);
  const RenderedView view = camera.Render(renderer, X_WC, 1.6);
  cv::Mat red(view.bgr.size(), CV_8UC1);
  for (int y = 0; y < red.rows; ++y)
    for (int x = 0; x < red.cols; ++x) {
      const cv::Vec3b c = view.bgr.at<cv::Vec3b>(y, x);
      red.at<std::uint8_t>(y, x) = c[2] > 40 && c[2] > 3 * c[1] && c[2] > 3 * c[0] ? 255 : 0;
    }
  int near_corner = 0;
  for (size_t i = 0; i < markers.size(); ++i) {
    const Eigen::Vector3d centre =
        world.instances()[i].position.cast<double>() + Eigen::Vector3d(0, 0, markers[i].height);
    const Eigen::Vector3d p_C = X_WC.inverse() * centre;
    const auto expected = calibration.Project(p_C);
    ASSERT_TRUE(expected.has_value());
    std::vector<cv::Point2d> cv_uv;
    const cv::Matx33d K(calibration.fx, 0, calibration.cx, 0, calibration.fy, calibration.cy, 0, 0, 1);
    cv::projectPoints(std::vector<cv::Point3d>{{p_C.x(), p_C.y(), p_C.z()}}, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K,
                      cv::Mat(calibration.distortion), cv_uv);
    const cv::Rect roi = cv::Rect(static_cast<int>(expected->x()) - 15, static_cast<int>(expected->y()) - 15, 31, 31) &
                         cv::Rect(0, 0, red.cols, red.rows);
    const cv::Moments m = cv::moments(red(roi), true);
    ASSERT_GT(m.m00, 3) << "marker " << i << " not seen near " << expected->transpose();
    const Eigen::Vector2d found(roi.x + m.m10 / m.m00, roi.y + m.m01 / m.m00);
    EXPECT_LE((found - *expected).norm(), 1.0) << "marker " << i << " at " << found.transpose() << ", the tracker says "
                                               << expected->transpose();
    EXPECT_LE((found - Eigen::Vector2d(cv_uv[0].x, cv_uv[0].y)).norm(), 1.0) << "marker " << i;
    const double r = (*expected - Eigen::Vector2d(calibration.cx, calibration.cy)).norm();
    near_corner += r > 250;
  }
  EXPECT_GE(near_corner, 3);  // where the distortion is strong
}

}  // namespace
}  // namespace trail::sensors
