#include <gtest/gtest.h>

#include <cmath>

#include "trail/render/renderer.hpp"
#include "trail/scenario/load.hpp"

namespace trail::render {
using namespace trail::specs;

namespace {

double Lum(const Eigen::Vector3d& c) { return 0.2126 * c.x() + 0.7152 * c.y() + 0.0722 * c.z(); }

LightSpec At(double hours, int day = 80, double latitude = 40) {
  LightSpec l;
  l.solar_time_h = hours;
  l.day_of_year = day;
  l.latitude_deg = latitude;
  l.sky_model = SkyModel::kPreetham;
  return l;
}

TEST(Light, TheSunStandsWhereSolarGeometryPutsIt) {
  // Equinox noon at 40 N: 50 degrees up in the south; solstice: 73.4.
  auto [az, el] = At(12.0, 80).SunAzimuthElevation();
  EXPECT_NEAR(el, 50.0, 0.6);
  EXPECT_NEAR(az, 180.0, 0.5);
  EXPECT_NEAR(At(12.0, 172).SunAzimuthElevation().second, 73.4, 0.3);
  // Rising in the east at six, setting in the west at eighteen.
  const auto morning = At(6.0, 80).SunAzimuthElevation(), evening = At(18.0, 80).SunAzimuthElevation();
  EXPECT_NEAR(morning.second, 0.0, 0.8);
  EXPECT_NEAR(morning.first, 90.0, 2.0);
  EXPECT_NEAR(evening.first, 270.0, 2.0);
  EXPECT_LT(At(22.0, 80).SunAzimuthElevation().second, -30.0);
  // The direction agrees with azimuth and elevation (east = +x, north = +y).
  const Eigen::Vector3d d = At(9.0).SunDirection();
  const auto [az9, el9] = At(9.0).SunAzimuthElevation();
  EXPECT_NEAR(std::asin(d.z()) * 180 / M_PI, el9, 1e-9);
  EXPECT_NEAR(std::atan2(d.x(), d.y()) * 180 / M_PI, az9, 1e-9);
}

TEST(Light, PreethamReproducesTheManualNoonAndGrowsDarkAndRedAtSunset) {
  LightSpec ref;
  ref.sky_model = SkyModel::kPreetham;
  ref.sun_elevation_deg = 50;
  const SkyLight noon = ResolveLight(ref);
  EXPECT_NEAR(noon.sun_intensity, 1.0, 0.01);  // calibrated to the manual model's defaults
  EXPECT_NEAR(noon.sky_intensity, 0.45, 0.01);
  std::vector<double> sky, sun_red_over_blue;
  for (double el : {50.0, 20.0, 5.0, 1.0}) {
    ref.sun_elevation_deg = el;
    const SkyLight l = ResolveLight(ref);
    sky.push_back(l.sky_intensity);
    sun_red_over_blue.push_back(l.sun_rgb.x() / l.sun_rgb.z());
  }
  for (size_t i = 1; i < sky.size(); ++i) {
    EXPECT_LT(sky[i], sky[i - 1]);
    EXPECT_GT(sun_red_over_blue[i], sun_red_over_blue[i - 1]);  // the low sun reddens
  }
  // Twilight: a decade per 3 degrees below the horizon; night stays dark.
  ref.sun_elevation_deg = 0;
  const double at_horizon = ResolveLight(ref).sky_intensity;
  ref.sun_elevation_deg = -6;
  EXPECT_NEAR(ResolveLight(ref).sky_intensity / at_horizon, 0.01, 0.004);
  EXPECT_DOUBLE_EQ(ResolveLight(ref).sun_intensity, 0.0);
  ref.sun_elevation_deg = -30;
  EXPECT_LT(ResolveLight(ref).sky_intensity, 1e-4);
}

TEST(Light, TheSkyIsBrightestTowardsTheSunAndGreyUnderCloud) {
  LightSpec l;
  l.sky_model = SkyModel::kPreetham;
  l.sun_azimuth_deg = 90;  // east
  l.sun_elevation_deg = 30;
  const SkyLight clear = ResolveLight(l);
  auto dir = [](double az, double el) {
    return Eigen::Vector3d(std::sin(az * M_PI / 180) * std::cos(el * M_PI / 180),
                           std::cos(az * M_PI / 180) * std::cos(el * M_PI / 180), std::sin(el * M_PI / 180));
  };
  EXPECT_GT(Lum(SkyRadiance(clear, dir(90, 25))), 2.0 * Lum(SkyRadiance(clear, dir(270, 25))));
  const Eigen::Vector3d zenith = SkyRadiance(clear, dir(0, 90));
  EXPECT_GT(zenith.z(), 1.2 * zenith.x());  // a clear sky is blue
  l.cloud_cover = 1.0;
  const SkyLight overcast = ResolveLight(l);
  EXPECT_LT(overcast.sun_intensity, 0.1 * clear.sun_intensity);
  const Eigen::Vector3d grey = SkyRadiance(overcast, dir(0, 90));
  EXPECT_NEAR(grey.z() / grey.x(), 1.0, 0.02);
  EXPECT_LT(overcast.sky_intensity, clear.sky_intensity);
}

Eigen::Vector3d Direction(double az_deg, double el_deg) {
  return Eigen::Vector3d(std::sin(az_deg * M_PI / 180) * std::cos(el_deg * M_PI / 180),
                         std::cos(az_deg * M_PI / 180) * std::cos(el_deg * M_PI / 180), std::sin(el_deg * M_PI / 180));
}

// The share of the sky from 25 to 90 degrees up that is cloud (it passes
// less than half the light behind), over a lattice of directions.
double CloudShare(const SkyLight& sky) {
  int cloud = 0, all = 0;
  for (double el = 25; el < 90; el += 2.5)
    for (double az = 0; az < 360; az += 2.5 / std::cos(el * M_PI / 180)) {
      cloud += SkySeen(sky, Direction(az, el)).transmittance < 0.5;
      ++all;
    }
  return static_cast<double>(cloud) / all;
}

TEST(Light, CloudsCoverTheShareOfTheSkyTheSpecSaysAndMoveWithTheSeed) {
  LightSpec l;
  l.sky_model = SkyModel::kPreetham;
  l.sun_azimuth_deg = 200;
  l.sun_elevation_deg = 35;
  for (double cover : {0.2, 0.5, 0.8}) {
    l.cloud_cover = cover;
    double mean = 0;
    for (std::uint64_t seed = 1; seed <= 8; ++seed) mean += CloudShare(ResolveLight(l, seed)) / 8;
    EXPECT_NEAR(mean, cover, 0.1) << cover;
  }
  l.cloud_cover = 0.5;
  const SkyLight a = ResolveLight(l, 1), b = ResolveLight(l, 2), a2 = ResolveLight(l, 1);
  int differ = 0, same = 0;
  for (double az = 0; az < 360; az += 10)
    for (double el = 20; el < 90; el += 10) {
      const Eigen::Vector3d d = Direction(az, el);
      differ += std::abs(SkySeen(a, d).transmittance - SkySeen(b, d).transmittance) > 0.3;
      same += SkySeen(a, d).rgb == SkySeen(a2, d).rgb;
    }
  EXPECT_GT(differ, 30);       // another seed, other clouds
  EXPECT_EQ(same, 36 * 7);     // the same seed, the same sky to the bit
  // No cloud without cover, and a clear sky seen is the model and its glow.
  l.cloud_cover = 0;
  const SkyLight clear = ResolveLight(l, 1);
  EXPECT_EQ(CloudShare(clear), 0.0);
  const Eigen::Vector3d d = Direction(10, 40);
  const Eigen::Vector3d glow = clear.sun_rgb * 0.25 * std::pow(std::max(d.dot(clear.sun_dir), 0.0), 8.0);
  EXPECT_LT((SkySeen(clear, d).rgb - SkyRadiance(clear, d) - glow).norm(), 1e-12);
}

TEST(Light, SunlitCloudsAreBrighterThanTheGapsAndAnOvercastIsTheModelsGrey) {
  LightSpec l;
  l.sky_model = SkyModel::kPreetham;
  l.sun_azimuth_deg = 200;
  l.sun_elevation_deg = 35;
  l.cloud_cover = 0.4;
  // Broken cloud: the clouds' luminance well above the blue between them
  // (a camera metering for the ground clips them, as in photographs of
  // trails under such skies), and brightest near the sun.
  double cloud = 0, gap = 0;
  int n_cloud = 0, n_gap = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const SkyLight sky = ResolveLight(l, seed);
    for (double az = 0; az < 360; az += 5)
      for (double el = 25; el < 80; el += 5) {
        const SkySample s = SkySeen(sky, Direction(az, el));
        if (s.transmittance < 0.1) cloud += Lum(s.rgb), ++n_cloud;
        if (s.transmittance > 0.99) gap += Lum(s.rgb), ++n_gap;
      }
  }
  ASSERT_GT(n_cloud, 50);
  ASSERT_GT(n_gap, 50);
  EXPECT_GT(cloud / n_cloud, 1.5 * gap / n_gap);
  // A full overcast is one deck: the model's grey sky, no glow, no sun.
  l.cloud_cover = 1.0;
  const SkyLight overcast = ResolveLight(l, 3);
  for (double az : {0.0, 120.0, 200.0})
    for (double el : {10.0, 35.0, 80.0}) {
      const Eigen::Vector3d d = Direction(az, el);
      const SkySample s = SkySeen(overcast, d);
      EXPECT_LT((s.rgb - SkyRadiance(overcast, d)).norm(), 1e-6 * SkyRadiance(overcast, d).norm());
      EXPECT_LT(s.transmittance, 1e-6);
    }
}

TEST(Light, BadLightIsNamed) {
  try {
    scenario::ParseScenario("light:\n  sky_model: hosek\n", "light.yaml");
    FAIL();
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("light.yaml:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("light.sky_model"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("manual, preetham"), std::string::npos) << e.what();
  }
  LightSpec l;
  l.solar_time_h = 25;
  try {
    l.Validate();
    FAIL();
  } catch (const common::ValidationError& e) {
    EXPECT_EQ(e.key(), "solar_time_h");
  }
}

}  // namespace
}  // namespace trail::render
