#include "trail/robot/measurements.hpp"

#include <cmath>
#include <numbers>

namespace trail::robot {

tracker::PlanarMotion MotionBetween(const OdometryPose& from, const OdometryPose& to) {
  const double c = std::cos(from.yaw_rad), s = std::sin(from.yaw_rad);
  const double dx = to.x_m - from.x_m, dy = to.y_m - from.y_m;
  return {c * dx + s * dy, -s * dx + c * dy, std::remainder(to.yaw_rad - from.yaw_rad, 2 * std::numbers::pi)};
}

}  // namespace trail::robot
