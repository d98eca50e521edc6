#include "trail/common/angles.hpp"
#include "trail/specs/light.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "trail/common/validation.hpp"

namespace trail::specs {
namespace {
using common::kPi;
using common::kDeg;
}  // namespace

void LightSpec::Validate() const {
  auto check = [](bool ok, const std::string& key, double v, const std::string& rule) {
    common::Require(ok, key, v, "must be " + rule);
  };
  check(sun_azimuth_deg >= -360 && sun_azimuth_deg <= 360, "sun_azimuth_deg", sun_azimuth_deg, "in [-360, 360]");
  check(sun_elevation_deg >= -90 && sun_elevation_deg <= 90, "sun_elevation_deg", sun_elevation_deg, "in [-90, 90]");
  check(solar_time_h < 24 && (solar_time_h >= 0 || solar_time_h == -1.0), "solar_time_h", solar_time_h,
        "in [0, 24) (or unset: -1)");
  check(day_of_year >= 1 && day_of_year <= 366, "day_of_year", day_of_year, "in [1, 366]");
  check(latitude_deg >= -90 && latitude_deg <= 90, "latitude_deg", latitude_deg, "in [-90, 90]");
  check(turbidity >= 2 && turbidity <= 10, "turbidity", turbidity, "in [2, 10]");
  check(cloud_cover >= 0 && cloud_cover <= 1, "cloud_cover", cloud_cover, "in [0, 1]");
  check(sun_intensity >= 0 && sun_intensity <= 10, "sun_intensity", sun_intensity, "in [0, 10]");
  check(sky_intensity >= 0 && sky_intensity <= 10, "sky_intensity", sky_intensity, "in [0, 10]");
  check(exposure > 0 && exposure <= 100, "exposure", exposure, "in (0, 100]");
  check(haze_distance_m >= 1 && haze_distance_m <= 1e5, "haze_distance_m", haze_distance_m, "in [1, 1e5]");
  check(headlight_intensity >= 0 && headlight_intensity <= 10, "headlight_intensity", headlight_intensity, "in [0, 10]");
  check(headlight_half_angle_deg > 0 && headlight_half_angle_deg <= 90, "headlight_half_angle_deg",
        headlight_half_angle_deg, "in (0, 90]");
  check(headlight_pitch_deg >= -45 && headlight_pitch_deg <= 90, "headlight_pitch_deg", headlight_pitch_deg,
        "in [-45, 90]");
  for (int a = 0; a < 3; ++a)
    check(std::isfinite(headlight_position_m[a]) && std::abs(headlight_position_m[a]) <= 10, "headlight_position_m",
          headlight_position_m[a], "within 10 m of the vehicle's origin");
}

std::pair<double, double> LightSpec::SunAzimuthElevation() const {
  if (solar_time_h < 0) return {sun_azimuth_deg, sun_elevation_deg};
  // Declination (Cooper 1969) and hour angle: 15 degrees per hour from noon.
  const double decl = 23.44 * kDeg * std::sin(2 * kPi * (284 + day_of_year) / 365.0);
  const double hour = (solar_time_h - 12.0) * 15.0 * kDeg;
  const double lat = latitude_deg * kDeg;
  const double sin_el = std::sin(lat) * std::sin(decl) + std::cos(lat) * std::cos(decl) * std::cos(hour);
  const double el = std::asin(std::clamp(sin_el, -1.0, 1.0));
  // Azimuth clockwise from north: east in the morning, west after noon.
  const double az = std::atan2(-std::cos(decl) * std::sin(hour),
                               std::cos(lat) * std::sin(decl) - std::sin(lat) * std::cos(decl) * std::cos(hour));
  double az_deg = az / kDeg;
  if (az_deg < 0) az_deg += 360.0;
  return {az_deg, el / kDeg};
}

Eigen::Vector3d LightSpec::SunDirection() const {
  const auto [az_deg, el_deg] = SunAzimuthElevation();
  const double az = az_deg * kDeg, el = el_deg * kDeg;
  return {std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el)};
}

}  // namespace trail::specs
