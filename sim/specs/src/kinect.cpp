#include "trail/common/angles.hpp"
#include "trail/specs/kinect.hpp"

#include <cmath>
#include <numbers>

#include "trail/common/validation.hpp"

namespace trail::specs {
namespace {
using common::kDeg;
}  // namespace

void KinectSpec::Validate() const {
  auto check = [](bool ok, const std::string& key, double v, const std::string& rule) {
    common::Require(ok, key, v, "must be " + rule);
  };
  common::Require(common::IsSafeName(name), "name", name, common::kSafeNameRule);
  check(position_m.allFinite() && position_m.z() > 0, "position_m.z", position_m.z(), "positive (above the ground)");
  check(yaw_deg >= -180 && yaw_deg <= 180, "yaw_deg", yaw_deg, "in [-180, 180]");
  check(pitch_deg >= -30 && pitch_deg <= 90, "pitch_deg", pitch_deg, "in [-30, 90]");
  check(width >= 16 && width <= 4096, "width", width, "in [16, 4096]");
  check(height >= 16 && height <= 4096, "height", height, "in [16, 4096]");
  check(hfov_deg >= 20 && hfov_deg <= 120, "hfov_deg", hfov_deg, "in [20, 120]");
  check(max_range_m > 0 && max_range_m <= 20, "max_range_m", max_range_m, "in (0, 20]");
  check(min_range_m > 0 && min_range_m < max_range_m, "min_range_m", min_range_m, "in (0, max_range_m)");
  check(baseline_m >= 0 && baseline_m <= 0.5, "baseline_m", baseline_m, "in [0, 0.5]");
  check(disparity_step_px >= 0 && disparity_step_px <= 1, "disparity_step_px", disparity_step_px, "in [0, 1]");
  check(noise_a_m >= 0 && noise_a_m <= 0.1, "noise_a_m", noise_a_m, "in [0, 0.1]");
  check(noise_b_per_m >= 0 && noise_b_per_m <= 0.1, "noise_b_per_m", noise_b_per_m, "in [0, 0.1]");
  check(noise_z0_m >= 0 && noise_z0_m <= 2, "noise_z0_m", noise_z0_m, "in [0, 2]");
  check(noise_angle_m >= 0 && noise_angle_m <= 0.01, "noise_angle_m", noise_angle_m, "in [0, 0.01]");
  check(washout_half_irradiance > 0 && washout_half_irradiance <= 10, "washout_half_irradiance",
        washout_half_irradiance, "in (0, 10]");
  check(washout_steepness >= 0.5 && washout_steepness <= 10, "washout_steepness", washout_steepness, "in [0.5, 10]");
  check(interference_dropout >= 0 && interference_dropout <= 1, "interference_dropout", interference_dropout,
        "in [0, 1]");
  check(interference_noise_gain >= 1 && interference_noise_gain <= 10, "interference_noise_gain",
        interference_noise_gain, "in [1, 10]");
  check(rate_hz > 0 && rate_hz <= 100, "rate_hz", rate_hz, "in (0, 100]");
  common::Within("effects", [&] { effects.Validate(); });
}

Intrinsics KinectSpec::intrinsics() const {
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = 0.5 * width / std::tan(0.5 * hfov_deg * kDeg);
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

Eigen::Isometry3d KinectSpec::Mount() const {
  // Looking ahead: camera z = vehicle x, camera x = -y, camera y = -z; then
  // tilted down about the camera's x and yawed about the vehicle's z.
  Eigen::Matrix3d ahead;
  ahead << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix() * ahead *
               Eigen::AngleAxisd(-pitch_deg * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X.translation() = position_m;
  return X;
}

KinectSpec KinectLeft() { return KinectSpec{}; }

KinectSpec KinectRight() {
  KinectSpec s;
  s.name = "kinect_right";
  s.position_m.y() = -s.position_m.y();
  s.yaw_deg = -s.yaw_deg;
  return s;
}

}  // namespace trail::specs
