#include "trail/specs/proprioception.hpp"
#include "trail/specs/robot.hpp"

#include "trail/common/validation.hpp"

namespace trail::specs {

void RobotSpec::Validate() const {
  auto check = [](bool ok, const std::string& key, double v, const std::string& rule) {
    common::Require(ok, key, v, "must be " + rule);
  };
  check(wheel_radius_m >= 0.05 && wheel_radius_m <= 1, "wheel_radius_m", wheel_radius_m, "in [0.05, 1]");
  check(track_m >= 0.2 && track_m <= 3, "track_m", track_m, "in [0.2, 3]");
  check(wheelbase_m >= 0.2 && wheelbase_m <= 3, "wheelbase_m", wheelbase_m, "in [0.2, 3]");
  check(chassis_mass_kg >= 1 && chassis_mass_kg <= 2000, "chassis_mass_kg", chassis_mass_kg, "in [1, 2000]");
  check(payload_mass_kg >= 0 && payload_mass_kg <= 500, "payload_mass_kg", payload_mass_kg, "in [0, 500]");
  check(payload_height_m >= 0 && payload_height_m <= 2, "payload_height_m", payload_height_m, "in [0, 2]");
  check(wheel_mass_kg >= 0.1 && wheel_mass_kg <= 100, "wheel_mass_kg", wheel_mass_kg, "in [0.1, 100]");
  for (int i = 0; i < 3; ++i)
    check(chassis_size_m[i] > 0.05 && chassis_size_m[i] < 5, "chassis_size_m", chassis_size_m[i],
          "each in (0.05, 5)");
  check(wheel_friction >= 0 && wheel_friction <= 3, "wheel_friction", wheel_friction, "in [0, 3]");
  check(max_wheel_torque_nm > 0 && max_wheel_torque_nm <= 2000, "max_wheel_torque_nm",
        max_wheel_torque_nm, "in (0, 2000]");
  check(max_speed_mps > 0 && max_speed_mps <= 20, "max_speed_mps", max_speed_mps, "in (0, 20]");
  check(max_accel_mps2 > 0 && max_accel_mps2 <= 50, "max_accel_mps2", max_accel_mps2, "in (0, 50]");
  check(max_decel_mps2 > 0 && max_decel_mps2 <= 50, "max_decel_mps2", max_decel_mps2, "in (0, 50]");
  check(skid_track_factor >= 1 && skid_track_factor <= 4, "skid_track_factor", skid_track_factor, "in [1, 4]");
  check(cornering_saturation_rad > 0 && cornering_saturation_rad <= 1.5, "cornering_saturation_rad",
        cornering_saturation_rad, "in (0, 1.5]");
  check(footprint_m.x() > 0 && footprint_m.y() > 0, "footprint_m", footprint_m.minCoeff(), "positive");
}

void ProprioceptionSpec::Validate() const {
  auto check = [](bool ok, const std::string& key, double v, const std::string& rule) {
    common::Require(ok, key, v, "must be " + rule);
  };
  check(encoder_counts_per_rev >= 16 && encoder_counts_per_rev <= 1e6, "encoder_counts_per_rev",
        encoder_counts_per_rev, "in [16, 1e6]");
  check(gyro_noise_radps >= 0 && gyro_noise_radps <= 1, "gyro_noise_radps", gyro_noise_radps, "in [0, 1]");
  check(gyro_bias_max_radps >= 0 && gyro_bias_max_radps <= 1, "gyro_bias_max_radps", gyro_bias_max_radps,
        "in [0, 1]");
}

}  // namespace trail::specs
