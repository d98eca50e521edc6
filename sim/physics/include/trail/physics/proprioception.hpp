#pragma once
/// The robot's own motion sensing: wheel encoders integrated into skid-steer
/// odometry (which drifts with slip, as on the real robot) and a yaw-rate
/// gyro with a constant bias and white noise. Each sensor is a function of
/// the true state and its own random stream.

#include <array>
#include <cstdint>

#include "trail/physics/robot.hpp"
#include "trail/common/random.hpp"
#include "trail/specs/proprioception.hpp"

namespace trail::physics {

using specs::ProprioceptionSpec;

/// Planar pose (m, m, rad) in the odometry frame (the start pose).
struct Pose2 {
  double x{0}, y{0}, yaw{0};
};

/// Dead reckoning from the four wheel encoders: each side's mean wheel
/// travel gives v and omega through the robot's effective track (track_m x
/// skid_track_factor), integrated at the midpoint heading.
class Odometry {
 public:
  Odometry(const RobotSpec& robot, const ProprioceptionSpec& spec, const Pose2& start);
  /// Takes the encoder angles (rad; FL, FR, RL, RR) of the latest step.
  void Update(const std::array<double, 4>& wheel_angles_rad);
  const Pose2& pose() const { return pose_; }
  /// Distance (m) travelled by the robot's centre by these counts.
  double distance_m() const { return distance_; }

 private:
  double Quantise(double angle) const;
  RobotSpec robot_;
  double rad_per_count_;
  std::array<double, 4> last_{};
  bool first_{true};
  Pose2 pose_;
  double distance_{0};
};

/// A yaw-rate gyro.
class Gyro {
 public:
  Gyro(const ProprioceptionSpec& spec, std::uint64_t seed);
  /// A reading of the true yaw rate (rad/s).
  double Read(double true_yaw_rate_radps);
  double bias_radps() const { return bias_; }

 private:
  common::Rng rng_;
  double noise_, bias_;
};

}  // namespace trail::physics
