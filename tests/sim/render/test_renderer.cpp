#include <dlfcn.h>
#include <gtest/gtest.h>
#include <pthread.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <fstream>
#include <numbers>
#include <optional>
#include <atomic>
#include <chrono>
#include <thread>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "trail/loop/realism.hpp"
#include "trail/sensors/camera.hpp"
#include "trail/render/renderer.hpp"
#include "trail/report/world_map.hpp"
#include "trail/scenario/load.hpp"
#include "trail/tracker/pinhole_camera.hpp"
#include "../helpers.hpp"

namespace trail::render {
namespace detail {
int DestroyOnceReleased(pthread_mutex_t* mutex);  // mesa_fence_guard.cpp
}
using namespace trail::specs;
using namespace trail::sensors;
using namespace trail::scenario;

namespace {

// The tracker's calibrated model, filled from the sim's camera spec as the
// calibration file is; its projection code is the tracker's own.
tracker::PinholeCamera Calibration(const CameraSpec& spec) { return CalibrationOf(spec); }

// The default scenario with the camera's own 640x480 (the scenario runs its
// loop at 320x240); pixel counts below are for 640x480.
Scenario RendererScenario() {
  Scenario sc = DefaultScenario();
  sc.camera.width = 640;
  sc.camera.height = 480;
  return sc;
}

// An OpenCV camera's axes (x right, y down, z forward) looking along the
// unit `forward` (not straight up or down), its x axis level.
Eigen::Matrix3d Facing(const Eigen::Vector3d& forward) {
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Matrix3d R;
  R.col(0) = right;
  R.col(1) = forward.cross(right);
  R.col(2) = forward;
  return R;
}

Eigen::Isometry3d PoseOnTrail(const worlds::World& world, double s) {
  Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
  X_WV.translation() = world.GroundAt(world.trail().PointAt(s));
  X_WV.linear() = Eigen::AngleAxisd(world.trail().HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X_WV;
}

TEST(Renderer, CoreProfileContext) {
  const Scenario sc = RendererScenario();
  worlds::WorldSpec spec = sc.world;
  spec.trail.length_m = 40;
  const worlds::World world = worlds::World::Generate(spec);
  Renderer renderer(world, sc.light);
  const std::string version = renderer.GlVersion();
  ASSERT_FALSE(version.empty());
  EXPECT_GE(std::stod(version.substr(0, 3)), 3.3) << version;
  EXPECT_NE(version.find("Core"), std::string::npos) << version;
}

// The guard against llvmpipe's fence use-after-free (mesa_fence_guard.cpp):
// the program's pthread_mutex_destroy is the guard's, for every library, and
// it destroys a mutex only once its holder has let go of it.
TEST(MesaFenceGuard, InterposesAndWaitsForTheHolder) {
  Dl_info info;
  const void* bound = dlsym(RTLD_DEFAULT, "pthread_mutex_destroy");
  ASSERT_NE(bound, nullptr);
  ASSERT_NE(dladdr(bound, &info), 0);
  EXPECT_EQ(std::string(info.dli_fname).find("libc.so"), std::string::npos)
      << "pthread_mutex_destroy is glibc's (" << info.dli_fname << "): the guard is not in effect";
  // A holder that writes after the destroyer has started, then unlocks.
  pthread_mutex_t* mutex = new pthread_mutex_t;
  pthread_mutex_init(mutex, nullptr);
  std::atomic<bool> held{false};
  std::atomic<int> last_write{0};
  std::thread holder([&] {
    pthread_mutex_lock(mutex);
    held = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    last_write = 1;
    pthread_mutex_unlock(mutex);
  });
  while (!held) std::this_thread::yield();
  EXPECT_EQ(detail::DestroyOnceReleased(mutex), 0);
  // Destroyed only after the holder's last write and unlock.
  EXPECT_EQ(last_write.load(), 1);
  holder.join();
  delete mutex;
}

// A run's report draws its map from the renderer's trail field instead of
// computing one again: the map must be the same, pixel for pixel.
TEST(Renderer, HoldsTheTrailFieldTheMapShadesBy) {
  const Scenario sc = RendererScenario();
  worlds::WorldSpec spec = sc.world;
  spec.trail.length_m = 80;
  const worlds::World world = worlds::World::Generate(spec);
  const Renderer renderer(world, sc.light);
  ASSERT_EQ(renderer.trail_field_radius_m(), report::kMapFieldRadius);
  const report::MapFields fields{renderer.trail_field(), renderer.arc_length()};
  for (int side : {4096, 300}) {
    const cv::Mat own = report::DrawWorldMap(world, side);
    const cv::Mat held = report::DrawWorldMap(world, side, &fields);
    ASSERT_EQ(own.size(), held.size());
    EXPECT_EQ(cv::norm(own, held, cv::NORM_INF), 0.0) << "max side " << side;
  }
  // A field of another world is refused, not read out of range.
  worlds::WorldSpec other = spec;
  other.trail.length_m = 40;
  const worlds::World small = worlds::World::Generate(other);
  EXPECT_THROW(report::DrawWorldMap(small, 300, &fields), std::invalid_argument);
}

TEST(Renderer, TrailMaskAgreesWithProjectedGroundTruth) {
  // Bare ground: the tall grass beside the tread would hide its edges (the
  // mask is where the tread is seen; that is tested below).
  Scenario sc = RendererScenario();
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

TEST(Renderer, LeavesOnTheTreadsEdgesChangeItsColourNotItsMask) {
  // A forest floor all under leaves, reaching 0.4 m onto the tread: the
  // mask is the tread's to the pixel, and the tread's pixels near its edges
  // are nearer the floor's colour than without the spill.
  Scenario sc = RendererScenario();
  sc.world.sections = {{worlds::SectionType::kForest, sc.world.trail.length_m, std::nullopt, std::nullopt}};
  sc.world.vegetation.enabled = false;
  sc.world.obstacle_scatter.per_km = 0;
  sc.world.vegetation.forest.leaf_litter_fraction = 1;
  auto render = [&](double reach) {
    sc.world.vegetation.forest.tread_litter_m = reach;
    const worlds::World world = worlds::World::Generate(sc.world);
    Renderer renderer(world, sc.light);
    return renderer.Render(PoseOnTrail(world, 30) * CameraMount(sc.camera), IntrinsicsOf(sc.camera), 0.05, 400);
  };
  const RenderedView clean = render(0), spilled = render(0.4);
  ASSERT_GT(cv::countNonZero(clean.trail_mask), 10000);
  EXPECT_EQ(cv::countNonZero(clean.trail_mask != spilled.trail_mask), 0);
  // The tread's rim in the lower half (within 6 px of its edge) and the
  // floor beside it.
  cv::Mat inner, rim, floor;
  cv::erode(clean.trail_mask, inner, cv::Mat(), cv::Point(-1, -1), 6);
  rim = clean.trail_mask - inner;
  cv::dilate(clean.trail_mask, floor, cv::Mat(), cv::Point(-1, -1), 12);
  floor -= clean.trail_mask;
  const cv::Rect lower(0, 240, 640, 240);
  const cv::Scalar ground = cv::mean(clean.bgr(lower), floor(lower));
  auto distance = [&](const RenderedView& v) {
    const cv::Scalar m = cv::mean(v.bgr(lower), rim(lower));
    return std::hypot(m[0] - ground[0], m[1] - ground[1], m[2] - ground[2]);
  };
  EXPECT_LT(distance(spilled), 0.8 * distance(clean));
  // Deeper on the tread it changes less (the albedo is per terrain vertex,
  // 0.25 m apart, so a little of the rim's reaches in).
  cv::Mat centre;
  cv::erode(clean.trail_mask, centre, cv::Mat(), cv::Point(-1, -1), 40);
  ASSERT_GT(cv::countNonZero(centre(lower)), 500);
  auto change = [&](const cv::Mat& where) {
    const cv::Scalar a = cv::mean(clean.bgr(lower), where(lower)), b = cv::mean(spilled.bgr(lower), where(lower));
    return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  };
  EXPECT_LT(change(centre), 0.5 * change(rim));
}

TEST(Renderer, ImageLooksLikeSunlitGroundAndSky) {
  const Scenario sc = RendererScenario();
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

TEST(Renderer, TheSkyIsThePreethamModelAndItsCloudsInEveryDirection) {
  // The sky is computed once into a cube map and looked up per pixel: what
  // a camera sees must be the model (SkySeen: the sky, the glow around the
  // sun, the clouds) wherever it looks, so every face is oriented right, a
  // clear sky and a cloudy one alike.
  for (double cover : {0.0, 0.5}) {
    SCOPED_TRACE(cover);
    Scenario sc = RendererScenario();
    sc.world.trail.length_m = 40;
    testing::FlattenAndClear(sc.world);
    sc.light.sky_model = specs::SkyModel::kPreetham;
    sc.light.sun_azimuth_deg = 30;
    sc.light.sun_elevation_deg = 35;
    sc.light.cloud_cover = cover;
    const worlds::World world = worlds::World::Generate(sc.world);
    Renderer renderer(world, sc.light);
    const SkyLight sky = ResolveLight(sc.light, sc.world.seed);
    const Intrinsics k = IntrinsicsOf(sc.camera);
    const Eigen::Vector3d eye = PoseOnTrail(world, 20).translation() + Eigen::Vector3d(0, 0, 1.5);
    // Four views 30 degrees up around the compass and one straight up: each
    // of the five upper faces seen.
    std::vector<Eigen::Matrix3d> views;
    for (double az : {0.0, 90.0, 180.0, 270.0}) {
      const double a = az * std::numbers::pi / 180, e = 30 * std::numbers::pi / 180;
      views.push_back(Facing(Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e))));
    }
    Eigen::Matrix3d up;
    up.col(0) = -Eigen::Vector3d::UnitY();
    up.col(1) = Eigen::Vector3d::UnitX();
    up.col(2) = Eigen::Vector3d::UnitZ();
    views.push_back(up);
    auto ray = [&k](const Eigen::Matrix3d& R, int u, int v) -> Eigen::Vector3d {
      return (R * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0)).normalized();
    };
    // An exposure that keeps the brightest direction seen below full scale.
    double brightest = 0;
    for (const auto& R : views)
      for (int v = 0; v < k.height; v += 40)
        for (int u = 0; u < k.width; u += 40) brightest = std::max(brightest, SkySeen(sky, ray(R, u, v)).rgb.maxCoeff());
    const double exposure = 0.8 / brightest;
    auto encode = [](double x) {
      x = std::clamp(x, 0.0, 1.0);
      return 255.0 * (x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055);
    };
    double cloud_seen = 0, clear_seen = 0;
    for (size_t i = 0; i < views.size(); ++i) {
      Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
      X_WC.linear() = views[i];
      X_WC.translation() = eye;
      const RenderedView view = renderer.Render(X_WC, k, 0.05, 400, exposure, true);
      std::vector<double> error;
      for (int v = 4; v < k.height; v += 20)
        for (int u = 4; u < k.width; u += 20) {
          const Eigen::Vector3d d = ray(views[i], u, v);
          // Sky only, away from the sun's disc (drawn per pixel).
          if (view.depth.at<float>(v, u) != 0 || d.dot(sky.sun_dir) > std::cos(5 * std::numbers::pi / 180)) continue;
          const SkySample want = SkySeen(sky, d);
          (want.transmittance < 0.5 ? cloud_seen : clear_seen) += 1;
          const cv::Vec3b got = view.bgr.at<cv::Vec3b>(v, u);
          double worst = 0;
          for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(got[2 - c] - encode(want.rgb[c] * exposure)));
          error.push_back(worst);
        }
      ASSERT_GT(error.size(), 300u) << "view " << i;
      std::sort(error.begin(), error.end());
      // The cube map's texels are 0.47 degrees: a cloud's edge between two
      // of them is interpolated (a face turned wrong would miss most
      // pixels by tens of counts), the clear sky only rounded.
      const double p90 = error[error.size() * 90 / 100];
      EXPECT_LE(cover == 0 ? error.back() : p90, 2.5)
          << "view " << i << ": the rendered sky departs from the model by " << p90 << " (90 %), " << error.back() << " counts";
    }
    // The cloudy sky shows both clouds and gaps.
    if (cover > 0) {
      EXPECT_GT(cloud_seen, 0.2 * (cloud_seen + clear_seen));
      EXPECT_GT(clear_seen, 0.2 * (cloud_seen + clear_seen));
    }
  }
}

TEST(Renderer, TheSunsDiscIsHalfADegreeWhereTheSunIs) {
  // The disc is a step in the sky's shader: a narrow camera aimed at
  // the sun must see it, centred and of the sun's angular size (0.51
  // degrees in radius), and no sky pixel as bright.
  Scenario sc = RendererScenario();
  sc.world.trail.length_m = 40;
  testing::FlattenAndClear(sc.world);
  sc.light.sun_azimuth_deg = 120;
  sc.light.sun_elevation_deg = 30;
  const worlds::World world = worlds::World::Generate(sc.world);
  Renderer renderer(world, sc.light);
  const SkyLight sky = ResolveLight(sc.light);
  Intrinsics k;
  k.width = 320;
  k.height = 240;
  k.fx = k.fy = 3000;  // 0.02 degrees a pixel
  k.cx = 159.5;
  k.cy = 119.5;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = Facing(sky.sun_dir.normalized());
  X_WC.translation() = PoseOnTrail(world, 20).translation() + Eigen::Vector3d(0, 0, 1.5);
  // The sky around the sun at half scale: the disc (4x the sun over it) clips.
  const double exposure = 0.5 / (SkyRadiance(sky, sky.sun_dir) + 0.25 * sky.sun_rgb).maxCoeff();
  const RenderedView view = renderer.Render(X_WC, k, 0.05, 400, exposure, false);
  cv::Mat grey;
  cv::cvtColor(view.bgr, grey, cv::COLOR_BGR2GRAY);
  cv::Mat disc = grey >= 250;
  const double area = cv::countNonZero(disc);
  const double radius_px = std::tan(std::acos(0.99996)) * k.fx;
  EXPECT_NEAR(area, std::numbers::pi * radius_px * radius_px, 0.08 * std::numbers::pi * radius_px * radius_px);
  const cv::Moments mo = cv::moments(disc, true);
  ASSERT_GT(mo.m00, 0);
  EXPECT_NEAR(mo.m10 / mo.m00, k.cx, 1.0);
  EXPECT_NEAR(mo.m01 / mo.m00, k.cy, 1.0);
  // Beyond the disc only sky, well below it.
  double outside = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u)
      if (std::hypot(u - k.cx, v - k.cy) > radius_px + 2) outside = std::max<double>(outside, grey.at<std::uint8_t>(v, u));
  EXPECT_LT(outside, 220);
}

TEST(Renderer, ACloudInFrontOfTheSunHidesItsDisc) {
  // Under broken cloud the disc shows through a gap and not through a
  // cloud: of the worlds 1-40, the first whose clouds cover the sun and the
  // first whose clouds leave it clear (SkySeen says which), each seen by a
  // narrow camera aimed at the sun.
  Scenario sc = RendererScenario();
  sc.world.trail.length_m = 40;
  testing::FlattenAndClear(sc.world);
  sc.light.sky_model = specs::SkyModel::kPreetham;
  sc.light.sun_azimuth_deg = 120;
  sc.light.sun_elevation_deg = 40;
  sc.light.cloud_cover = 0.5;
  std::optional<std::uint64_t> covered, clear;
  for (std::uint64_t seed = 1; seed <= 40 && !(covered && clear); ++seed) {
    const SkyLight sky = ResolveLight(sc.light, seed);
    const double t = SkySeen(sky, sky.sun_dir).transmittance;
    if (t < 0.01 && !covered) covered = seed;
    if (t > 0.99 && !clear) clear = seed;
  }
  ASSERT_TRUE(covered && clear);
  Intrinsics k;
  k.width = k.height = 160;
  k.fx = k.fy = 3000;
  k.cx = k.cy = 79.5;
  for (std::uint64_t seed : {*covered, *clear}) {
    sc.world.seed = seed;
    const worlds::World world = worlds::World::Generate(sc.world);
    Renderer renderer(world, sc.light);
    const SkyLight sky = ResolveLight(sc.light, seed);
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    X_WC.linear() = Facing(sky.sun_dir.normalized());
    X_WC.translation() = PoseOnTrail(world, 20).translation() + Eigen::Vector3d(0, 0, 1.5);
    // The sky there at half scale: the disc (4x the sun over it) clips.
    const double exposure = 0.5 / SkySeen(sky, sky.sun_dir).rgb.maxCoeff();
    const RenderedView view = renderer.Render(X_WC, k, 0.05, 400, exposure, false);
    cv::Mat grey;
    cv::cvtColor(view.bgr, grey, cv::COLOR_BGR2GRAY);
    const int clipped = cv::countNonZero(grey >= 250);
    if (seed == *covered)
      EXPECT_EQ(clipped, 0) << "world " << seed;
    else
      EXPECT_GT(clipped, 40) << "world " << seed;
  }
}

TEST(Renderer, NoCracksBetweenLevelsOfDetail) {
  // Sky showing through the ground (a crack between tiles of different
  // detail) would be a bright blue pixel well below the horizon (below the
  // part of the view the sky is drawn over, a crack keeps the previous
  // view's pixel: EveryPixelIsDrawnWhereverTheViewLooks).
  const Scenario sc = RendererScenario();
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

// The sky is drawn only where it can show (above the steepest ray that
// could miss the ground): no pixel may keep what the previous view left in
// the framebuffer, wherever the camera looks, in a hilly world and at its
// trail's ends (near the terrain's edge).
TEST(Renderer, EveryPixelIsDrawnWhereverTheViewLooks) {
  Scenario sc = RendererScenario();
  sc.world.terrain.undulation_amplitude_m = 4.0;
  sc.world.terrain.undulation_wavelength_m = 60;
  const worlds::World world = worlds::World::Generate(sc.world);
  Renderer renderer(world, sc.light);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  auto view = [&](double s, double pitch_deg, double turn_deg) {
    CameraSpec cam = sc.camera;
    cam.pitch_deg = pitch_deg;
    const Eigen::Isometry3d turn(Eigen::AngleAxisd(turn_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
    return PoseOnTrail(world, s) * turn * CameraMount(cam);
  };
  const double end = world.trail().length() - 0.5;
  for (const double s : {0.5, 40.0, 95.0, 150.0, end})
    for (const double turn : {0.0, 180.0})
      for (const double pitch : {89.0, 45.0, 18.0, 5.0, 0.0, -10.0, -60.0}) {
        // Once after a view of the sky, once after one of the ground.
        renderer.Render(view(s, -80, 0), k, sc.camera.near_m, sc.camera.far_m);
        const RenderedView after_sky = renderer.Render(view(s, pitch, turn), k, sc.camera.near_m, sc.camera.far_m);
        renderer.Render(view(s, 89, 0), k, sc.camera.near_m, sc.camera.far_m);
        const RenderedView after_ground = renderer.Render(view(s, pitch, turn), k, sc.camera.near_m, sc.camera.far_m);
        ASSERT_EQ(cv::norm(after_sky.bgr, after_ground.bgr, cv::NORM_INF), 0.0)
            << "s " << s << " pitch " << pitch << " turn " << turn;
      }
}

TEST(Renderer, SameViewSameImage) {
  const Scenario sc = RendererScenario();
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

TEST(Renderer, ViewsDrawnTogetherAreTheViewsDrawnAlone) {
  // Eighteen views, more than one batch holds (each needs a framebuffer of
  // its own), of two sizes, at several poses and exposures, some with depth:
  // each as Render gives it alone, bit for bit.
  const Scenario sc = RendererScenario();
  worlds::WorldSpec spec = sc.world;
  spec.trail.length_m = 120;
  const worlds::World world = worlds::World::Generate(spec);
  Renderer renderer(world, sc.light);
  renderer.SetRobotPose(PoseOnTrail(world, 30));
  std::vector<ViewRequest> views;
  for (int i = 0; i < 18; ++i) {
    CameraSpec cam = sc.camera;
    cam.width = i % 3 == 0 ? 200 : 160;
    cam.height = cam.width * 3 / 4;
    ViewRequest v;
    v.k = IntrinsicsOf(cam);
    Eigen::Isometry3d X_WV = PoseOnTrail(world, 25.0 + 2.5 * i);
    X_WV.linear() = X_WV.linear() * Eigen::AngleAxisd(0.35 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    v.X_WC = X_WV * CameraMount(cam);
    v.exposure = 0.8 + 0.1 * i;
    v.with_depth = i % 2 == 1;
    views.push_back(v);
  }
  std::vector<RenderedView> alone;
  for (const ViewRequest& v : views) alone.push_back(renderer.Render(v.X_WC, v.k, v.near_m, v.far_m, v.exposure, v.with_depth));
  const std::vector<RenderedView> together = renderer.Render(views);
  ASSERT_EQ(together.size(), views.size());
  for (size_t i = 0; i < views.size(); ++i) {
    SCOPED_TRACE("view " + std::to_string(i));
    ASSERT_EQ(together[i].bgr.size(), alone[i].bgr.size());
    EXPECT_EQ(cv::norm(together[i].bgr, alone[i].bgr, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(together[i].trail_mask, alone[i].trail_mask, cv::NORM_INF), 0.0);
    ASSERT_EQ(together[i].depth.empty(), !views[i].with_depth);
    if (views[i].with_depth) {
      EXPECT_EQ(cv::norm(together[i].depth, alone[i].depth, cv::NORM_INF), 0.0);
      EXPECT_EQ(cv::norm(together[i].sun_ir, alone[i].sun_ir, cv::NORM_INF), 0.0);
    }
  }
  // Different views do differ (the comparison above could tell them apart).
  EXPECT_GT(cv::norm(together[1].bgr, together[4].bgr, cv::NORM_L1), 0.0);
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
}  // namespace trail::render

namespace trail::render {
using namespace trail::specs;
using namespace trail::sensors;
using namespace trail::scenario;
namespace {

TEST(Renderer, VegetationHidesTheTreadInTheMaskAndTheDeckIsTread) {
  Scenario sc = RendererScenario();
  sc.world.trail.length_m = 200;
  sc.world.sections = {{worlds::SectionType::kField, 60, std::nullopt, std::nullopt}, {worlds::SectionType::kPark, 140, std::nullopt, std::nullopt}};
  sc.world.obstacle_scatter.per_km = 0;
  const worlds::World with = worlds::World::Generate(sc.world);
  sc.world.vegetation.enabled = false;
  const worlds::World bare = worlds::World::Generate(sc.world);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const Eigen::Isometry3d X_VC = CameraMount(sc.camera);
  Renderer r_with(with, sc.light), r_bare(bare, sc.light);
  // In the field, tall grass leans over the border: the tread seen shrinks,
  // and never grows.
  const Eigen::Isometry3d X_WC = PoseOnTrail(with, 20) * X_VC;
  const RenderedView a = r_with.Render(X_WC, k, sc.camera.near_m, sc.camera.far_m);
  const RenderedView b = r_bare.Render(PoseOnTrail(bare, 20) * X_VC, k, sc.camera.near_m, sc.camera.far_m);
  EXPECT_GT(r_with.stats().mesh_triangles_drawn, 1000);
  const int seen_with = cv::countNonZero(a.trail_mask), seen_bare = cv::countNonZero(b.trail_mask);
  EXPECT_LT(seen_with, seen_bare);
  EXPECT_GT(seen_with, seen_bare / 2);
  cv::Mat grown;
  cv::bitwise_and(a.trail_mask, ~b.trail_mask, grown);
  EXPECT_LT(cv::countNonZero(grown), 50);
  // On the bridge the planks are tread: the mask covers the deck ahead.
  ASSERT_TRUE(with.bridge().has_value());
  const double s = with.bridge()->s_begin + 5;
  Eigen::Isometry3d X_WV = PoseOnTrail(with, s);
  X_WV.translation().z() = with.bridge()->DeckHeightAt(s);
  const RenderedView deck = r_with.Render(X_WV * X_VC, k, sc.camera.near_m, sc.camera.far_m);
  const cv::Mat bottom = deck.trail_mask(cv::Rect(k.width / 4, k.height - 40, k.width / 2, 30));
  EXPECT_GT(cv::countNonZero(bottom), 0.95 * static_cast<double>(bottom.total()));
}

// The seasons as the camera sees them, the same mixed wood in each: the
// crowns (the upper half's surfaces, conifers and trunks among them) redder
// than summer's in winter (dry beech leaves) and spring (bare twigs); the
// ground beside the tread (the lower quarter off the trail) greener in
// summer than winter's straw and spring's dormant olive, and spring's
// darker than the straw.
TEST(Renderer, TheSeasonsColourTheCrownsAndTheGrass) {
  Scenario sc = RendererScenario();
  sc.camera.pitch_deg = 2;
  sc.world.trail.length_m = 120;
  sc.world.sections = {{worlds::SectionType::kMixed, 120, std::nullopt, std::nullopt}};
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const Eigen::Isometry3d X_VC = CameraMount(sc.camera);
  std::map<worlds::Season, double> crown_red_over_green, ground_green_over_red, ground_level;
  for (const worlds::Season season : {worlds::Season::kSummer, worlds::Season::kWinter, worlds::Season::kSpring}) {
    SCOPED_TRACE(std::string(worlds::Name(season)));
    sc.world.season = season;
    const worlds::World world = worlds::World::Generate(sc.world);
    Renderer r(world, sc.light);
    cv::Scalar crowns(0, 0, 0), ground(0, 0, 0);
    double n_crowns = 0, n_ground = 0;
    for (int i = 0; i < 4; ++i) {
      const RenderedView v =
          r.Render(PoseOnTrail(world, 20.0 + 25.0 * i) * X_VC, k, sc.camera.near_m, sc.camera.far_m, 1.6, true);
      for (int y = 0; y < k.height; ++y)
        for (int x = 0; x < k.width; ++x) {
          const cv::Vec3b c = v.bgr.at<cv::Vec3b>(y, x);
          if (y < k.height / 2 && v.depth.at<float>(y, x) > 0) {
            crowns += cv::Scalar(c[0], c[1], c[2]);
            ++n_crowns;
          } else if (y > 3 * k.height / 4 && !v.trail_mask.at<std::uint8_t>(y, x)) {
            ground += cv::Scalar(c[0], c[1], c[2]);
            ++n_ground;
          }
        }
    }
    ASSERT_GT(n_crowns, 1000);
    ASSERT_GT(n_ground, 1000);
    // B, G, R.
    crown_red_over_green[season] = crowns[2] / crowns[1];
    ground_green_over_red[season] = ground[1] / ground[2];
    ground_level[season] = (ground[0] + ground[1] + ground[2]) / n_ground;
  }
  using worlds::Season;
  EXPECT_GT(crown_red_over_green[Season::kWinter], 1.1 * crown_red_over_green[Season::kSummer]);
  EXPECT_GT(crown_red_over_green[Season::kSpring], 1.1 * crown_red_over_green[Season::kSummer]);
  EXPECT_GT(ground_green_over_red[Season::kSummer], 1.1 * ground_green_over_red[Season::kWinter]);
  EXPECT_GT(ground_green_over_red[Season::kSummer], 1.1 * ground_green_over_red[Season::kSpring]);
  EXPECT_LT(ground_level[Season::kSpring], 0.9 * ground_level[Season::kWinter]);
}

// Open crowns (world.appearance.crown_openness) show what lies behind
// their gaps: more sky and farther surfaces the more open, never nearer
// ones (a gap removes a crown's surface, adds nothing), and the trail seen
// only grows.
TEST(Renderer, OpenCrownsShowTheSkyThroughTheirGaps) {
  Scenario sc = RendererScenario();
  sc.camera.pitch_deg = 2;
  sc.world.trail.length_m = 120;
  sc.world.sections = {{worlds::SectionType::kMixed, 120, std::nullopt, std::nullopt}};
  sc.world.season = worlds::Season::kWinter;
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const Eigen::Isometry3d X_VC = CameraMount(sc.camera);
  std::vector<long> sky, farther, nearer, mask_lost;
  std::vector<RenderedView> solid;
  for (const double openness : {0.0, 0.5, 0.8}) {
    sc.world.appearance.crown_openness = openness;
    const worlds::World world = worlds::World::Generate(sc.world);
    Renderer r(world, sc.light);
    long n_sky = 0, n_farther = 0, n_nearer = 0, n_lost = 0;
    for (int i = 0; i < 4; ++i) {
      const RenderedView v = r.Render(PoseOnTrail(world, 20.0 + 25.0 * i) * X_VC, k, sc.camera.near_m, sc.camera.far_m, 1.6,
                                      /*with_depth=*/true);
      n_sky += cv::countNonZero(v.depth(cv::Rect(0, 0, k.width, k.height / 2)) <= 0);
      if (openness == 0) {
        solid.push_back(v);
        continue;
      }
      const RenderedView& s0 = solid[static_cast<size_t>(i)];
      for (int y = 0; y < k.height; ++y)
        for (int x = 0; x < k.width; ++x) {
          const float d0 = s0.depth.at<float>(y, x), d = v.depth.at<float>(y, x);
          const bool sky0 = d0 <= 0, sky1 = d <= 0;
          if (sky0 && !sky1) ++n_nearer;  // something where the solid crowns showed sky
          else if (!sky0 && !sky1 && d < d0 - 0.02f * d0) ++n_nearer;
          else if (!sky0 && (sky1 || d > d0 + 0.02f * d0)) ++n_farther;
          if (s0.trail_mask.at<std::uint8_t>(y, x) && !v.trail_mask.at<std::uint8_t>(y, x)) ++n_lost;
        }
    }
    sky.push_back(n_sky);
    farther.push_back(n_farther);
    nearer.push_back(n_nearer);
    mask_lost.push_back(n_lost);
  }
  std::printf("sky in the upper half at openness 0 / 0.5 / 0.8: %ld / %ld / %ld px; farther %ld / %ld, nearer %ld / %ld\n",
              sky[0], sky[1], sky[2], farther[1], farther[2], nearer[1], nearer[2]);
  EXPECT_GT(sky[1], sky[0] + 2000) << sky[0] << " " << sky[1];
  EXPECT_GT(sky[2], sky[1] + 2000) << sky[1] << " " << sky[2];
  EXPECT_GT(farther[2], farther[1]);
  // The only nearer pixels are the rasteriser's edges between surfaces.
  EXPECT_LT(nearer[1], farther[1] / 50) << nearer[1] << " of " << farther[1];
  EXPECT_LT(nearer[2], farther[2] / 50) << nearer[2] << " of " << farther[2];
  EXPECT_EQ(mask_lost[1], 0);
  EXPECT_EQ(mask_lost[2], 0);
}

// Beyond 25 m a cell's crowns merge into one far canopy. In spring a mixed
// wood's beeches and birches are bare and its spruces green: the crowns of
// each kind merge apart, so a far pixel of the wood is green where spruces
// stand and a bare crown's colour where broadleaf trees do, as the trees'
// own meshes are nearer. Each far pixel of a crown (depth 30-90 m, the
// picture's upper half) is put back into the world and given the kind of
// the tree whose trunk is nearest it across the ground.
TEST(Renderer, AFarCanopyKeepsItsCrownsKindsApart) {
  Scenario sc = RendererScenario();
  sc.camera.pitch_deg = 2;
  sc.world.trail.length_m = 160;
  sc.world.sections = {{worlds::SectionType::kMixed, 160, std::nullopt, std::nullopt}};
  sc.world.season = worlds::Season::kSpring;
  sc.world.vegetation.mixed.conifer_fraction = 0.4;
  const worlds::World world = worlds::World::Generate(sc.world);
  Renderer r(world, sc.light);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const Eigen::Isometry3d X_VC = CameraMount(sc.camera);
  std::vector<std::pair<Eigen::Vector2d, bool>> trunks;  // position, conifer
  for (const worlds::Instance& in : world.instances()) {
    const std::string& name = world.asset_names()[in.asset];
    if (name.rfind("spruce", 0) == 0 || name.rfind("beech", 0) == 0 || name == "birch")
      trunks.emplace_back(in.position.head<2>().cast<double>(), name.rfind("spruce", 0) == 0);
  }
  long green[2] = {0, 0}, counted[2] = {0, 0};  // [0]: nearest a broadleaf tree, [1]: a conifer
  for (int i = 0; i < 4; ++i) {
    const Eigen::Isometry3d X_WC = PoseOnTrail(world, 15.0 + 30.0 * i) * X_VC;
    const RenderedView v = r.Render(X_WC, k, sc.camera.near_m, sc.camera.far_m, 1.6, true);
    for (int y = 0; y < k.height / 2; y += 2)
      for (int x = 0; x < k.width; x += 2) {
        const float z = v.depth.at<float>(y, x);
        if (z < 30 || z > 90) continue;
        const Eigen::Vector3d p = X_WC * Eigen::Vector3d((x - k.cx) / k.fx * z, (y - k.cy) / k.fy * z, z);
        double best = 1e9;
        bool conifer = false;
        for (const auto& [t, c] : trunks) {
          const double d = (t - p.head<2>()).squaredNorm();
          if (d < best) best = d, conifer = c;
        }
        if (best > 16.0) continue;  // not in a crown
        const cv::Vec3b c = v.bgr.at<cv::Vec3b>(y, x);
        ++counted[conifer];
        if (c[1] > c[2] + 4) ++green[conifer];  // G above R: foliage, not twigs and bark
      }
  }
  ASSERT_GT(counted[0], 2000);
  ASSERT_GT(counted[1], 500);
  const double broadleaf_green = static_cast<double>(green[0]) / static_cast<double>(counted[0]);
  const double conifer_green = static_cast<double>(green[1]) / static_cast<double>(counted[1]);
  std::printf("far crown pixels green: %.3f of %ld nearest a broadleaf tree, %.3f of %ld nearest a conifer\n",
              broadleaf_green, counted[0], conifer_green, counted[1]);
  EXPECT_LT(broadleaf_green, 0.15);
  EXPECT_GT(conifer_green, 2.0 * broadleaf_green);
}

// Bare crowns drawn as twig masses (world.appearance.bare_twigs): against
// the same open spring crowns as holed shells, the picture's upper half (a
// mixed wood's crowns and bushes, a level camera) holds more deep shade
// and more fine structure, and the sky still shows through; winter's open
// crowns darken as well; summer's crowns and winter's solid ones (their
// leaves kept) do not change by a pixel.
TEST(Renderer, BareTwigsDarkenAndRoughenBareCrownsAndNothingElse) {
  Scenario sc = RendererScenario();
  sc.camera.pitch_deg = 2;
  sc.world.trail.length_m = 120;
  sc.world.sections = {{worlds::SectionType::kMixed, 120, std::nullopt, std::nullopt}};
  sc.world.appearance.crown_openness = 0.6;
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const Eigen::Isometry3d X_VC = CameraMount(sc.camera);
  const cv::Rect upper(0, 0, k.width, k.height / 2);
  struct Upper {
    long solid = 0, dark = 0, sky = 0;
    double fine = 0;  // mean |Laplacian| of the luma over the solid pixels
  };
  auto measure = [&](worlds::Season season, bool twigs, std::vector<cv::Mat>* frames) {
    sc.world.season = season;
    sc.world.appearance.bare_twigs = twigs;
    const worlds::World world = worlds::World::Generate(sc.world);
    Renderer r(world, sc.light);
    Upper u;
    for (int i = 0; i < 4; ++i) {
      const RenderedView v = r.Render(PoseOnTrail(world, 20.0 + 25.0 * i) * X_VC, k, sc.camera.near_m, sc.camera.far_m,
                                      1.6, /*with_depth=*/true);
      if (frames) frames->push_back(v.bgr.clone());
      cv::Mat grey, lap;
      cv::cvtColor(v.bgr(upper), grey, cv::COLOR_BGR2GRAY);
      cv::Laplacian(grey, lap, CV_32F);
      const cv::Mat depth = v.depth(upper);
      for (int y = 1; y + 1 < upper.height; ++y)
        for (int x = 1; x + 1 < upper.width; ++x) {
          if (depth.at<float>(y, x) <= 0) {
            ++u.sky;
            continue;
          }
          ++u.solid;
          u.dark += grey.at<std::uint8_t>(y, x) < 40;
          u.fine += std::abs(lap.at<float>(y, x));
        }
    }
    u.fine /= static_cast<double>(std::max(u.solid, 1L));
    return u;
  };
  const Upper shells = measure(worlds::Season::kSpring, false, nullptr);
  const Upper twigs = measure(worlds::Season::kSpring, true, nullptr);
  std::printf("spring crowns, shells / twigs: dark %.3f / %.3f of the solid upper half, fine %.2f / %.2f, sky %ld / %ld px\n",
              static_cast<double>(shells.dark) / static_cast<double>(shells.solid),
              static_cast<double>(twigs.dark) / static_cast<double>(twigs.solid), shells.fine, twigs.fine, shells.sky,
              twigs.sky);
  EXPECT_GT(static_cast<double>(twigs.dark) / static_cast<double>(twigs.solid),
            5.0 * static_cast<double>(shells.dark) / static_cast<double>(shells.solid));
  EXPECT_GT(twigs.fine, 1.4 * shells.fine);
  EXPECT_GT(twigs.sky, shells.sky / 2);
  // Winter's open crowns are bare too; summer's keep their leaves, and so
  // do winter's solid ones: there the key changes no pixel.
  const Upper winter_shells = measure(worlds::Season::kWinter, false, nullptr);
  const Upper winter_twigs = measure(worlds::Season::kWinter, true, nullptr);
  std::printf("winter's open crowns, shells / twigs: dark %.3f / %.3f\n",
              static_cast<double>(winter_shells.dark) / static_cast<double>(winter_shells.solid),
              static_cast<double>(winter_twigs.dark) / static_cast<double>(winter_twigs.solid));
  EXPECT_GT(static_cast<double>(winter_twigs.dark) / static_cast<double>(winter_twigs.solid),
            3.0 * static_cast<double>(winter_shells.dark) / static_cast<double>(winter_shells.solid));
  auto pixels_changed = [&](worlds::Season season, double openness) {
    sc.world.appearance.crown_openness = openness;
    std::vector<cv::Mat> on, off;
    measure(season, true, &on);
    measure(season, false, &off);
    long changed = 0;
    for (size_t i = 0; i < on.size(); ++i) {
      cv::Mat diff;
      cv::absdiff(on[i], off[i], diff);
      changed += cv::countNonZero(diff.reshape(1));
    }
    return changed;
  };
  EXPECT_EQ(pixels_changed(worlds::Season::kSummer, 0.6), 0);
  EXPECT_EQ(pixels_changed(worlds::Season::kWinter, 0.0), 0);
}

TEST(Renderer, MeshBatchesAndFineTilesAreFreedBehindTheCamera) {
  Scenario sc = RendererScenario();
  sc.world.trail.length_m = 1300;
  sc.world.trail.curvature_max_per_m = 0.005;  // nearly straight: the far end lies > 700 m away
  sc.world.trail.sharp_turns_per_km = 0;
  sc.world.sections = {{worlds::SectionType::kField, 1300, std::nullopt, std::nullopt}};
  sc.world.terrain.margin_m = 10;
  const worlds::World world = worlds::World::Generate(sc.world);
  ASSERT_GT((world.trail().PointAt(1250) - world.trail().PointAt(5)).norm(), 700);
  Renderer renderer(world, sc.light);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  auto visit = [&](double s) {
    renderer.Render(PoseOnTrail(world, s) * CameraMount(sc.camera), k, sc.camera.near_m, sc.camera.far_m);
    return renderer.stats();
  };
  const RenderStats first = visit(5);
  const RenderStats there = visit(1250);
  const RenderStats back = visit(5);
  EXPECT_GT(first.mesh_batches_resident, 0);
  EXPECT_GT(first.fine_tiles_resident, 0);
  EXPECT_GT(there.fine_tiles_resident, 0);
  // Back at the start, what was built at the far end has been freed: the
  // same fine tiles and batches as on the first visit, not both sets.
  EXPECT_EQ(back.fine_tiles_resident, first.fine_tiles_resident);
  EXPECT_EQ(back.mesh_batches_resident, first.mesh_batches_resident);
  EXPECT_EQ(back.resident_bytes, first.resident_bytes);
}

TEST(Renderer, AUsersPropIsDrawn) {
  const std::filesystem::path dir = std::filesystem::path(TRAIL_BINARY_DIR) / "test_out" / "trailbed_prop_render";
  std::filesystem::create_directories(dir);
  // A 1 m red box, as a user's OBJ with its own material.
  std::ofstream(dir / "box.mtl") << "newmtl red\nKd 0.6 0.05 0.05\n";
  std::ofstream(dir / "box.obj") << "mtllib box.mtl\nusemtl red\n"
                                    "v -0.5 -0.5 0\nv 0.5 -0.5 0\nv 0.5 0.5 0\nv -0.5 0.5 0\n"
                                    "v -0.5 -0.5 1\nv 0.5 -0.5 1\nv 0.5 0.5 1\nv -0.5 0.5 1\n"
                                    "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
                                    "f 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
  Scenario sc = RendererScenario();
  sc.world.trail.length_m = 60;
  sc.world.vegetation.enabled = false;
  sc.world.props = {worlds::PropSpec{(dir / "box.obj").string(), 14.0, 0.0, 0.0, 1.0, 0.5, 1.0}};
  const worlds::World world = worlds::World::Generate(sc.world);
  ASSERT_EQ(world.instances().back().asset, worlds::BuiltinAssets().size());
  Renderer renderer(world, sc.light);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const RenderedView view =
      renderer.Render(PoseOnTrail(world, 8) * CameraMount(sc.camera), k, sc.camera.near_m, sc.camera.far_m);
  // Red pixels in the middle of the image, where the box stands on the trail.
  int red = 0;
  for (int y = 0; y < k.height; ++y)
    for (int x = k.width / 3; x < 2 * k.width / 3; ++x) {
      const cv::Vec3b c = view.bgr.at<cv::Vec3b>(y, x);
      red += c[2] > 2 * c[1] + 20 && c[2] > 2 * c[0] + 20;
    }
  EXPECT_GT(red, 1000);
  // And it stands in the way: a solid for the physics.
  EXPECT_TRUE(world.IsOccupied(world.trail().PointAt(14).x(), world.trail().PointAt(14).y(),
                               world.instances().back().position.z() + 0.2, world.instances().back().position.z() + 0.4));
  std::filesystem::remove_all(dir);
}

// The grain on a mesh is band-limited noise at the mip level its footprint
// picks, so neighbouring pixels of a smooth surface correlate. A 1 m red
// sphere (smooth normals) 4 m ahead under an overcast sky: what is left of
// its image once its shading is blurred away must correlate with itself one
// pixel over, as a bilinear lookup at about a texel a pixel does (measured
// 0.74 across, 0.83 down). The grain was once mapped along a plane chosen
// per vertex; across a triangle whose vertices chose differently it
// interpolated unrelated coordinates, and near bushes and crowns came out
// in fine stripes (0.29 and 0.31 here).
TEST(Renderer, AMeshsGrainIsSmoothFromPixelToPixel) {
  const std::filesystem::path dir = std::filesystem::path(TRAIL_BINARY_DIR) / "test_out" / "trailbed_grain_render";
  std::filesystem::create_directories(dir);
  testing::WriteMarkerObj(dir / "sphere.obj", 1.0, 1.0);
  Scenario sc = RendererScenario();
  sc.world.trail.length_m = 60;
  sc.world.vegetation.enabled = false;
  sc.world.props = {worlds::PropSpec{(dir / "sphere.obj").string(), 12.0, 0.0, 0.0, 1.0, 0.0, 1.0}};
  sc.light.sun_intensity = 0;
  const worlds::World world = worlds::World::Generate(sc.world);
  Renderer renderer(world, sc.light);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const RenderedView view =
      renderer.Render(PoseOnTrail(world, 8) * CameraMount(sc.camera), k, sc.camera.near_m, sc.camera.far_m);
  std::filesystem::remove_all(dir);
  cv::Mat mask(k.height, k.width, CV_8U, cv::Scalar(0));
  for (int y = 0; y < k.height; ++y)
    for (int x = 0; x < k.width; ++x) {
      const cv::Vec3b c = view.bgr.at<cv::Vec3b>(y, x);
      mask.at<uchar>(y, x) = c[2] > 2 * c[1] + 10 && c[2] > 2 * c[0] + 10 ? 255 : 0;
    }
  // Away from the outline, which the blur would smear in.
  cv::erode(mask, mask, cv::Mat(), cv::Point(-1, -1), 6);
  ASSERT_GT(cv::countNonZero(mask), 20000);
  cv::Mat red, smooth;
  cv::extractChannel(view.bgr, red, 2);
  red.convertTo(red, CV_32F);
  cv::GaussianBlur(red, smooth, cv::Size(0, 0), 2.5);
  const cv::Mat residual = red - smooth;
  double same = 0, across = 0, down = 0;
  for (int y = 0; y + 1 < k.height; ++y)
    for (int x = 0; x + 1 < k.width; ++x) {
      if (!mask.at<uchar>(y, x) || !mask.at<uchar>(y, x + 1) || !mask.at<uchar>(y + 1, x)) continue;
      const float r = residual.at<float>(y, x);
      same += r * r;
      across += r * residual.at<float>(y, x + 1);
      down += r * residual.at<float>(y + 1, x);
    }
  ASSERT_GT(same, 0.0) << "the sphere shows no grain";
  EXPECT_GT(across / same, 0.5);
  EXPECT_GT(down / same, 0.5);
}

// How textured the near tread is (TextureShares: the fine and the middle
// part, % of its mean grey level), or nothing where too little is seen.
struct TreadTexture {
  double fine = 0, middle = 0;
};
std::optional<TreadTexture> TreadTextureOf(const cv::Mat& bgr, const cv::Mat& trail) {
  const std::array<double, 2> t = loop::TextureShares(bgr, trail);
  if (!std::isfinite(t[0])) return std::nullopt;
  return TreadTexture{t[0], t[1]};
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

// The near tread is as textured as real trails are: the fine and middle
// parts of its texture (TreadTextureOf) at three places of the default trail
// lie between the 10th and 90th percentiles of the Freiburg Forest
// photographs' trails (Valada et al., ISER 2016; TRAIL_FREIBURG_DIR, by
// default the dev set in shared/data beside the checkout; skipped where
// neither is). A ground smooth below 2.5 cm measures 0.4 % and 1.6 % and
// fails; the photographs span 2.1-4.8 % and 3.2-7.4 %.
TEST(Renderer, TheNearTreadIsAsTexturedAsRealTrailPhotographs) {
  const char* env = std::getenv("TRAIL_FREIBURG_DIR");
  const std::filesystem::path data =
      env ? std::filesystem::path(env) : std::filesystem::path(TRAIL_SOURCE_DIR) / ".." / "shared" / "data" / "freiburg_forest_dev";
  if (!std::filesystem::is_directory(data / "masks")) GTEST_SKIP() << "no Freiburg Forest photographs at " << data;
  std::vector<std::filesystem::path> masks;
  for (const auto& entry : std::filesystem::directory_iterator(data / "masks")) masks.push_back(entry.path());
  std::sort(masks.begin(), masks.end());
  std::vector<double> fine, middle;
  for (const auto& mask_path : masks) {
    const std::filesystem::path rgb = data / "rgb" / (mask_path.stem().string() + ".jpg");
    cv::Mat photo = cv::imread(rgb.string()), labels = cv::imread(mask_path.string());
    ASSERT_FALSE(photo.empty()) << rgb;
    ASSERT_FALSE(labels.empty()) << mask_path;
    cv::Mat trail;
    cv::inRange(labels, cv::Scalar(170, 170, 170), cv::Scalar(170, 170, 170), trail);
    const cv::Size size(640, photo.rows * 640 / photo.cols);
    cv::resize(photo, photo, size, 0, 0, cv::INTER_AREA);
    cv::resize(trail, trail, size, 0, 0, cv::INTER_NEAREST);
    if (const auto t = TreadTextureOf(photo, trail)) {
      fine.push_back(t->fine);
      middle.push_back(t->middle);
    }
  }
  ASSERT_GT(fine.size(), 100u) << "photographs with a trail in " << data;
  const Scenario sc = RendererScenario();
  const worlds::World world = worlds::World::Generate(sc.world);
  Renderer renderer(world, sc.light);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  std::vector<double> our_fine, our_middle;
  for (const double s : {20.0, 60.0, 100.0}) {
    const RenderedView v = renderer.Render(PoseOnTrail(world, s) * CameraMount(sc.camera), k, sc.camera.near_m, sc.camera.far_m);
    const auto t = TreadTextureOf(v.bgr, v.trail_mask);
    ASSERT_TRUE(t) << "no tread in view at s = " << s;
    our_fine.push_back(t->fine);
    our_middle.push_back(t->middle);
  }
  const double f = Quantile(our_fine, 0.5), m = Quantile(our_middle, 0.5);
  EXPECT_GE(f, Quantile(fine, 0.1));
  EXPECT_LE(f, Quantile(fine, 0.9));
  EXPECT_GE(m, Quantile(middle, 0.1));
  EXPECT_LE(m, Quantile(middle, 0.9));
  std::printf("tread texture, fine / middle (%% of the mean): ours %.2f / %.2f; %zu photographs' 10th-50th-90th "
              "percentiles %.2f-%.2f-%.2f / %.2f-%.2f-%.2f\n",
              f, m, fine.size(), Quantile(fine, 0.1), Quantile(fine, 0.5), Quantile(fine, 0.9), Quantile(middle, 0.1),
              Quantile(middle, 0.5), Quantile(middle, 0.9));
}

}  // namespace
}  // namespace trail::render

namespace trail::render {
using namespace trail::specs;
using namespace trail::sensors;
using namespace trail::scenario;
namespace {

// Flat, bare ground and a plain tread: nothing but what a test adds.
void FlattenAndClear(Scenario& sc) {
  testing::FlattenAndClear(sc.world);
  sc.world.trail.puddles_per_km = 0;
  sc.world.trail.mud_patches_per_km = 0;
}

TEST(Renderer, APoleCastsItsShadowOnTheGround) {
  const std::filesystem::path dir = std::filesystem::path(TRAIL_BINARY_DIR) / "test_out" / "trailbed_pole";
  std::filesystem::create_directories(dir);
  // A 2 m-wide, 6 m tall pillar: its shadow is wider than the terrain's
  // vertex spacing at this distance (shade is cast per vertex).
  testing::WriteBoxObj(dir / "pole.obj", 2.0, 2.0, 6.0);
  Scenario sc = RendererScenario();
  sc.world.trail.length_m = 60;
  sc.world.vegetation.enabled = false;
  sc.world.obstacle_scatter.per_km = 0;
  sc.world.trail.sharp_turns_per_km = 0;
  sc.world.trail.puddles_per_km = 0;
  sc.world.trail.mud_patches_per_km = 0;
  sc.world.props = {worlds::PropSpec{(dir / "pole.obj").string(), 25.0, 6.0, 0.0, 1.0, 1.0, 6.0}};
  sc.light.sun_azimuth_deg = 0;  // from the north (+y): the shadow falls towards the trail
  sc.light.sun_elevation_deg = 45;
  const worlds::World world = worlds::World::Generate(sc.world);
  Renderer renderer(world, sc.light);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const tracker::PinholeCamera cam = Calibration(sc.camera);
  const Eigen::Isometry3d X_WC = PoseOnTrail(world, 12) * cam.X_VC;
  const RenderedView view = renderer.Render(X_WC, k, sc.camera.near_m, sc.camera.far_m);
  // The shadow runs south of the pole's foot, across the grass towards the
  // trail; compare its ground with the ground 1.2 m to either side of it.
  const Eigen::Vector2d foot = world.instances().back().position.head<2>().cast<double>();
  auto brightness = [&](const Eigen::Vector2d& q) {
    const auto uv = cam.Project(X_WC.inverse() * world.GroundAt(q));
    EXPECT_TRUE(uv.has_value());
    const int x = static_cast<int>(std::lround(uv->x())), y = static_cast<int>(std::lround(uv->y()));
    EXPECT_TRUE(x >= 2 && y >= 2 && x < k.width - 2 && y < k.height - 2) << x << " " << y;
    cv::Mat patch;
    cv::cvtColor(view.bgr(cv::Rect(x - 1, y - 1, 3, 3)), patch, cv::COLOR_BGR2GRAY);
    return cv::mean(patch)[0];
  };
  for (double d : {2.0, 3.5}) {
    const double shade = brightness(foot + Eigen::Vector2d(0, -d));
    const double sun_a = brightness(foot + Eigen::Vector2d(2.6, -d)), sun_b = brightness(foot + Eigen::Vector2d(-2.6, -d));
    // Sky light only against sun and sky: about a third in linear light,
    // about 0.6-0.7 once sRGB-encoded.
    EXPECT_LT(shade, 0.8 * std::min(sun_a, sun_b)) << "d = " << d;
  }
  std::filesystem::remove_all(dir);
}

TEST(Renderer, AShadowDarkensByTheSkysShareAndMovesWithTheSun) {
  const std::filesystem::path dir = std::filesystem::path(TRAIL_BINARY_DIR) / "test_out" / "trailbed_pole2";
  std::filesystem::create_directories(dir);
  testing::WriteBoxObj(dir / "pole.obj", 2.0, 2.0, 6.0);
  Scenario sc = RendererScenario();
  sc.world.trail.length_m = 60;
  sc.world.trail.curvature_max_per_m = 0;
  sc.world.vegetation.enabled = false;
  sc.world.obstacle_scatter.per_km = 0;
  sc.world.trail.sharp_turns_per_km = 0;
  sc.world.trail.puddles_per_km = 0;
  sc.world.trail.mud_patches_per_km = 0;
  sc.world.terrain.undulation_amplitude_m = 0;
  sc.world.terrain.roughness_amplitude_m = 0;
  sc.world.terrain.side_slope_max = 0;
  sc.world.terrain.crests_per_km = 0;
  sc.world.terrain.dropoff_depth_m = 0;
  sc.world.props = {worlds::PropSpec{(dir / "pole.obj").string(), 25.0, 6.0, 0.0, 1.0, 1.0, 6.0}};
  const worlds::World world = worlds::World::Generate(sc.world);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const tracker::PinholeCamera cam = Calibration(sc.camera);
  // Close by: shade is cast per terrain vertex, and within ~4 m the terrain
  // is drawn at its full 0.25 m detail (farther, coarser levels soften it).
  const Eigen::Isometry3d X_WC = PoseOnTrail(world, 22.5) * cam.X_VC;
  const Eigen::Vector2d foot = world.instances().back().position.head<2>().cast<double>();
  // Mean linear green of the ground around q (5x5 pixels).
  auto linear_green = [&](const RenderedView& view, const Eigen::Vector2d& q) {
    const auto uv = cam.Project(X_WC.inverse() * world.GroundAt(q));
    EXPECT_TRUE(uv.has_value());
    const int x = static_cast<int>(std::lround(uv->x())), y = static_cast<int>(std::lround(uv->y()));
    double sum = 0;
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const double v = view.bgr.at<cv::Vec3b>(y + dy, x + dx)[1] / 255.0;
        sum += v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
      }
    return sum / 25.0;
  };
  // The sun from the north, 45 degrees up: the shadow falls south of the foot.
  sc.light.sun_azimuth_deg = 0;
  sc.light.sun_elevation_deg = 45;
  Renderer north(world, sc.light);
  const RenderedView a = north.Render(X_WC, k, sc.camera.near_m, sc.camera.far_m);
  // (The trail runs east here, the pole 6 m north of it: its shadow crosses the tread.)
  const Eigen::Vector2d shaded = foot + Eigen::Vector2d(0, -5.0), lit = foot + Eigen::Vector2d(2.6, -5.0);
  // Flat ground: in shade only the sky's light (0.68 x 0.45 in green), in
  // the sun also the sun's (0.96 x sin 45 degrees).
  const double sky = 0.68 * sc.light.sky_intensity, sun = 0.96 * sc.light.sun_intensity * std::sin(M_PI / 4);
  EXPECT_NEAR(linear_green(a, shaded) / linear_green(a, lit), sky / (sky + sun), 0.15 * sky / (sky + sun));
  // The sun moves to the north-west: the shadow swings to the south-east,
  // off the first spot and onto one it did not cover.
  sc.light.sun_azimuth_deg = -45;
  Renderer north_west(world, sc.light);
  const RenderedView b = north_west.Render(X_WC, k, sc.camera.near_m, sc.camera.far_m);
  const Eigen::Vector2d swung = foot + 5.0 * Eigen::Vector2d(std::sqrt(0.5), -std::sqrt(0.5));
  EXPECT_GT(linear_green(b, shaded) / linear_green(a, shaded), 2.0) << "the first spot is in the sun now";
  EXPECT_LT(linear_green(b, swung) / linear_green(a, swung), 0.5) << "the shadow has moved onto the second";
  std::filesystem::remove_all(dir);
}

TEST(Renderer, AThinPoleCastsASharpShadowMapShadowWithoutAcne) {
  const std::filesystem::path dir = std::filesystem::path(TRAIL_BINARY_DIR) / "test_out" / "trailbed_thin_pole";
  std::filesystem::create_directories(dir);
  // A 5 cm square pole, 3 m tall: far thinner than the terrain's 0.25 m
  // vertices, so only the shadow map can show its shadow.
  {
    std::ofstream f(dir / "pole.obj");
    const double w = 0.025, h = 3.0;
    f << "v " << -w << " " << -w << " 0\nv " << w << " " << -w << " 0\nv " << w << " " << w << " 0\nv " << -w << " " << w
      << " 0\n";
    f << "v " << -w << " " << -w << " " << h << "\nv " << w << " " << -w << " " << h << "\nv " << w << " " << w << " " << h
      << "\nv " << -w << " " << w << " " << h << "\n";
    f << "f 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\nf 5 6 7 8\n";
  }
  Scenario sc = RendererScenario();
  sc.world.sections = {{worlds::SectionType::kCampus, 60, std::nullopt, std::nullopt}};
  sc.world.trail.length_m = 60;
  sc.world.trail.curvature_max_per_m = 0;
  FlattenAndClear(sc);
  sc.light.sun_azimuth_deg = 0;  // from the north: the shadow falls south, across the trail
  sc.light.sun_elevation_deg = 40;
  const worlds::World bare = worlds::World::Generate(sc.world);
  sc.world.props = {worlds::PropSpec{(dir / "pole.obj").string(), 16.0, 1.5, 0.0, 1.0}};
  const worlds::World world = worlds::World::Generate(sc.world);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const tracker::PinholeCamera cam = Calibration(sc.camera);
  const Eigen::Isometry3d X_WC = PoseOnTrail(world, 11.0) * cam.X_VC;
  Renderer with_pole(world, sc.light), without(bare, sc.light);
  const RenderedView a = with_pole.Render(X_WC, k, sc.camera.near_m, sc.camera.far_m);
  const RenderedView b = without.Render(X_WC, k, sc.camera.near_m, sc.camera.far_m);
  // No acne: away from the pole and its shadow the two views are the same
  // pixel for pixel (the map's lit ground reads fully lit).
  const cv::Rect near_ground(0, k.height * 3 / 4, k.width, k.height / 4);
  EXPECT_EQ(cv::norm(a.bgr(near_ground), b.bgr(near_ground), cv::NORM_INF), 0.0);
  // The shadow: a line south of the pole's foot, 3 / tan(40 deg) = 3.6 m
  // long, darker than the ground 15 cm to either side of it.
  const Eigen::Vector2d foot = world.instances().back().position.head<2>().cast<double>();
  auto green = [&](const Eigen::Vector2d& q) {
    const auto uv = cam.Project(X_WC.inverse() * world.GroundAt(q));
    EXPECT_TRUE(uv.has_value());
    const cv::Vec3b c = a.bgr.at<cv::Vec3b>(static_cast<int>(std::lround(uv->y())), static_cast<int>(std::lround(uv->x())));
    const double v = c[1] / 255.0;
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  };
  int dark = 0;
  for (double t = 0.4; t < 3.3; t += 0.25) {
    const double in = green(foot + Eigen::Vector2d(0, -t));
    const double side = 0.5 * (green(foot + Eigen::Vector2d(0.15, -t)) + green(foot + Eigen::Vector2d(-0.15, -t)));
    dark += in < 0.75 * side;
  }
  EXPECT_GE(dark, 10) << "of 12 points along the shadow";
  // Beyond the shadow's tip the ground is lit again (means over a stretch:
  // the lawn's grain varies by ~20 % from spot to spot).
  double line = 0, sides = 0;
  for (double t = 4.2; t < 5.5; t += 0.1) {
    line += green(foot + Eigen::Vector2d(0, -t));
    sides += 0.5 * (green(foot + Eigen::Vector2d(0.15, -t)) + green(foot + Eigen::Vector2d(-0.15, -t)));
  }
  EXPECT_GT(line, 0.9 * sides);
  std::filesystem::remove_all(dir);
}

TEST(Renderer, HeadlightsLightTheGroundAheadAtNight) {
  Scenario sc = RendererScenario();
  sc.world.trail.length_m = 60;
  sc.world.trail.curvature_max_per_m = 0;
  FlattenAndClear(sc);
  sc.light.sun_intensity = 0;
  sc.light.sky_intensity = 0.002;
  const worlds::World world = worlds::World::Generate(sc.world);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const tracker::PinholeCamera cam = Calibration(sc.camera);
  const Eigen::Isometry3d X_WV = PoseOnTrail(world, 10.0), X_WC = X_WV * cam.X_VC;
  auto linear = [&](const RenderedView& view, const Eigen::Vector3d& p_V) {
    const auto uv = cam.Project(X_WC.inverse() * world.GroundAt((X_WV * p_V).head<2>()));
    EXPECT_TRUE(uv.has_value() && uv->x() > 3 && uv->y() > 3 && uv->x() < k.width - 3 && uv->y() < k.height - 3);
    if (!uv || uv->x() <= 3 || uv->y() <= 3 || uv->x() >= k.width - 3 || uv->y() >= k.height - 3) return 0.0;
    double sum = 0;
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const double v = view.bgr.at<cv::Vec3b>(static_cast<int>(uv->y()) + dy, static_cast<int>(uv->x()) + dx)[1] / 255.0;
        sum += v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
      }
    return sum / 25.0;
  };
  const double exposure = 20.0;
  Renderer dark(world, sc.light);
  sc.light.headlights = true;
  sc.light.headlight_half_angle_deg = 20;  // a narrow beam: the ground 30 degrees off it is in view but dark
  Renderer lit(world, sc.light);
  lit.SetHeadlightPose(X_WV);
  const RenderedView off = dark.Render(X_WC, k, sc.camera.near_m, sc.camera.far_m, exposure);
  const RenderedView on = lit.Render(X_WC, k, sc.camera.near_m, sc.camera.far_m, exposure);
  const Eigen::Vector3d near_axis(3.5, 0, 0), far_axis(6.0, 0, 0), aside(6.0, 3.0, 0);
  const double gain_near = linear(on, near_axis) - linear(off, near_axis);
  const double gain_far = linear(on, far_axis) - linear(off, far_axis);
  EXPECT_GT(linear(on, near_axis), 5.0 * linear(off, near_axis)) << "the beam lights the trail ahead";
  // 1 / r^2 and the flatter angle: much less at 6 m than at 3.5 m.
  EXPECT_GT(gain_near, 2.0 * gain_far);
  EXPECT_GT(gain_far, 0.0);
  // Outside the cone (29 degrees off its axis) nothing changes.
  EXPECT_NEAR(linear(on, aside), linear(off, aside), 0.1 * linear(off, aside) + 1e-4);
}

}  // namespace
}  // namespace trail::render

namespace trail::render {
using namespace trail::specs;
using namespace trail::sensors;
using namespace trail::scenario;
namespace {

// Linear green of the ground at q in a view from X_WC (3x3 pixels; -1 when
// q is not in the image).
double LinearGreenAt(const worlds::World& world, const tracker::PinholeCamera& cam, const Eigen::Isometry3d& X_WC,
                     const cv::Mat& bgr, const Eigen::Vector2d& q) {
  const auto uv = cam.Project(X_WC.inverse() * world.GroundAt(q));
  if (!uv) return -1;
  const int x = static_cast<int>(std::lround(uv->x())), y = static_cast<int>(std::lround(uv->y()));
  if (x < 1 || y < 1 || x >= bgr.cols - 1 || y >= bgr.rows - 1) return -1;
  double sum = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const double v = bgr.at<cv::Vec3b>(y + dy, x + dx)[1] / 255.0;
      sum += v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
    }
  return sum / 9.0;
}

TEST(Renderer, TreeTrunksCastSharpShadowsAcrossTheGround) {
  // A campus lawn with scattered trees and nothing else (an open stand:
  // denser, the crowns' shade covers the lawn), the sun from the north 35
  // degrees up: each trunk's shadow runs south from its foot, and the crown's
  // falls farther out.
  Scenario sc = RendererScenario();
  sc.world.sections = {{worlds::SectionType::kCampus, 250, std::nullopt, std::nullopt}};
  sc.world.trail.length_m = 250;
  FlattenAndClear(sc);
  sc.world.vegetation.enabled = true;
  sc.world.vegetation.campus.trees_per_ha = 60;
  sc.world.vegetation.campus.bushes_per_ha = 0;
  sc.world.vegetation.campus.grass_tufts_per_m2 = 0;
  sc.light.sun_azimuth_deg = 0;
  sc.light.sun_elevation_deg = 35;
  const worlds::World world = worlds::World::Generate(sc.world);
  Renderer renderer(world, sc.light);
  const Eigen::Vector3d sun = sc.light.SunDirection();
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const tracker::PinholeCamera cam = Calibration(sc.camera);
  const auto builtin = worlds::BuiltinAssets();
  int checked = 0;
  for (const worlds::Instance& in : world.instances()) {
    // Broadleaf trees: their trunks stand clear below the crown (a spruce's
    // crown reaches down to the ground).
    if (in.asset >= builtin.size() || builtin[in.asset].asset_class != worlds::AssetClass::kTree ||
        builtin[in.asset].name.starts_with("spruce"))
      continue;
    const Eigen::Vector2d foot = in.position.head<2>().cast<double>();
    const auto near = world.trail().Nearest(foot);
    // North of the trail, 2.5-9 m from its centre, seen from 7 m before it.
    if (near.lateral < 2.5 || near.lateral > 9 || near.s < 10 || near.s > world.trail().length() - 10) continue;
    const Eigen::Isometry3d X_WC = PoseOnTrail(world, near.s - 7) * cam.X_VC;
    const cv::Mat bgr = renderer.Render(X_WC, k, sc.camera.near_m, sc.camera.far_m).bgr;
    // Along the first 2 m of the shadow (the trunk rises 2 tan 35 deg =
    // 1.4 m and more below its crown) against the ground 10 cm beyond
    // the trunk's radius to either side (sharper than the terrain's 0.25 m
    // vertices could shade), where both sides are in the sun
    // (the crowns' soft shade falls here and there too). In the sun the
    // lawn gets sun and sky, in the trunk's shadow the sky alone: ~0.4
    // (the lawn's grain varies by ~20 %).
    const double side = builtin[in.asset].solid_radius_m * in.scale.x() + 0.1;
    int dark = 0, points = 0;
    for (double t = 0.6; t <= 2.0; t += 0.2) {
      const Eigen::Vector2d q = foot + Eigen::Vector2d(0, -t), qa = q + Eigen::Vector2d(side, 0), qb = q - Eigen::Vector2d(side, 0);
      // Both sides in the sun by the world's own account of the crowns.
      if (world.LightTransmittance(world.GroundAt(qa), sun) < 0.9 || world.LightTransmittance(world.GroundAt(qb), sun) < 0.9)
        continue;
      const double on = LinearGreenAt(world, cam, X_WC, bgr, q);
      const double a = LinearGreenAt(world, cam, X_WC, bgr, qa), b = LinearGreenAt(world, cam, X_WC, bgr, qb);
      if (on < 0 || a < 0 || b < 0) continue;
      ++points;
      dark += on < 0.6 * std::min(a, b);
    }
    if (points < 4) continue;
    EXPECT_GE(dark, points - 1) << builtin[in.asset].name << " x" << in.scale.x() << " at (" << foot.transpose() << "): " << dark << " of " << points << " points shaded";
    if (++checked == 3) break;
  }
  EXPECT_EQ(checked, 3) << "trees north of the trail in view";
}

TEST(Renderer, TheRobotCastsItsShadowEvenWhereItIsNotDrawn) {
  Scenario sc = RendererScenario();
  sc.world.trail.length_m = 60;
  FlattenAndClear(sc);
  sc.light.sun_azimuth_deg = 0;  // from the north: the robot's shadow falls south of it
  sc.light.sun_elevation_deg = 40;
  const worlds::World world = worlds::World::Generate(sc.world);
  Renderer renderer(world, sc.light);
  const Intrinsics k = IntrinsicsOf(sc.camera);
  const tracker::PinholeCamera cam = Calibration(sc.camera);
  const Eigen::Isometry3d X_WC = PoseOnTrail(world, 20) * cam.X_VC;
  const cv::Mat before = renderer.Render(X_WC, k, sc.camera.near_m, sc.camera.far_m).bgr.clone();
  // The robot 5 m ahead of the camera, shadow only (as the forward camera
  // sees it when its own chassis is out of view).
  const Eigen::Isometry3d X_WR = PoseOnTrail(world, 25);
  renderer.SetRobotPose(X_WR, false);
  const cv::Mat with = renderer.Render(X_WC, k, sc.camera.near_m, sc.camera.far_m).bgr.clone();
  const Eigen::Vector2d centre = X_WR.translation().head<2>();
  // South of the chassis (0.8 m wide, 0.5 m high): shaded; beyond the
  // mast's reach and off to the side: untouched.
  const double shaded = LinearGreenAt(world, cam, X_WC, with, centre + Eigen::Vector2d(0, -0.7));
  const double lit = LinearGreenAt(world, cam, X_WC, before, centre + Eigen::Vector2d(0, -0.7));
  ASSERT_GT(lit, 0);
  const double sky = 0.68 * sc.light.sky_intensity, sun = 0.96 * sc.light.sun_intensity * std::sin(40 * M_PI / 180);
  EXPECT_NEAR(shaded / lit, sky / (sky + sun), 0.2 * sky / (sky + sun));
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(centre + Eigen::Vector2d(0, -2.5)), Eigen::Vector2d(centre + Eigen::Vector2d(2.0, -0.7))})
    EXPECT_EQ(LinearGreenAt(world, cam, X_WC, with, q), LinearGreenAt(world, cam, X_WC, before, q));
  // Nothing drawn where the robot is not: the chassis itself is invisible.
  const auto uv = cam.Project(X_WC.inverse() * (X_WR * Eigen::Vector3d(0, 0, 0.5)));
  ASSERT_TRUE(uv.has_value());
  const cv::Rect around(static_cast<int>(uv->x()) - 2, static_cast<int>(uv->y()) - 2, 5, 5);
  EXPECT_EQ(cv::norm(with(around), before(around), cv::NORM_INF), 0.0);
  // Unposed again: the frame is the one before, pixel for pixel.
  renderer.SetRobotPose(std::nullopt);
  EXPECT_EQ(cv::norm(renderer.Render(X_WC, k, sc.camera.near_m, sc.camera.far_m).bgr, before, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace trail::render
