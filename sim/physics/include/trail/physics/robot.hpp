#pragma once
/// Bullet model of a Segway RMP 400: a chassis box on four driven wheels,
/// each on a motorised hinge, skid-steered on a btHeightfieldTerrainShape
/// built from the same heightfield the renderer draws. The chassis body
/// carries the payload (mast, cameras, lidars, computer): its centre of
/// mass and inertia are the box's and the payload's together.

#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <optional>

#include "trail/worlds/world.hpp"
#include "trail/specs/robot.hpp"

namespace trail::physics {

using specs::RobotSpec;

/// The physics of one run: the terrain and the robot on it, stepped at a
/// fixed rate with one Bullet sub-step per call.
class Physics {
 public:
  /// Builds the Bullet world from `world`'s heightfield and its solids near
  /// the trail (trunks, rocks, logs, the bridge) and places the robot
  /// with its centre over `start` (x, y), heading `yaw` (rad), just above
  /// the local ground. The world must outlive the physics.
  Physics(const worlds::World& world, const RobotSpec& robot, const Eigen::Vector2d& start,
          double yaw, double rate_hz);
  ~Physics();
  Physics(const Physics&) = delete;
  Physics& operator=(const Physics&) = delete;

  /// Sets the commanded forward speed (m/s) and turn rate (rad/s).
  void SetCommand(double v_mps, double omega_radps);
  /// Sets the left and right wheel surface speeds (m/s) directly.
  void SetWheelSpeeds(double left_mps, double right_mps);
  /// Advances one fixed step of 1 / rate_hz.
  void Step();

  /// Pose of the vehicle frame V (x forward, y left, z up, origin on the
  /// ground under the chassis centre) in the world.
  Eigen::Isometry3d VehiclePose() const;
  /// Index (in World::solids()) of a solid the robot has run into: one its
  /// chassis touches (a trunk, rock, log, railing), or one a wheel meets
  /// higher than half its radius above its bottom (too high to roll over).
  /// Wheels rolling over a branch or a low rock do not count.
  std::optional<int> ChassisContact() const;
  /// Distance (m) from `from` to the first static collider (terrain or a
  /// solid; the robot itself is not seen) on the segment to `to`, if any:
  /// Bullet's own rayTest on the physics geometry.
  std::optional<double> CastRay(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const;
  /// Linear velocity (m/s) of the chassis in the world frame.
  Eigen::Vector3d Velocity() const;
  /// Yaw rate (rad/s) about the world's z axis.
  double YawRate() const;
  /// The surface under each wheel (FL, FR, RL, RR) as of the last step.
  std::array<worlds::Surface, 4> WheelSurfaces() const;
  /// Angle (rad) of each wheel as its encoder reads it: FL, FR, RL, RR.
  std::array<double, 4> WheelAngles() const;
  double time() const { return time_; }
  double step_size() const { return dt_; }
  const RobotSpec& spec() const { return spec_; }

 private:
  void UpdateWheelSurfaces();
  void SetWheelContactLimits();
  void MeasureWheelLoads();
  const worlds::World& world_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RobotSpec spec_;
  double dt_;
  double time_{0};
  long steps_{0};
};

}  // namespace trail::physics
