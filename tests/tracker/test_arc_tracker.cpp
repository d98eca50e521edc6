#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>
#include <opencv2/core.hpp>

#include "../../tracker/src/arc_regions.hpp"  // the private classifier, tested here
#include "trail/tracker/arc_tracker.hpp"
#include "trail/tracker/trail_state.hpp"

namespace trail::tracker {
namespace {

// Rasmussen et al. 2011's left lens as the bed calibrates it: 185-degree equidistant,
// 640x480, 1.15 m up looking down, image x along travel.
FisheyeModel DownwardFisheye() {
  FisheyeModel m;
  m.width = 640;
  m.height = 480;
  m.fov_deg = 185;
  m.fx = m.fy = 240.0 / (92.5 * std::numbers::pi / 180.0);
  m.cx = 319.5;
  m.cy = 239.5;
  m.X_VC.translation() = Eigen::Vector3d(0.6, 0.1, 1.15);
  m.X_VC.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return m;
}

TEST(TrailState, ArcCoordinatesInvertTheCentrelineAndItsNormals) {
  for (const double kappa : {-0.35, -0.05, 0.0, 1e-8, 0.2, 0.4})
    for (const double theta : {-0.5, 0.0, 0.3})
      for (const double dx : {-0.8, 0.0, 0.6}) {
        const TrailState x{1.4, kappa, dx, theta};
        for (const double d : {0.0, 0.7, 2.5, 6.0})
          for (const double lateral : {-1.5, -0.3, 0.0, 0.9}) {
            const double h = CentrelineHeading(x, d);
            const Eigen::Vector2d p = CentrelinePoint(x, d) + lateral * Eigen::Vector2d(-std::sin(h), std::cos(h));
            const ArcCoordinates a = ToArc(x, p);
            // (1 um: below 1e-6 1/m the arc is taken as straight.)
            EXPECT_NEAR(a.d, d, 1e-6) << kappa << " " << theta << " " << dx;
            EXPECT_NEAR(a.lateral, lateral, 1e-6) << kappa << " " << theta << " " << dx;
          }
        // The robot (the origin) is -dx from the centreline, at its start.
        const ArcCoordinates robot = ToArc(x, {0, 0});
        EXPECT_NEAR(robot.d, 0, 1e-9);
        EXPECT_NEAR(robot.lateral, -dx, 1e-9);
      }
}

TEST(TrailState, OdometryMovesTheStateAsTheRobotMovesOnTheArc) {
  // Driving 1 m straight ahead while the straight trail, 0.5 m to the left,
  // runs 0.2 rad to the left: the robot drifts sin 0.2 m further right of
  // the centreline.
  const TrailState straight{1.2, 0.0, 0.5, 0.2};
  const TrailState a = Predict(straight, {1.0, 0.0, 0.0});
  EXPECT_NEAR(a.dx, 0.5 + std::sin(0.2), 1e-9);
  EXPECT_NEAR(a.theta, 0.2, 1e-9);
  EXPECT_EQ(a.w, straight.w);
  // Turning in place by 0.1 rad to the left: the trail's direction, seen
  // from the robot, turns 0.1 rad to the right; the offset stays.
  const TrailState b = Predict(straight, {0.0, 0.0, 0.1});
  EXPECT_NEAR(b.theta, 0.1, 1e-9);
  EXPECT_NEAR(b.dx, 0.5, 1e-9);
  // Following a curving centreline exactly (2 m of arc at kappa 0.25):
  // the state stays centred and aligned.
  const TrailState on{1.2, 0.25, 0.0, 0.0};
  const double d = 2.0, k = 0.25;
  const TrailState c = Predict(on, {std::sin(k * d) / k, (1 - std::cos(k * d)) / k, k * d});
  EXPECT_NEAR(c.dx, 0.0, 1e-9);
  EXPECT_NEAR(c.theta, 0.0, 1e-9);
  EXPECT_EQ(c.kappa, on.kappa);
}

TEST(ArcTracker, RegionsProjectIntoTheImageAndBackThroughTheCalibration) {
  // Outline points of a curving region, projected with the calibration and
  // their pixels' rays put back on the ground: the same points.
  const FisheyeModel cam = DownwardFisheye();
  const TrailState x{1.3, 0.15, 0.3, -0.2};
  const RegionOutlines o = Outlines(x, 0.8, 6.0, 1.3, 12);
  int checked = 0;
  for (const auto* ring : {&o.left, &o.trail, &o.right})
    for (const Eigen::Vector2d& g : *ring) {
      const Eigen::Vector3d p_C = cam.X_VC.inverse() * Eigen::Vector3d(g.x(), g.y(), 0.0);
      const auto uv = cam.Project(p_C);
      ASSERT_TRUE(uv.has_value());
      EXPECT_GT(uv->x(), cam.cx);  // ahead of the camera: the forward half
      const auto ray = cam.Ray(*uv);
      ASSERT_TRUE(ray.has_value());
      const Eigen::Vector3d r = cam.X_VC.linear() * *ray, c = cam.X_VC.translation();
      const Eigen::Vector3d back = c - c.z() / r.z() * r;
      EXPECT_LT((back.head<2>() - g).norm(), 1e-6);
      ++checked;
    }
  EXPECT_EQ(checked, 3 * 24);
}

TEST(ArcTracker, TheGroundLookupSeesOnlyTheForwardHalfAndNotTheRobot) {
  const FisheyeModel cam = DownwardFisheye();
  const GroundLookup g(cam, {160, 120}, GroundLookupOptions{});
  ASSERT_GT(g.points().size(), 4000u);
  for (const GroundLookup::Point& p : g.points()) {
    EXPECT_GT(p.x, 0.6f - 1e-4f);  // ahead of the camera
    EXPECT_LE(std::hypot(p.x, p.y), 10.0f + 1e-4f);
    EXPECT_FALSE(p.x < 0.56f && std::abs(p.y) < 0.42f);  // not the body's footprint
  }
}

// Where each pixel of the camera sees the ground (NaN: sky or outside the
// lens' circle), computed once per camera.
cv::Mat GroundOfPixels(const FisheyeModel& cam) {
  cv::Mat g(cam.height, cam.width, CV_32FC2, cv::Scalar::all(std::nan("")));
  const Eigen::Vector3d c = cam.X_VC.translation();
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const auto ray = cam.Ray({u, v});
      if (!ray) continue;
      const Eigen::Vector3d r = cam.X_VC.linear() * *ray;
      if (r.z() > -1e-6) continue;
      const Eigen::Vector3d p = c - c.z() / r.z() * r;
      g.at<cv::Vec2f>(v, u) = {static_cast<float>(p.x()), static_cast<float>(p.y())};
    }
  return g;
}

// A fisheye image of flat ground: tread colour where `truth`'s trail is,
// grass elsewhere, per-pixel noise from a seeded stream; sky above.
cv::Mat PaintGround(const cv::Mat& ground, const TrailState& truth, std::uint64_t seed) {
  cv::Mat img(ground.size(), CV_8UC3, cv::Scalar(200, 170, 150));
  cv::RNG rng(seed);
  for (int v = 0; v < ground.rows; ++v)
    for (int u = 0; u < ground.cols; ++u) {
      const cv::Vec2f g = ground.at<cv::Vec2f>(v, u);
      if (std::isnan(g[0])) continue;
      const ArcCoordinates a = ToArc(truth, {g[0], g[1]});
      const bool tread = std::abs(a.lateral) <= 0.5 * truth.w && a.d > -2 && a.d < 20;
      const cv::Vec3d base = tread ? cv::Vec3d(95, 125, 150) : cv::Vec3d(55, 135, 70);
      cv::Vec3b& px = img.at<cv::Vec3b>(v, u);
      for (int ch = 0; ch < 3; ++ch) px[ch] = cv::saturate_cast<uchar>(base[ch] + rng.gaussian(14.0));
    }
  return img;
}

TEST(ArcTracker, RegionHistogramsClassifyEveryGroundPointAsItsArcCoordinatesSay) {
  // The histograms' fast classification against ToArc, point by point
  // counted, for straight and curving, offset and turned hypotheses.
  const FisheyeModel cam = DownwardFisheye();
  const GroundLookup g(cam, {160, 120}, GroundLookupOptions{});
  std::vector<std::uint8_t> labels(g.points().size());
  for (size_t i = 0; i < labels.size(); ++i) labels[i] = static_cast<std::uint8_t>(i % 7);
  for (const TrailState& x : {TrailState{1.2, 0.0, 0.0, 0.0}, TrailState{2.0, 0.3, -0.4, 0.3},
                              TrailState{0.9, -0.4, 0.7, -0.6}, TrailState{1.5, 5e-7, 0.2, 0.1},
                              TrailState{3.5, 0.25, 1.0, 0.5}}) {
    int left[7], trail[7], right[7];
    const std::array<int, 3> n = ArcHistograms(x, 0.5, 6.0, x.w, g.points(), labels.data(), 7, left, trail, right);
    std::array<int, 3> expected{0, 0, 0};
    int expected_trail[7] = {0, 0, 0, 0, 0, 0, 0};
    for (size_t i = 0; i < g.points().size(); ++i) {
      const ArcCoordinates a = ToArc(x, {g.points()[i].x, g.points()[i].y});
      if (a.d < 0.5 || a.d > 6.0 || std::abs(a.lateral) > 1.5 * x.w) continue;
      const int region = a.lateral > 0.5 * x.w ? 0 : a.lateral >= -0.5 * x.w ? 1 : 2;
      ++expected[static_cast<size_t>(region)];
      if (region == 1) ++expected_trail[labels[i]];
    }
    // Points within float rounding of a boundary may fall either side.
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(n[static_cast<size_t>(r)], expected[static_cast<size_t>(r)], 2) << x.kappa;
    for (int b = 0; b < 7; ++b) EXPECT_NEAR(trail[b], expected_trail[b], 2);
    EXPECT_GT(n[1], 100) << x.kappa;
  }
}

TEST(ArcTracker, TheBucketedClassificationCountsExactlyWhatTheFullOneDoes) {
  // The likelihood visits only the 0.5 m buckets a hypothesis' regions
  // reach: the same points, region by region and label by label, for
  // hypotheses all over the limits.
  const FisheyeModel cam = DownwardFisheye();
  const GroundLookup g(cam, {160, 120}, GroundLookupOptions{});
  const BucketedPoints buckets(g.points(), 0.5);
  std::vector<std::uint8_t> labels(g.points().size());
  for (size_t i = 0; i < labels.size(); ++i) labels[i] = static_cast<std::uint8_t>((i * 7919) % 10);
  common::Rng rng(5);
  const TrailStateLimits l;
  for (int k = 0; k < 300; ++k) {
    const TrailState x{rng.Uniform(l.w_min, l.w_max), rng.Uniform(-l.kappa_max, l.kappa_max),
                       rng.Uniform(-l.dx_max, l.dx_max), rng.Uniform(-l.theta_max, l.theta_max)};
    int full[30], fast[30] = {};
    const std::array<int, 3> n = ArcHistograms(x, 0.5, 6.0, x.w, g.points(), labels.data(), 10, full, full + 10, full + 20);
    const std::array<int, 3> m =
        buckets.Classify(x, 0.5, 6.0, x.w, [&](std::size_t i, int region) { ++fast[10 * region + labels[i]]; });
    ASSERT_EQ(n, m) << x.w << " " << x.kappa << " " << x.dx << " " << x.theta;
    for (int b = 0; b < 30; ++b) ASSERT_EQ(full[b], fast[b]);
  }
}

TEST(ArcTracker, TheAppearanceLikelihoodPeaksAtTheTrueStateAndIsFlatWithoutContrast) {
  const FisheyeModel cam = DownwardFisheye();
  const TrailState truth{1.4, 0.1, 0.25, 0.15};
  const cv::Mat ground = GroundOfPixels(cam);
  ArcTracker tracker(cam);
  tracker.Prepare(PaintGround(ground, truth, 3));
  const double at_truth = tracker.Likelihood(truth, Cue::kLab);
  EXPECT_GT(at_truth, 0.5);
  const std::vector<TrailState> off = {{0.8, 0.1, 0.25, 0.15}, {2.2, 0.1, 0.25, 0.15}, {1.4, -0.15, 0.25, 0.15},
                                       {1.4, 0.1, -0.35, 0.15}, {1.4, 0.1, 0.85, 0.15}, {1.4, 0.1, 0.25, -0.25},
                                       {1.4, 0.1, 0.25, 0.5}};
  for (const TrailState& x : off) EXPECT_LT(tracker.Likelihood(x, Cue::kLab), at_truth - 0.05) << x.w << " " << x.dx;
  // The same ground all one colour: no hypothesis stands out.
  TrailState none = truth;
  none.w = 0.0;  // no tread painted
  tracker.Prepare(PaintGround(ground, none, 4));
  double lo = 1, hi = 0;
  for (const TrailState& x : off) {
    const double l = tracker.Likelihood(x, Cue::kLab);
    lo = std::min(lo, l);
    hi = std::max(hi, l);
  }
  EXPECT_LT(hi - lo, 0.12);
  EXPECT_LT(hi, at_truth - 0.2);
}

TEST(ArcTracker, FollowsACurvingTrailWithOdometry) {
  // The robot drives 12 m along a trail curving at 0.12 1/m, weaving 0.3 m
  // about its centreline, 0.075 m a frame (Rasmussen et al. 2011's 0.75 m/s at 10 Hz);
  // odometry is the true motion. After 15 frames to converge the estimate
  // follows the state (measured: median errors dx 0.03 m, theta 0.03 rad,
  // w 0.03 m; dx at most 0.09 m).
  const FisheyeModel cam = DownwardFisheye();
  ArcTrackerOptions options;
  options.seed = 11;
  ArcTracker tracker(cam, options);
  const cv::Mat ground = GroundOfPixels(cam);
  const double kappa = 0.12, w = 1.3, step = 0.075;
  // The robot's pose in the trail's own frame: arc length s along the
  // centreline, lateral offset l(s), heading error from dl/ds.
  auto lateral = [](double s) { return 0.3 * std::sin(0.5 * s); };
  auto pose = [&](double s) {
    const double l = lateral(s), dl = 0.15 * std::cos(0.5 * s);
    const double h = kappa * s;  // centreline heading
    const Eigen::Vector2d c(std::sin(h) / kappa, (1 - std::cos(h)) / kappa);
    const Eigen::Vector2d n(-std::sin(h), std::cos(h));
    // The robot's heading: the centreline's plus the angle of its weave
    // (the offset curve's slope, scaled by the curve's radius factor).
    const double yaw = h + std::atan2(dl, 1 - kappa * l);
    return Eigen::Vector3d(c.x() + l * n.x(), c.y() + l * n.y(), yaw);
  };
  std::vector<double> dx_err, theta_err, w_err;
  Eigen::Vector3d last = pose(0);
  for (int f = 0; f * step <= 12.0; ++f) {
    const double s = f * step;
    const Eigen::Vector3d now = pose(s);
    const TrailState truth{w, kappa, -lateral(s), std::remainder(kappa * s - now.z(), 2 * std::numbers::pi)};
    // Odometry: the new pose in the last one's frame.
    const double cy = std::cos(last.z()), sy = std::sin(last.z());
    const Eigen::Vector2d d = now.head<2>() - last.head<2>();
    const PlanarMotion motion{cy * d.x() + sy * d.y(), -sy * d.x() + cy * d.y(), now.z() - last.z()};
    last = now;
    const ArcEstimate e = tracker.Update(PaintGround(ground, truth, 100 + static_cast<std::uint64_t>(f)), motion);
    if (f < 15) continue;
    EXPECT_TRUE(e.trail) << f;
    dx_err.push_back(std::abs(e.state.dx - truth.dx));
    theta_err.push_back(std::abs(e.state.theta - truth.theta));
    w_err.push_back(std::abs(e.state.w - truth.w));
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  ASSERT_GT(dx_err.size(), 100u);
  EXPECT_LT(median(dx_err), 0.12);
  EXPECT_LT(median(theta_err), 0.08);
  EXPECT_LT(median(w_err), 0.2);
  EXPECT_LT(*std::max_element(dx_err.begin(), dx_err.end()), 0.5);
}

TEST(ArcTracker, OverlapIsOneForTheSameRegionAndFallsAsItMoves) {
  const GroundLookup g(DownwardFisheye(), {160, 120}, GroundLookupOptions{});
  const TrailState x{1.2, 0.1, 0.1, 0.05};
  EXPECT_DOUBLE_EQ(RegionOverlap(g, x, x, 0.5, 6.0), 1.0);
  TrailState half = x;
  half.dx += 0.6;  // half a width aside: about a third shared, squared over the areas
  const double o = RegionOverlap(g, x, half, 0.5, 6.0);
  EXPECT_GT(o, 0.1);
  EXPECT_LT(o, 0.5);
  TrailState apart = x;
  apart.dx += 1.5;
  EXPECT_EQ(RegionOverlap(g, x, apart, 0.5, 6.0), 0.0);
}

TEST(ArcTracker, ThePlannerSteersTowardsTheCentrelineAndStopsWithoutATrail) {
  PlannerOptions p;
  ArcEstimate e;
  e.trail = true;
  e.likelihood = 0.9;
  e.state = {1.2, 0.0, 0.5, 0.0};  // centreline 0.5 m to the left, parallel
  const Command left = PlanAlongArc(e, p, 0.15);
  EXPECT_DOUBLE_EQ(left.v_mps, p.speed_mps);
  EXPECT_GT(left.omega_radps, 0.05);
  e.state = {1.2, -0.2, 0.0, 0.0};  // on the centreline of a right turn
  EXPECT_LT(PlanAlongArc(e, p, 0.15).omega_radps, -0.05);
  e.state = {1.2, 0.0, 0.0, 0.0};
  EXPECT_NEAR(PlanAlongArc(e, p, 0.15).omega_radps, 0.0, 1e-12);
  e.likelihood = 0.3;  // less sure: slower
  const Command unsure = PlanAlongArc(e, p, 0.15);
  EXPECT_LT(unsure.v_mps, p.speed_mps);
  EXPECT_GT(unsure.v_mps, p.min_speed_fraction * p.speed_mps - 1e-12);
  e.trail = false;
  const Command stop = PlanAlongArc(e, p, 0.15);
  EXPECT_EQ(stop.v_mps, 0.0);
  EXPECT_EQ(stop.omega_radps, 0.0);
}

TEST(ArcTracker, ThePlannerStopsForAnObstacleInTheTrailAndPassesOneAtItsEdge) {
  PlannerOptions p;
  ArcEstimate e;
  e.trail = true;
  e.likelihood = 0.9;
  e.state = {1.2, 0.0, 0.0, 0.0};
  const Command free = PlanAlongArc(e, p, 0.15);
  EXPECT_GT(free.v_mps, 0.0);
  // A rock on the centreline 1 m ahead of a 1.2 m tread: no room either side.
  const Command stop = PlanAlongArc(e, p, 0.15, {{1.0, 0.0}});
  EXPECT_EQ(stop.v_mps, 0.0);
  EXPECT_EQ(stop.omega_radps, 0.0);
  // The same rock 3 m ahead: slow down, keep looking.
  const Command slow = PlanAlongArc(e, p, 0.15, {{3.0, 0.0}});
  EXPECT_GT(slow.v_mps, 0.0);
  EXPECT_LT(slow.v_mps, free.v_mps);
  // On a 2 m tread, a stump at its left edge 2 m ahead: the aim moves right.
  e.state = {2.0, 0.0, 0.0, 0.0};
  const Command pass = PlanAlongArc(e, p, 0.15, {{2.0, 0.45}});
  EXPECT_GT(pass.v_mps, 0.0);
  EXPECT_LT(pass.omega_radps, -0.01);
  // An obstacle in the robot's own path 1 m ahead stops it even where the
  // estimate puts it beside the tread (a region slid beside a rock).
  e.state = {0.6, 0.0, 0.8, 0.0};  // a narrow region 0.8 m to the left
  const Command swept = PlanAlongArc(e, p, 0.15, {{1.0, 0.05}});
  EXPECT_EQ(swept.v_mps, 0.0);
  e.state = {2.0, 0.0, 0.0, 0.0};
  // Obstacles beside the trail or behind the robot change nothing.
  const Command beside = PlanAlongArc(e, p, 0.15, {{2.0, 1.8}, {-1.0, 0.0}});
  EXPECT_DOUBLE_EQ(beside.v_mps, PlanAlongArc(e, p, 0.15).v_mps);
  EXPECT_DOUBLE_EQ(beside.omega_radps, PlanAlongArc(e, p, 0.15).omega_radps);
}

TEST(ArcTracker, LidarObstaclesInARegionLowerItsLikelihood) {
  const FisheyeModel cam = DownwardFisheye();
  const TrailState truth{1.4, 0.0, 0.0, 0.0};
  const cv::Mat ground = GroundOfPixels(cam);
  ArcTrackerOptions o;
  o.lidar_weight = 2.0;
  ArcTracker tracker(cam, o);
  tracker.Prepare(PaintGround(ground, truth, 5));
  const double clear = tracker.Likelihood(truth, Cue::kLab);
  // A rock's face on the tread 1.5 m ahead (hits every 3 cm across 0.4 m).
  std::vector<Eigen::Vector2d> rock;
  for (double y = -0.2; y <= 0.2; y += 0.03) rock.emplace_back(1.5, y);
  tracker.SetObstacles(rock);
  const double blocked = tracker.Likelihood(truth, Cue::kLab);
  EXPECT_LT(blocked, clear - 0.05);
  // A hypothesis half a metre to the right has part of the rock on its tread
  // and loses less; one 1.2 m to the right has it beside the tread and loses
  // nothing.
  auto loss = [&](const TrailState& x) {
    tracker.SetObstacles({});
    const double free = tracker.Likelihood(x, Cue::kLab);
    tracker.SetObstacles(rock);
    const double hit = tracker.Likelihood(x, Cue::kLab);
    EXPECT_GT(free, 0.0) << "a likelihood clamped at zero shows no loss";
    return free - hit;
  };
  const double through = clear - blocked;
  EXPECT_GT(loss({1.4, 0.0, -0.5, 0.0}), 0.0);
  EXPECT_LT(loss({1.4, 0.0, -0.5, 0.0}), through);
  EXPECT_DOUBLE_EQ(loss({1.4, 0.0, -1.2, 0.0}), 0.0);
  // Nobody loses from the rock's hits in the grass two metres to the left.
  tracker.SetObstacles({{1.5, 2.0}, {2.5, 2.1}});
  EXPECT_DOUBLE_EQ(tracker.Likelihood(truth, Cue::kLab), clear);
  tracker.SetObstacles({});
  EXPECT_DOUBLE_EQ(tracker.Likelihood(truth, Cue::kLab), clear);
}

TEST(ArcTracker, BadOptionsNameTheirKey) {
  ArcTrackerOptions o;
  o.d_min = 7;
  try {
    o.Validate();
    ADD_FAILURE() << "d_min above d_max was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("d_min = "), std::string::npos) << e.what();
  }
  o = {};
  o.limits.kappa_max = 0.6;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace trail::tracker
