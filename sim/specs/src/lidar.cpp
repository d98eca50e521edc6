#include "trail/specs/lidar.hpp"

#include <cmath>

#include "trail/common/validation.hpp"

namespace trail::specs {

int LidarSpec::beams() const { return static_cast<int>(std::floor(fov_deg / step_deg + 1e-9)) + 1; }

void LidarSpec::Validate() const {
  auto check = [](bool ok, const std::string& key, double v, const std::string& rule) {
    common::Require(ok, key, v, "must be " + rule);
  };
  common::Require(common::IsSafeName(name), "name", name, common::kSafeNameRule);
  for (int a = 0; a < 3; ++a)
    check(std::isfinite(position_m[a]) && std::abs(position_m[a]) <= 10, "position_m", position_m[a],
          "within 10 m of the vehicle's origin");
  check(roll_deg >= -180 && roll_deg <= 180, "roll_deg", roll_deg, "in [-180, 180]");
  check(pitch_deg >= -180 && pitch_deg <= 180, "pitch_deg", pitch_deg, "in [-180, 180]");
  check(yaw_deg >= -180 && yaw_deg <= 180, "yaw_deg", yaw_deg, "in [-180, 180]");
  check(fov_deg > 0 && fov_deg <= 360, "fov_deg", fov_deg, "in (0, 360]");
  check(step_deg >= 0.01 && step_deg <= 10, "step_deg", step_deg, "in [0.01, 10]");
  check(max_range_m > 0 && max_range_m <= 100, "max_range_m", max_range_m, "in (0, 100]");
  check(min_range_m >= 0 && min_range_m < max_range_m, "min_range_m", min_range_m, "in [0, max_range_m)");
  check(rate_hz > 0 && rate_hz <= 200, "rate_hz", rate_hz, "in (0, 200]");
  check(noise_sigma_m >= 0 && noise_sigma_m <= 1, "noise_sigma_m", noise_sigma_m, "in [0, 1]");
  check(noise_fraction >= 0 && noise_fraction <= 0.2, "noise_fraction", noise_fraction, "in [0, 0.2]");
  check(resolution_m >= 0 && resolution_m <= 0.1, "resolution_m", resolution_m, "in [0, 0.1]");
  check(beam_divergence_mrad >= 0 && beam_divergence_mrad <= 50, "beam_divergence_mrad", beam_divergence_mrad,
        "in [0, 50]");
}

LidarSpec SickLms291() {
  LidarSpec s;
  s.name = "sick";
  s.position_m = {0.55, 0.0, 0.5};
  s.fov_deg = 180.0;
  s.step_deg = 1.0;
  s.min_range_m = 0.05;
  s.max_range_m = 8.0;
  s.rate_hz = 75.0;
  // Data sheet: +-15 mm systematic, 5 mm statistical in mm mode; about 1 cm
  // altogether, as the rig states.
  s.noise_sigma_m = 0.01;
  s.resolution_m = 0.001;
  s.beam_divergence_mrad = 4.4;
  return s;
}

LidarSpec HokuyoUrg04lx() {
  LidarSpec s;
  s.name = "hokuyo";
  // Sagittal: the sweep stands in the x-z plane, looking along +x, so it
  // sees the ground's profile ahead (Rasmussen et al. 2009 fit a plane to it with RANSAC
  // to tell SICK groundstrikes from obstacles).
  s.position_m = {0.6, 0.0, 0.45};
  s.roll_deg = 90.0;
  s.fov_deg = 240.0;
  s.step_deg = 0.36;
  s.min_range_m = 0.02;
  s.max_range_m = 4.0;
  s.rate_hz = 10.0;
  // Data sheet: +-10 mm to 1 m, 1 % of the range beyond.
  s.noise_sigma_m = 0.01;
  s.noise_fraction = 0.01;
  s.resolution_m = 0.001;
  s.beam_divergence_mrad = 0.0;
  return s;
}

}  // namespace trail::specs
