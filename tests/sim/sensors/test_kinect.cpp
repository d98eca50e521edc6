#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numbers>
#include <string>

#include "trail/sensors/kinect.hpp"
#include "trail/scenario/load.hpp"
#include "trail/tracker/kinect_tracker.hpp"
#include "../helpers.hpp"

namespace trail::sensors {
using namespace trail::specs;
using namespace trail::render;
using namespace trail::scenario;

namespace {

namespace fs = std::filesystem;

worlds::WorldSpec Flat() { return testing::FlatBareSpec(); }

LightSpec Night() {
  LightSpec l;
  l.sun_intensity = 0;
  l.sky_intensity = 0.02;
  return l;
}


// A Kinect looking straight ahead at 1 m, the exact depth kept.
KinectSpec Level() {
  KinectSpec k;
  k.position_m = {0.0, 0.0, 1.0};
  k.yaw_deg = 0;
  k.pitch_deg = 0;
  k.width = 640;  // the device's own resolution
  k.height = 480;
  k.effects.full_well_electrons = 0;
  return k;
}

KinectSpec Exact(KinectSpec k) {
  k.noise_a_m = k.noise_b_per_m = k.noise_angle_m = 0;
  k.disparity_step_px = 0;
  return k;
}

class KinectWall : public ::testing::Test {
 protected:
  void SetUp() override {
    // A directory of each test's own: ctest runs these tests in parallel
    // processes (one rewriting a mesh another reads would break it).
    dir_ = fs::path(::testing::TempDir()) /
           ("trailbed_kinect_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
    testing::WriteBoxObj(dir_ / "wall.obj", 0.2, 6.0, 4.0);
    testing::WriteBoxObj(dir_ / "pole.obj", 0.1, 0.1, 4.0);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // A world with a wall whose face is `distance` ahead of the lens at s = 10.
  worlds::World WallAt(double distance, bool pole = false) const {
    worlds::WorldSpec spec = Flat();
    spec.props.push_back({(dir_ / "wall.obj").string(), 10.0 + distance + 0.1, 0.0, 0.0, 1.0});
    if (pole) spec.props.push_back({(dir_ / "pole.obj").string(), 10.0 + 0.5 * distance, 0.0, 0.0, 1.0});
    return worlds::World::Generate(spec);
  }
  fs::path dir_;
};

TEST_F(KinectWall, APlaneAtAKnownDistanceReadsTrue) {
  for (double d : {1.0, 2.0, 3.0}) {
    const worlds::World world = WallAt(d);
    Renderer renderer(world, Night());
    Kinect kinect(Exact(Level()), 1);
    const KinectFrame f = kinect.Capture(renderer, testing::VehicleOnTrail(world, 10.0));
    // The wall fills the middle of the view (the ground the lower rows).
    double sum = 0;
    int n = 0;
    for (int y = 100; y < 240; ++y)
      for (int x = 100; x < 540; ++x) {
        const float z = f.depth.at<float>(y, x);
        ASSERT_GT(z, 0) << "no depth at " << x << "," << y << " (" << d << " m)";
        sum += z - d;
        ++n;
      }
    EXPECT_LE(std::abs(sum / n), 0.002) << "wall at " << d << " m";
    EXPECT_GT(f.valid_fraction, 0.97);  // night, one Kinect: only its projector's shadows
  }
}

TEST_F(KinectWall, DepthNoiseFollowsTheModelAtOneTwoAndThreeMetres) {
  for (double d : {1.0, 2.0, 3.0}) {
    const worlds::World world = WallAt(d);
    Renderer renderer(world, Night());
    KinectSpec spec = Level();
    spec.disparity_step_px = 0;  // the noise alone
    Kinect kinect(spec, 4);
    const Intrinsics k = spec.intrinsics();
    double sum = 0, sum2 = 0;
    long n = 0;
    for (int frame = 0; frame < 3; ++frame) {
      const KinectFrame f = kinect.Capture(renderer, testing::VehicleOnTrail(world, 10.0));
      for (int y = 100; y < 240; y += 2)
        for (int x = 100; x < 540; x += 2) {
          const float z = f.depth.at<float>(y, x), zt = f.truth_depth.at<float>(y, x);
          if (z <= 0) continue;
          // The model's sigma for this pixel: the ray meets the wall at the
          // angle between it and the optical axis.
          const double a = (x - k.cx) / k.fx, b = (y - k.cy) / k.fy;
          const double theta = std::acos(1.0 / std::sqrt(1 + a * a + b * b));
          const double sigma = spec.noise_a_m + spec.noise_b_per_m * (zt - spec.noise_z0_m) * (zt - spec.noise_z0_m) +
                               spec.noise_angle_m / std::sqrt(zt) * theta * theta /
                                   ((std::numbers::pi / 2 - theta) * (std::numbers::pi / 2 - theta));
          const double r = (z - zt) / sigma;
          sum += r;
          sum2 += r * r;
          ++n;
        }
    }
    ASSERT_GT(n, 10000);
    const double mean = sum / static_cast<double>(n), sd = std::sqrt(sum2 / static_cast<double>(n) - mean * mean);
    EXPECT_NEAR(sd, 1.0, 0.1) << "normalised noise at " << d << " m";
    EXPECT_NEAR(mean, 0.0, 0.05) << d << " m";
  }
}

TEST_F(KinectWall, DisparityIsQuantisedSoStepsGrowWithTheSquareOfRange) {
  const worlds::World world = WallAt(3.0);
  Renderer renderer(world, Night());
  KinectSpec spec = Exact(Level());
  spec.disparity_step_px = 0.125;
  Kinect kinect(spec, 1);
  const KinectFrame f = kinect.Capture(renderer, testing::VehicleOnTrail(world, 10.0));
  const double fb = spec.intrinsics().fx * spec.baseline_m;
  for (int y = 100; y < 240; y += 7)
    for (int x = 100; x < 540; x += 7) {
      const double z = f.depth.at<float>(y, x);
      const double steps = fb / z / spec.disparity_step_px;
      EXPECT_NEAR(steps, std::round(steps), 1e-3) << "not a disparity step";
      EXPECT_LE(std::abs(z - 3.0), 0.5 * 9.0 * spec.disparity_step_px / fb + 1e-3);
    }
}

TEST_F(KinectWall, TheProjectorsShadowFallsLeftOfANearObject) {
  const double d = 3.0;
  const worlds::World world = WallAt(d, true);  // a pole half way
  Renderer renderer(world, Night());
  const KinectSpec spec = Exact(Level());
  Kinect kinect(spec, 1);
  const KinectFrame f = kinect.Capture(renderer, testing::VehicleOnTrail(world, 10.0));
  const int y = 150;
  // The pole's columns in the exact depth.
  int left = -1, right = -1;
  for (int x = 0; x < spec.width; ++x)
    if (f.truth_depth.at<float>(y, x) < 0.5 * d + 0.2) {
      if (left < 0) left = x;
      right = x;
    }
  ASSERT_GT(left, 0);
  // Shadow width on the wall: f b (1 / z_pole - 1 / z_wall).
  const double fb = spec.intrinsics().fx * spec.baseline_m;
  const double width = fb * (1.0 / (0.5 * d - 0.05) - 1.0 / d);
  int shadow = 0;
  for (int x = left - 1; x >= 0 && f.depth.at<float>(y, x) == 0; --x) ++shadow;
  EXPECT_NEAR(shadow, width, 2.0);
  EXPECT_GT(f.depth.at<float>(y, right + 2), 0);  // none on the right
}

TEST(Kinect, SunlightWashesOutTheDepth) {
  const worlds::World world = worlds::World::Generate(Flat());
  KinectSpec spec = KinectLeft();
  spec.effects.full_well_electrons = 0;
  struct Sky {
    double sun, sky;
  };
  // Clear noon to night through overcast shade and twilight.
  const std::vector<Sky> skies = {{1.0, 0.45}, {0.4, 0.4}, {0.1, 0.3}, {0.0, 0.25}, {0.0, 0.1}, {0.0, 0.02}};
  std::vector<double> valid;
  for (const Sky& sky : skies) {
    LightSpec light;
    light.sun_intensity = sky.sun;
    light.sky_intensity = sky.sky;
    light.sun_elevation_deg = 50;
    Renderer renderer(world, light);
    Kinect kinect(spec, 2);
    valid.push_back(kinect.Capture(renderer, testing::VehicleOnTrail(world, 10.0)).valid_fraction);
  }
  EXPECT_LT(valid.front(), 0.05) << "full sun";
  EXPECT_GT(valid.back(), 0.95) << "night";
  for (size_t i = 1; i < valid.size(); ++i) EXPECT_GE(valid[i], valid[i - 1]) << "step " << i;
  EXPECT_GT(valid[3], 0.2);  // shade under a clear sky: partial
  EXPECT_LT(valid[3], 0.8);
}

TEST(Kinect, TheOtherKinectsPatternAddsDropoutsWhereTheyOverlap) {
  const worlds::World world = worlds::World::Generate(Flat());
  Renderer renderer(world, Night());
  KinectSpec left = Exact(KinectLeft()), right = Exact(KinectRight());
  left.yaw_deg = 15;  // overlapping by 27 degrees
  right.yaw_deg = -15;
  left.width = right.width = 640;
  left.height = right.height = 480;
  left.effects.full_well_electrons = right.effects.full_well_electrons = 0;
  Kinect a(left, 1), b(right, 2);
  const KinectFrame alone = a.Capture(renderer, testing::VehicleOnTrail(world, 10.0));
  Kinect a2(left, 1);
  const KinectFrame paired = a2.Capture(renderer, testing::VehicleOnTrail(world, 10.0), &b);
  // The right part of the left Kinect's view is where the right one's pattern lands.
  auto dropped = [](const KinectFrame& f, int x0, int x1) {
    int lost = 0, all = 0;
    for (int y = 0; y < f.depth.rows; ++y)
      for (int x = x0; x < x1; ++x) {
        if (f.truth_depth.at<float>(y, x) <= 0.5f || f.truth_depth.at<float>(y, x) > 4.5f) continue;
        ++all;
        lost += f.depth.at<float>(y, x) == 0;
      }
    return all > 0 ? static_cast<double>(lost) / all : 0.0;
  };
  EXPECT_NEAR(dropped(paired, 560, 640) - dropped(alone, 560, 640), left.interference_dropout, 0.04);
  EXPECT_NEAR(dropped(paired, 0, 80), dropped(alone, 0, 80), 0.01);  // the far left: its own pattern only
}

TEST(Kinect, SameSeedSameDepth) {
  const worlds::World world = worlds::World::Generate(Flat());
  Renderer renderer(world, Night());
  Kinect a(KinectLeft(), 3), b(KinectLeft(), 3), c(KinectLeft(), 4);
  const KinectFrame fa = a.Capture(renderer, testing::VehicleOnTrail(world, 10.0)), fb = b.Capture(renderer, testing::VehicleOnTrail(world, 10.0)),
                    fc = c.Capture(renderer, testing::VehicleOnTrail(world, 10.0));
  EXPECT_EQ(cv::norm(fa.depth, fb.depth, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(fa.depth, fc.depth, cv::NORM_L1), 0.0);
}

TEST(Kinect, BadSpecsAreNamed) {
  KinectSpec s = KinectLeft();
  s.max_range_m = 50;
  try {
    s.Validate();
    FAIL();
  } catch (const common::ValidationError& e) {
    EXPECT_EQ(e.key(), "max_range_m") << e.what();
    EXPECT_EQ(e.rule(), "must be in (0, 20]") << e.what();
  }
}

// The Kinect tracker on the bed's own Kinect pair, on the default field
// trail (a tread between grass and tufts): frames after the colour cameras'
// exposure has settled, the tracker calibrated from the files the bed writes.
class KinectTrackerOnRenderedFrames : public ::testing::Test {
 protected:
  static constexpr double kS = 20.0;
  std::vector<tracker::KinectImage> Frames(const LightSpec& light, tracker::KinectTracker** tracker_out = nullptr,
                                           const std::function<void(worlds::WorldSpec&)>& edit = {}) {
    const Scenario sc = DefaultScenario();
    worlds::WorldSpec spec = sc.world;
    spec.trail.length_m = 40;
    if (edit) edit(spec);
    world_ = std::make_unique<worlds::World>(worlds::World::Generate(spec));
    Renderer renderer(*world_, light);
    Kinect left(KinectLeft(), 1), right(KinectRight(), 2);
    const Eigen::Isometry3d X_WV = testing::VehicleOnTrail(*world_, kS);
    renderer.SetRobotPose(X_WV);
    renderer.SetHeadlightPose(X_WV);
    std::vector<KinectFrame> pair;
    for (int n = 0; n < 20; ++n) pair = Kinect::CaptureTogether(renderer, X_WV, {&left, &right}, {&right, &left});
    const fs::path dir = fs::path(::testing::TempDir());
    std::vector<tracker::PinholeCamera> cameras;
    for (const Kinect* k : {&left, &right}) {
      const std::string file = (dir / ("trailbed_test_" + k->spec().name + ".yaml")).string();
      CalibrationOf(k->spec()).Save(file);
      cameras.push_back(tracker::PinholeCamera::Load(file));
      fs::remove(file);
    }
    tracker_ = std::make_unique<tracker::KinectTracker>(cameras);
    if (tracker_out) *tracker_out = tracker_.get();
    return {{pair[0].bgr, pair[0].depth}, {pair[1].bgr, pair[1].depth}};
  }
  // The true state at kS as the bed computes it (the robot on the centreline).
  tracker::TrailState Truth() const {
    const worlds::Trail& t = world_->trail();
    return {t.WidthAt(kS), WrapAngle(t.HeadingAt(kS + 0.5) - t.HeadingAt(kS - 0.5)), 0.0, 0.0};
  }
  static double WrapAngle(double a) { return std::remainder(a, 2 * std::numbers::pi); }
  // Shifted by 0.5 m, turned by 0.3 rad, halved and widened 1.8 times.
  static std::vector<tracker::TrailState> OffTheTruth(const tracker::TrailState& truth) {
    std::vector<tracker::TrailState> off;
    for (double d : {-0.5, 0.5}) off.push_back({truth.w, truth.kappa, truth.dx + d, truth.theta});
    for (double d : {-0.3, 0.3}) off.push_back({truth.w, truth.kappa, truth.dx, truth.theta + d});
    for (double f : {0.5, 1.8}) off.push_back({truth.w * f, truth.kappa, truth.dx, truth.theta});
    return off;
  }
  std::unique_ptr<worlds::World> world_;
  std::unique_ptr<tracker::KinectTracker> tracker_;
};

// Night as the bed's night scenarios have it: the Preetham sky an hour
// after midnight's eve (starlight), with or without the robot's headlights.
LightSpec TrueNight(bool headlights) {
  LightSpec l;
  l.sky_model = specs::SkyModel::kPreetham;
  l.solar_time_h = 23;
  l.headlights = headlights;
  return l;
}

LightSpec Dusk() {
  LightSpec l;
  l.sun_elevation_deg = 2;
  l.sun_intensity = 0.12;
  l.sky_intensity = 0.08;
  return l;
}

TEST_F(KinectTrackerOnRenderedFrames, TheWeightsMoveToStructureAtNightAndToAppearanceInSun) {
  // From darkest to brightest: starlight with no light of the robot's own,
  // starlight with its headlights, dusk, the default sun. Measured (valid
  // depth, well-exposed colour -> structure weight): 0.80, 0.00 -> 1;
  // 0.80, 0.27 -> 0.88; 0.70, 1.00 -> 0.41; 0.03, 1.00 -> 0.
  std::vector<double> structure;
  for (const LightSpec& light : {TrueNight(false), TrueNight(true), Dusk(), DefaultScenario().light}) {
    tracker::KinectTracker* t = nullptr;
    const std::vector<tracker::KinectImage> frames = Frames(light, &t);
    t->Prepare(frames);
    structure.push_back(t->weights().structure);
  }
  EXPECT_GT(structure[0], 0.9);  // dark: depth everywhere, the colour black
  EXPECT_LT(structure[3], 0.1);  // sun: the depth washed out
  for (size_t i = 1; i < structure.size(); ++i) EXPECT_LE(structure[i], structure[i - 1]) << i;
}

TEST_F(KinectTrackerOnRenderedFrames, AtNightTheStructuralCuesPeakAtTheTruth) {
  // Starlight and headlights: the tufts and grass beside the tread are
  // rougher and higher than it. Measured at the truth: height 0.024 m of
  // MAD more beside than on the tread, normal 0.075; the cameras see 99 %,
  // 84 % and 97 % of the left, trail and right regions.
  tracker::KinectTracker* t = nullptr;
  const std::vector<tracker::KinectImage> frames = Frames(TrueNight(true), &t);
  t->Prepare(frames);
  const tracker::TrailState truth = Truth();
  const tracker::KinectCues at = t->Cues(truth);
  EXPECT_GT(at.height, 0.01);
  EXPECT_GT(at.normal, 0.03);
  EXPECT_GE(t->Likelihood(truth), t->options().confidence_threshold);
  for (const tracker::TrailState& x : OffTheTruth(truth)) {
    const tracker::KinectCues c = t->Cues(x);
    EXPECT_LT(c.height, at.height) << x.dx << " " << x.theta << " " << x.w;
    EXPECT_LT(c.normal, at.normal) << x.dx << " " << x.theta << " " << x.w;
    EXPECT_LT(t->Likelihood(x), t->Likelihood(truth)) << x.dx << " " << x.theta << " " << x.w;
  }
}

TEST_F(KinectTrackerOnRenderedFrames, StructureCarriesNothingWhereTheGroundIsBareAndSmooth) {
  // No vegetation, no roughness, no trough: the tread differs from the
  // ground beside it in colour only. Height and normal contrasts stay near
  // zero for every hypothesis (the Kinect's own depth noise is all there is).
  tracker::KinectTracker* t = nullptr;
  const std::vector<tracker::KinectImage> frames = Frames(TrueNight(true), &t, [](worlds::WorldSpec& w) {
    w.trail.trough_depth_m = 0;
    w.terrain.roughness_amplitude_m = 0;
    w.vegetation.enabled = false;
  });
  t->Prepare(frames);
  const tracker::TrailState truth = Truth();
  std::vector<tracker::TrailState> all{truth};
  for (double d : {-0.5, 0.5}) all.push_back({truth.w, truth.kappa, truth.dx + d, truth.theta});
  for (double f : {0.5, 1.8}) all.push_back({truth.w * f, truth.kappa, truth.dx, truth.theta});
  for (const tracker::TrailState& x : all) {
    const tracker::KinectCues c = t->Cues(x);
    EXPECT_LT(std::abs(c.height), 0.003) << x.dx << " " << x.w;
    EXPECT_LT(std::abs(c.normal), 0.01) << x.dx << " " << x.w;
  }
}

TEST_F(KinectTrackerOnRenderedFrames, NormalsPeakOnASmoothTreadBetweenEqualHeightRoughBorders) {
  // The Kinect paper's favourable case for its normal cue: no trough, no
  // vegetation, no terrain roughness; beside the tread tussocky ground
  // (trail.border_roughness_m 0.1 m), as high as the tread on average.
  // Starlight and headlights. The terrain grid (0.25 m) carries bumps of
  // half a metre, not the centimetre clumps of the synthetic test, so the
  // contrast is small: measured 0.0042 at the truth, 0.0023 at most off it
  // (0.0157 against 0.0087 with 0.2 m bumps); tall grass gives 0.075.
  tracker::KinectTracker* t = nullptr;
  const std::vector<tracker::KinectImage> frames = Frames(TrueNight(true), &t, [](worlds::WorldSpec& w) {
    w.trail.trough_depth_m = 0;
    w.trail.border_roughness_m = 0.1;
    w.terrain.roughness_amplitude_m = 0;
    w.vegetation.enabled = false;
  });
  t->Prepare(frames);
  const tracker::TrailState truth = Truth();
  const tracker::KinectCues at = t->Cues(truth);
  EXPECT_GT(at.normal, 0.003);
  for (const tracker::TrailState& x : OffTheTruth(truth)) {
    const tracker::KinectCues c = t->Cues(x);
    EXPECT_LT(c.normal, at.normal) << x.dx << " " << x.theta << " " << x.w;
  }
}

TEST_F(KinectTrackerOnRenderedFrames, InSunTheColourMapFromTheGroundPlanePeaksAtTheTruth) {
  tracker::KinectTracker* t = nullptr;
  const std::vector<tracker::KinectImage> frames = Frames(DefaultScenario().light, &t);
  t->Prepare(frames);
  const tracker::TrailState truth = Truth();
  const double at = t->Likelihood(truth);
  EXPECT_GE(at, t->options().confidence_threshold);
  for (double d : {-0.5, 0.5})
    EXPECT_LT(t->Likelihood({truth.w, truth.kappa, truth.dx + d, truth.theta}), at) << "dx " << d;
  for (double d : {-0.3, 0.3})
    EXPECT_LT(t->Likelihood({truth.w, truth.kappa, truth.dx, truth.theta + d}), at) << "theta " << d;
  for (double f : {0.5, 1.8}) EXPECT_LT(t->Likelihood({truth.w * f, truth.kappa, truth.dx, truth.theta}), at) << "w x" << f;
}

}  // namespace
}  // namespace trail::sensors
