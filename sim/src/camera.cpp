#include "trail/sim/camera.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace trail::sim {

void CameraSpec::Validate() const {
  auto check = [](bool ok, const char* key, double v, const char* rule) {
    if (!ok)
      throw std::invalid_argument(std::string("camera.") + key + " = " + std::to_string(v) +
                                  " is invalid: must be " + rule);
  };
  check(width >= 16 && width <= 4096, "width", width, "in [16, 4096]");
  check(height >= 16 && height <= 4096, "height", height, "in [16, 4096]");
  check(hfov_deg >= 10 && hfov_deg <= 150, "hfov_deg", hfov_deg, "in [10, 150]");
  check(pitch_deg >= -30 && pitch_deg <= 89, "pitch_deg", pitch_deg, "in [-30, 89]");
  check(rate_hz > 0 && rate_hz <= 100, "rate_hz", rate_hz, "in (0, 100]");
  check(near_m > 0 && near_m < far_m, "near_m", near_m, "positive and below far_m");
  check(far_m > near_m && far_m <= 5000, "far_m", far_m, "above near_m and at most 5000");
  check(position_m.allFinite() && position_m.z() > 0, "position_m.z", position_m.z(),
        "positive (above the ground)");
  effects.Validate();
}

Intrinsics IntrinsicsOf(const CameraSpec& spec) {
  Intrinsics k;
  k.width = spec.width;
  k.height = spec.height;
  k.fx = k.fy = 0.5 * spec.width / std::tan(0.5 * spec.hfov_deg * std::numbers::pi / 180.0);
  k.cx = 0.5 * (spec.width - 1);
  k.cy = 0.5 * (spec.height - 1);
  return k;
}

Eigen::Isometry3d CameraMount(const CameraSpec& spec) {
  // Camera axes in the vehicle frame before tilting: x_C = -y_V (right),
  // y_C = -z_V (down), z_C = x_V (forward).
  Eigen::Matrix3d level;
  level.col(0) = Eigen::Vector3d(0, -1, 0);
  level.col(1) = Eigen::Vector3d(0, 0, -1);
  level.col(2) = Eigen::Vector3d(1, 0, 0);
  // Tilting down is a rotation about the vehicle's y axis (nose down = +).
  const double pitch = spec.pitch_deg * std::numbers::pi / 180.0;
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Eigen::Isometry3d X_VC = Eigen::Isometry3d::Identity();
  X_VC.linear() = tilt * level;
  X_VC.translation() = spec.position_m;
  return X_VC;
}

tracker::PinholeCamera CalibrationOf(const CameraSpec& spec) {
  const Intrinsics k = IntrinsicsOf(spec);
  tracker::PinholeCamera cam;
  cam.width = k.width;
  cam.height = k.height;
  cam.fx = k.fx;
  cam.fy = k.fy;
  cam.cx = k.cx;
  cam.cy = k.cy;
  cam.X_VC = CameraMount(spec);
  return cam;
}

bool ProjectPinhole(const Intrinsics& k, const Eigen::Vector3d& p_C, Eigen::Vector2d* uv) {
  if (p_C.z() <= 1e-9) return false;
  *uv = {k.fx * p_C.x() / p_C.z() + k.cx, k.fy * p_C.y() / p_C.z() + k.cy};
  return true;
}

}  // namespace trail::sim
