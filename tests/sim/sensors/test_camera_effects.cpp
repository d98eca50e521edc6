#include <gtest/gtest.h>

#include <cmath>

#include "trail/sensors/camera.hpp"
#include "trail/common/validation.hpp"
#include "trail/sensors/camera_effects.hpp"
#include "trail/render/renderer.hpp"

namespace trail::sensors {
using namespace trail::specs;
using namespace trail::render;

namespace {

double ToSrgb(double x) { return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055; }

// A raw frame whose every pixel has linear sensor level `level` per channel
// (B, G, R), as the renderer would write it.
cv::Mat Raw(double b, double g, double r, int w = 160, int h = 120) {
  auto byte = [](double x) { return cv::saturate_cast<std::uint8_t>(std::lround(255.0 * ToSrgb(std::clamp(x, 0.0, 1.0)))); };
  return cv::Mat(h, w, CV_8UC3, cv::Scalar(byte(b), byte(g), byte(r)));
}

double Decode(std::uint8_t v) {
  const double x = v / 255.0;
  return x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4);
}

// Effects with only what a test looks at switched on.
CameraEffectsSpec Plain() {
  CameraEffectsSpec s;
  s.exposure.automatic = false;
  s.vignetting = 0;
  s.full_well_electrons = 0;
  s.read_noise = 0;
  s.auto_white_balance = false;
  s.gamma = 1.0;  // linear output: the byte is 255 x
  return s;
}

TEST(CameraEffects, NoiseVarianceFollowsThePoissonGaussianModel) {
  CameraEffectsSpec s = Plain();
  s.full_well_electrons = 2000;
  s.read_noise = 0.004;
  for (double level : {0.05, 0.2, 0.6}) {
    CameraEffects fx(s, 3);
    const cv::Mat raw = Raw(level, level, level, 320, 240);
    const double x = Decode(raw.at<cv::Vec3b>(0, 0)[0]);  // the level after the raw byte's rounding
    double sum = 0, sum2 = 0;
    long n = 0;
    for (int frame = 0; frame < 3; ++frame) {
      const cv::Mat out = fx.Apply(raw);
      for (int y = 0; y < out.rows; ++y)
        for (int xx = 0; xx < out.cols; ++xx)
          for (int c = 0; c < 3; ++c) {
            const double v = out.at<cv::Vec3b>(y, xx)[c] / 255.0;
            sum += v;
            sum2 += v * v;
            ++n;
          }
    }
    const double mean = sum / static_cast<double>(n), var = sum2 / static_cast<double>(n) - mean * mean;
    // Model variance plus the output byte's rounding (1/12 of a step squared).
    const double model = x / s.full_well_electrons + s.read_noise * s.read_noise + 1.0 / (12.0 * 255.0 * 255.0);
    EXPECT_NEAR(mean, x, 0.002) << "level " << level;
    EXPECT_NEAR(std::sqrt(var), std::sqrt(model), 0.1 * std::sqrt(model)) << "level " << level;
  }
}

TEST(CameraEffects, GainBeyondTheLongestShutterAmplifiesTheNoise) {
  CameraEffectsSpec s = Plain();
  s.full_well_electrons = 4000;
  s.read_noise = 0.002;
  s.exposure.max_shutter_exposure = 2.0;
  auto spread = [&](double exposure) {
    s.exposure.value = exposure;  // fixed: the frame's exposure
    CameraEffects fx(s, 1);
    cv::Mat out = fx.Apply(Raw(0.2, 0.2, 0.2, 200, 150));
    out.convertTo(out, CV_64F, 1.0 / 255.0);
    cv::Scalar mean, sd;
    cv::meanStdDev(out.reshape(1), mean, sd);
    return sd[0];
  };
  const double unity = spread(2.0), gain4 = spread(8.0);
  const double x = 0.2;
  EXPECT_NEAR(unity, std::sqrt(x / 4000 + 0.002 * 0.002), 0.1 * unity);
  EXPECT_NEAR(gain4, std::sqrt(4 * x / 4000 + 16 * 0.002 * 0.002), 0.1 * gain4);
}

TEST(CameraEffects, NoiseIsReproducibleAndSeeded) {
  CameraEffectsSpec s = Plain();
  s.full_well_electrons = 4000;
  CameraEffects a(s, 5), b(s, 5), c(s, 6);
  const cv::Mat raw = Raw(0.3, 0.3, 0.3);
  const cv::Mat fa = a.Apply(raw), fb = b.Apply(raw), fc = c.Apply(raw);
  EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(fa, fc, cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(fa, a.Apply(raw), cv::NORM_L1), 0.0);  // a new frame, new noise
}

TEST(CameraEffects, VignettingDarkensTheCornersByItsFactor) {
  CameraEffectsSpec s = Plain();
  s.vignetting = 0.3;
  CameraEffects fx(s, 1);
  const cv::Mat out = fx.Apply(Raw(0.8, 0.8, 0.8, 161, 121));
  const double centre = out.at<cv::Vec3b>(60, 80)[1], corner = out.at<cv::Vec3b>(0, 0)[1];
  EXPECT_NEAR(corner / centre, 0.7, 0.01);
  const double edge = out.at<cv::Vec3b>(60, 0)[1];  // r^2 = 80^2 / (80^2 + 60^2) = 0.64
  EXPECT_NEAR(edge / centre, 1.0 - 0.3 * 0.64, 0.01);
}

TEST(CameraEffects, GammaEncodesTheLinearLevel) {
  for (double gamma : {1.0, 2.2}) {
    CameraEffectsSpec s = Plain();
    s.gamma = gamma;
    CameraEffects fx(s, 1);
    for (double level : {0.02, 0.18, 0.5, 0.9}) {
      const cv::Mat raw = Raw(level, level, level, 16, 16);
      const double x = Decode(raw.at<cv::Vec3b>(0, 0)[0]);
      EXPECT_NEAR(fx.Apply(raw).at<cv::Vec3b>(8, 8)[0], 255.0 * std::pow(x, 1.0 / gamma), 0.6)
          << "gamma " << gamma << " level " << level;
    }
  }
  CameraEffectsSpec s = Plain();
  s.gamma = 0;  // sRGB: the raw byte comes back
  CameraEffects fx(s, 1);
  const cv::Mat raw = Raw(0.1, 0.4, 0.7, 16, 16);
  EXPECT_LE(cv::norm(fx.Apply(raw), raw, cv::NORM_INF), 1.0);
}

// Contrast spreads the encoded values about mid-grey and clips them;
// saturation spreads each pixel's channels about its grey; 1 leaves both as
// they were, to the bit.
TEST(CameraEffects, ContrastAndSaturationActOnTheEncodedPicture) {
  const cv::Mat raw = Raw(0.05, 0.2, 0.6, 16, 16);
  CameraEffectsSpec s = Plain();
  s.gamma = 0;
  const cv::Mat plain = CameraEffects(s, 1).Apply(raw);
  s.contrast = 1.0;
  s.saturation = 1.0;
  EXPECT_EQ(cv::norm(CameraEffects(s, 1).Apply(raw), plain, cv::NORM_INF), 0.0);
  s.contrast = 2.0;
  const cv::Vec3b c = CameraEffects(s, 1).Apply(raw).at<cv::Vec3b>(8, 8), p = plain.at<cv::Vec3b>(8, 8);
  for (int k = 0; k < 3; ++k) {
    const double y = p[k] / 255.0;
    const double want = 255.0 * (y >= 0.5 ? std::min(1.0, 0.5 + 2.0 * (y - 0.5)) : 0.5 * std::pow(2.0 * y, 2.0));
    EXPECT_NEAR(c[k], want, 2.5) << "channel " << k;
  }
  EXPECT_GT(c[0], 0);   // the dark blue darker, never black
  EXPECT_LT(c[0], p[0]);
  EXPECT_GT(c[2], p[2]);  // the bright red brighter
  s.contrast = 1.0;
  s.saturation = 0.0;  // grey
  const cv::Vec3b g = CameraEffects(s, 1).Apply(raw).at<cv::Vec3b>(8, 8);
  EXPECT_LE(std::abs(g[0] - g[2]), 1);
  EXPECT_LE(std::abs(g[1] - g[2]), 1);
  s.saturation = 1.5;
  const cv::Vec3b v = CameraEffects(s, 1).Apply(raw).at<cv::Vec3b>(8, 8);
  EXPECT_GT(v[2] - v[0], p[2] - p[0]);  // red and blue farther apart
  s.contrast = 3.5;
  EXPECT_THROW(s.Validate(), common::ValidationError);
}

// The sensor seeing a scene of linear radiance L at exposure E: min(1, E L).
double StepLevel(CameraEffects& fx, double radiance) {
  const double x = std::min(1.0, fx.exposure() * radiance);
  fx.Apply(Raw(x, x, x, 64, 48));
  return fx.last_level();
}

TEST(CameraEffects, AutoExposureLagsAStepIntoShadeThenSettles) {
  CameraEffectsSpec s = Plain();
  s.exposure.automatic = true;
  s.exposure.delay_frames = 3;
  s.exposure.gain = 0.5;
  const double target = s.exposure.target_level;
  CameraEffects fx(s, 1);
  for (int k = 0; k < 40; ++k) StepLevel(fx, 0.2);  // in the sun
  EXPECT_NEAR(fx.last_level(), target, 0.02 * target);
  const double sun_exposure = fx.exposure();
  // Into shade: a fifth of the light. The exposure set from the first shaded
  // frame only acts delay_frames + 1 frames later: until then the picture is
  // as dark as the shade makes it.
  for (int k = 0; k <= s.exposure.delay_frames; ++k) {
    const double level = StepLevel(fx, 0.04);
    EXPECT_NEAR(level, 0.2 * target, 0.03 * target) << "frame " << k << " in the shade";
  }
  const double first_corrected = StepLevel(fx, 0.04);
  EXPECT_GT(first_corrected, 0.3 * target);
  EXPECT_LT(first_corrected, 0.9 * target);
  int frames = s.exposure.delay_frames + 2;
  while (std::abs(StepLevel(fx, 0.04) - target) > 0.05 * target && frames < 200) ++frames;
  EXPECT_LT(frames, 30) << "took " << frames << " frames to settle";
  EXPECT_NEAR(fx.exposure() / sun_exposure, 5.0, 0.5);
  // Back into the sun: over-exposed (clipped towards white) for as long.
  const double bright = StepLevel(fx, 0.2);
  EXPECT_GT(bright, 3.0 * target);
}

TEST(CameraEffects, AutoExposureStopsAtItsLimitsAtNight) {
  CameraEffectsSpec s = Plain();
  s.exposure.automatic = true;
  CameraEffects fx(s, 1);
  for (int k = 0; k < 100; ++k) StepLevel(fx, 0.0005);
  EXPECT_DOUBLE_EQ(fx.exposure(), s.exposure.max);
  EXPECT_LT(fx.last_level(), 0.1 * s.exposure.target_level);  // still dark
}

TEST(CameraEffects, AutoWhiteBalanceCorrectsAWarmCast) {
  CameraEffectsSpec s = Plain();
  s.auto_white_balance = true;
  s.gamma = 1.0;
  CameraEffects fx(s, 1);
  // Twilight: red three times blue (daylight trail scenes: 1.65).
  const cv::Mat raw = Raw(0.1, 0.2, 0.3);
  cv::Mat out;
  for (int k = 0; k < 60; ++k) out = fx.Apply(raw);
  const cv::Scalar mean = cv::mean(out);
  EXPECT_NEAR(mean[2] / mean[0], 1.65, 0.05);
  EXPECT_NEAR(fx.white_balance()[0] * fx.white_balance()[2], 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(fx.white_balance()[1], 1.0);
  // A camera aimed at warmer scenes (sandy tracks, dormant grass) keeps
  // more of it.
  s.white_balance_aim = 3.0;
  CameraEffects warm(s, 1);
  for (int k = 0; k < 60; ++k) out = warm.Apply(raw);
  const cv::Scalar mean_warm = cv::mean(out);
  EXPECT_NEAR(mean_warm[2] / mean_warm[0], 3.0, 0.08);
  // Fixed gains leave the cast alone.
  CameraEffects fixed(Plain(), 1);
  const cv::Scalar m2 = cv::mean(fixed.Apply(raw));
  const cv::Vec3b px = raw.at<cv::Vec3b>(0, 0);
  EXPECT_NEAR(m2[2] / m2[0], Decode(px[2]) / Decode(px[0]), 0.1);  // output bytes of 25 and 77
}

TEST(CameraEffects, BadParametersAreNamed) {
  CameraEffectsSpec s;
  s.exposure.delay_frames = 40;
  try {
    s.Validate();
    FAIL();
  } catch (const common::ValidationError& e) {
    EXPECT_EQ(e.key(), "exposure.delay_frames") << e.what();
    EXPECT_EQ(e.value(), "40") << e.what();
  }
  s = CameraEffectsSpec{};
  s.gamma = 0.5;
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  s = CameraEffectsSpec{};
  s.white_balance_aim = 5;
  try {
    s.Validate();
    FAIL();
  } catch (const common::ValidationError& e) {
    EXPECT_EQ(e.key(), "white_balance_aim") << e.what();
    EXPECT_NE(std::string(e.what()).find("[0.5, 4]"), std::string::npos) << e.what();  // what it may be
  }
  s = CameraEffectsSpec{};
  s.max_shutter_s = 0;
  EXPECT_THROW(s.Validate(), std::invalid_argument);
}

TEST(CameraEffects, ShutterTimeFollowsTheExposureUpToTheLongestShutter) {
  CameraEffectsSpec s;
  s.max_shutter_s = 0.04;
  s.exposure.max_shutter_exposure = 4;
  EXPECT_DOUBLE_EQ(s.ShutterSeconds(1), 0.01);
  EXPECT_DOUBLE_EQ(s.ShutterSeconds(4), 0.04);
  EXPECT_DOUBLE_EQ(s.ShutterSeconds(10), 0.04);  // gain beyond
}

// A thin bright line at 5 m seen by a camera sliding sideways: its light
// spreads over the flow (fx dx / z pixels), its total stays the same; the
// sky (no depth) does not move with a translation.
TEST(MotionBlur, SmearsAlongTheFlowAndKeepsTheLight) {
  const Intrinsics k{200, 100, 100, 100, 100, 50};
  cv::Mat bgr(100, 200, CV_8UC3, cv::Scalar::all(0));
  bgr.col(100).setTo(cv::Scalar::all(255));
  cv::Mat depth(100, 200, CV_32F, cv::Scalar(5.0f));
  depth.rowRange(0, 20).setTo(0.0f);  // sky
  Eigen::Isometry3d still = Eigen::Isometry3d::Identity();
  EXPECT_EQ(cv::norm(MotionBlur(bgr, depth, k, still), bgr, cv::NORM_INF), 0.0) << "no motion, no blur";
  Eigen::Isometry3d slide = Eigen::Isometry3d::Identity();
  slide.translation() = Eigen::Vector3d(0.5, 0, 0);  // the scene moves 100 x 0.5 / 5 = 10 px to the left
  const cv::Mat out = MotionBlur(bgr, depth, k, slide);
  auto linear = [](int v) {
    const double c = v / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  const int row = 60;
  double total = 0;
  int lit = 0;
  for (int x = 0; x < 200; ++x) {
    const double l = linear(out.at<cv::Vec3b>(row, x)[1]);
    total += l;
    if (l > 0.02) {
      ++lit;
      EXPECT_GE(x, 90) << "only where the line passed";
      EXPECT_LE(x, 100);
    }
  }
  EXPECT_NEAR(total, 1.0, 0.1) << "the line's light, spread";
  EXPECT_GE(lit, 9);
  // The sky row: a line at infinity does not move when the camera slides.
  EXPECT_EQ(cv::norm(out.row(10), bgr.row(10), cv::NORM_INF), 0.0);
  // A turn moves the sky too.
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
  turn.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_GT(cv::norm(MotionBlur(bgr, depth, k, turn).row(10), bgr.row(10), cv::NORM_INF), 50.0);
  EXPECT_THROW(MotionBlur(bgr, cv::Mat(100, 200, CV_8U), k, slide), std::invalid_argument);
}

// The real thing: the camera drives out of a sunny field into a dense
// forest; the renderer renders at the exposure the camera asks for.
TEST(CameraEffects, EnteringTheForestUnderExposesUntilTheExposureCatchesUp) {
  worlds::WorldSpec spec;
  spec.trail.length_m = 120;
  spec.sections = {{worlds::SectionType::kField, 60, std::nullopt, std::nullopt}, {worlds::SectionType::kForest, 60, std::nullopt, std::nullopt}};
  spec.vegetation.forest.trees_per_ha = 1500;
  const worlds::World world = worlds::World::Generate(spec);
  LightSpec light;
  light.sun_elevation_deg = 35;
  Renderer renderer(world, light);
  CameraSpec cam;
  cam.width = 160;
  cam.height = 120;
  cam.effects.exposure.delay_frames = 2;
  CameraEffects fx(cam.effects, 9);
  const Intrinsics k = IntrinsicsOf(cam);
  auto frame_at = [&](double s) {
    const Eigen::Vector2d p = world.trail().PointAt(s);
    Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
    X_WV.translation() = Eigen::Vector3d(p.x(), p.y(), world.terrain().HeightAt(p.x(), p.y()));
    X_WV.linear() = Eigen::AngleAxisd(world.trail().HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const RenderedView v = renderer.Render(X_WV * CameraMount(cam), k, cam.near_m, cam.far_m, fx.exposure());
    fx.Apply(v.bgr);
    return fx.last_level();
  };
  const double target = cam.effects.exposure.target_level;
  for (int n = 0; n < 25; ++n) frame_at(30 + 0.1 * n);
  EXPECT_NEAR(fx.last_level(), target, 0.1 * target);  // settled in the field
  const double field_exposure = fx.exposure();
  std::vector<double> levels;
  for (int n = 0; n < 30; ++n) levels.push_back(frame_at(95 + 0.1 * n));
  for (int n = 0; n <= cam.effects.exposure.delay_frames; ++n)
    EXPECT_LT(levels[static_cast<size_t>(n)], 0.75 * target) << "frame " << n << " in the forest";
  EXPECT_NEAR(levels.back(), target, 0.15 * target);
  EXPECT_GT(fx.exposure(), 1.4 * field_exposure);
}

}  // namespace
}  // namespace trail::sensors
