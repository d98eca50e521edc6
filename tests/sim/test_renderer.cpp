#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "trail/sim/camera.hpp"
#include "trail/sim/renderer.hpp"
#include "trail/sim/scenario.hpp"
#include "trail/tracker/pinhole_camera.hpp"

namespace trail::sim {
namespace {

// The tracker's calibrated model, filled from the sim's camera spec as the
// calibration file is; its projection code is the tracker's own.
tracker::PinholeCamera Calibration(const CameraSpec& spec) { return CalibrationOf(spec); }

Eigen::Isometry3d PoseOnTrail(const worlds::World& world, double s) {
  Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
  X_WV.translation() = world.GroundAt(world.trail().PointAt(s));
  X_WV.linear() = Eigen::AngleAxisd(world.trail().HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X_WV;
}

TEST(Renderer, CoreProfileContext) {
  const Scenario sc = DefaultScenario();
  worlds::WorldSpec spec = sc.world;
  spec.trail.length_m = 40;
  const worlds::World world = worlds::World::Generate(spec);
  Renderer renderer(world, sc.light);
  const std::string version = renderer.GlVersion();
  ASSERT_FALSE(version.empty());
  EXPECT_GE(std::stod(version.substr(0, 3)), 3.3) << version;
  EXPECT_NE(version.find("Core"), std::string::npos) << version;
}

TEST(Renderer, TrailMaskAgreesWithProjectedGroundTruth) {
  // Bare ground: the tall grass beside the tread would hide its edges (the
  // mask is where the tread is seen; that is tested below).
  Scenario sc = DefaultScenario();
  sc.world.vegetation.enabled = false;
  sc.world.obstacle_scatter.per_km = 0;
  const worlds::World world = worlds::World::Generate(sc.world);
  Renderer renderer(world, sc.light);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const tracker::PinholeCamera cam = Calibration(sc.camera);
  int checked = 0;
  double worst = 0;
  for (double s0 : {10.0, 47.0, 120.0}) {
    const Eigen::Isometry3d X_WC = PoseOnTrail(world, s0) * cam.X_VC;
    const RenderedView view = renderer.Render(X_WC, k, sc.camera.near_m, sc.camera.far_m);
    ASSERT_EQ(view.trail_mask.size(), cv::Size(k.width, k.height));
    ASSERT_GT(cv::countNonZero(view.trail_mask), 1000);
    // Boundary pixels: trail pixels with a non-trail 4-neighbour, and back.
    cv::Mat eroded, dilated, boundary;
    cv::erode(view.trail_mask, eroded, cv::Mat());
    cv::dilate(view.trail_mask, dilated, cv::Mat());
    boundary = dilated - eroded;
    // The trail's edges 1.5-8 m ahead, on the ground, through the calibration.
    for (double s = s0 + 1.5; s < s0 + 8; s += 0.25) {
      const Eigen::Vector2d c = world.trail().PointAt(s);
      const double h = world.trail().HeadingAt(s);
      const Eigen::Vector2d n(-std::sin(h), std::cos(h));
      const auto [left, right] = world.trail().EdgesAt(s);
      for (double side : {-1.0, 1.0}) {
        const Eigen::Vector2d e = c + (side > 0 ? left : -right) * n;
        const Eigen::Vector3d p_W = world.GroundAt(e);
        const auto uv = cam.Project(X_WC.inverse() * p_W);
        if (!uv || uv->x() < 3 || uv->y() < 3 || uv->x() > k.width - 4 || uv->y() > k.height - 4) continue;
        double best = 1e9;
        for (int dy = -3; dy <= 3; ++dy)
          for (int dx = -3; dx <= 3; ++dx) {
            const int x = static_cast<int>(std::lround(uv->x())) + dx, y = static_cast<int>(std::lround(uv->y())) + dy;
            if (boundary.at<uchar>(y, x))
              best = std::min(best, std::hypot(x - uv->x(), y - uv->y()));
          }
        worst = std::max(worst, best);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 60);
  EXPECT_LE(worst, 1.0) << "a trail edge is farther than 1 px from the rendered mask's edge";
}

TEST(Renderer, ImageLooksLikeSunlitGroundAndSky) {
  const Scenario sc = DefaultScenario();
  const worlds::World world = worlds::World::Generate(sc.world);
  Renderer renderer(world, sc.light);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const RenderedView v = renderer.Render(PoseOnTrail(world, 20) * CameraMount(sc.camera), k, 0.05, 400);
  // Sky (top rows) is bright and blue; the tread is brighter than the grass;
  // both are textured, not flat.
  const cv::Scalar sky = cv::mean(v.bgr.rowRange(0, 20));
  EXPECT_GT(sky[0], sky[2]);
  EXPECT_GT(sky[0], 150);
  cv::Scalar tread_mean, tread_sd, grass_mean, grass_sd;
  cv::Mat lower = v.bgr.rowRange(300, 480), lower_mask = v.trail_mask.rowRange(300, 480);
  cv::meanStdDev(lower, tread_mean, tread_sd, lower_mask);
  cv::meanStdDev(lower, grass_mean, grass_sd, ~lower_mask);
  EXPECT_GT(tread_mean[2], grass_mean[2] + 30);  // redder, brighter dirt
  EXPECT_GT(grass_mean[1], grass_mean[2]);       // green grass
  EXPECT_GT(tread_sd[1], 3.0);
  EXPECT_GT(grass_sd[1], 3.0);
}

TEST(Renderer, NoCracksBetweenLevelsOfDetail) {
  // Sky showing through the ground (a crack between tiles of different
  // detail) would be a bright blue pixel well below the horizon.
  const Scenario sc = DefaultScenario();
  const worlds::World world = worlds::World::Generate(sc.world);
  Renderer renderer(world, sc.light);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const Eigen::Isometry3d X_VC = CameraMount(sc.camera);
  // The horizon row of a level camera tilted down by pitch_deg, plus a margin
  // for the terrain's undulation.
  const int first_row = static_cast<int>(k.cy - k.fy * std::tan(sc.camera.pitch_deg * M_PI / 180.0)) + 60;
  int sky_pixels = 0, ground_pixels = 0;
  for (double s = 5; s < 230; s += 15) {
    const RenderedView v = renderer.Render(PoseOnTrail(world, s) * X_VC, k, 0.05, 400);
    for (int y = first_row; y < k.height; ++y)
      for (int x = 0; x < k.width; ++x) {
        const cv::Vec3b p = v.bgr.at<cv::Vec3b>(y, x);
        const bool sky = p[0] > p[2] + 25 && p[0] > p[1] && p[0] > 150;
        sky_pixels += sky ? 1 : 0;
        ++ground_pixels;
      }
  }
  EXPECT_GT(ground_pixels, 1000000);
  EXPECT_EQ(sky_pixels, 0);
}

TEST(Renderer, SameViewSameImage) {
  const Scenario sc = DefaultScenario();
  const worlds::World world = worlds::World::Generate(sc.world);
  Renderer a(world, sc.light);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const Eigen::Isometry3d X = PoseOnTrail(world, 33) * CameraMount(sc.camera);
  const RenderedView v1 = a.Render(X, k, 0.05, 400);
  a.Render(PoseOnTrail(world, 90) * CameraMount(sc.camera), k, 0.05, 400);
  const RenderedView v2 = a.Render(X, k, 0.05, 400);
  EXPECT_EQ(cv::norm(v1.bgr, v2.bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(v1.trail_mask, v2.trail_mask, cv::NORM_INF), 0.0);
}

TEST(CameraModels, SimTrackerAndOpenCvProjectAlike) {
  CameraSpec spec;
  const Intrinsics k = IntrinsicsOf(spec);
  const tracker::PinholeCamera cam = Calibration(spec);
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.3, 0.2, 3), Eigen::Vector3d(-1.2, 0.6, 5.5),
                                  Eigen::Vector3d(2.0, -0.9, 12)}) {
    Eigen::Vector2d sim_uv;
    ASSERT_TRUE(ProjectPinhole(k, p, &sim_uv));
    const auto tracker_uv = cam.Project(p);
    ASSERT_TRUE(tracker_uv.has_value());
    std::vector<cv::Point2d> cv_uv;
    cv::projectPoints(std::vector<cv::Point3d>{{p.x(), p.y(), p.z()}}, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K,
                      cv::noArray(), cv_uv);
    EXPECT_NEAR((sim_uv - *tracker_uv).norm(), 0, 1e-9);
    EXPECT_NEAR(sim_uv.x(), cv_uv[0].x, 1e-9);
    EXPECT_NEAR(sim_uv.y(), cv_uv[0].y, 1e-9);
  }
}

}  // namespace
}  // namespace trail::sim
