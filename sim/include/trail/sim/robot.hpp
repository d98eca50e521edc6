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

namespace trail::sim {

struct RobotSpec {
  /// Wheel radius (m). In [0.05, 1].
  double wheel_radius_m{0.26};
  /// Distance between left and right wheel centres (m). In [0.2, 3].
  double track_m{0.62};
  /// Distance between front and rear axles (m). In [0.2, 3].
  double wheelbase_m{0.6};
  /// Mass of the chassis without payload (kg): the two powerbases and
  /// their batteries, their centre of mass at axle height. In [1, 2000].
  double chassis_mass_kg{100.0};
  /// Payload (kg): seed 001's rig carries a mast with the fisheye pair at
  /// 1.15 m, a SICK, a Hokuyo and a laptop. In [0, 500].
  double payload_mass_kg{25.0};
  /// Height (m) of the payload's centre of mass above the axles (the
  /// payload taken as a 0.4 m cube about it for its inertia). In [0, 2].
  double payload_height_m{0.35};
  /// Mass of one wheel (kg). In [0.1, 100].
  double wheel_mass_kg{5.0};
  /// Chassis box length, width, height (m).
  Eigen::Vector3d chassis_size_m{1.0, 0.5, 0.3};
  /// Tyre factor on the ground's friction: each wheel's friction is this
  /// times the friction coefficient of the surface under it (worlds::
  /// FrictionOf: asphalt 0.9 ... mud 0.3, snow 0.25), and its rolling
  /// resistance the surface's. In [0, 3].
  double wheel_friction{1.0};
  /// Largest motor torque per wheel (N m). In (0, 2000].
  double max_wheel_torque_nm{120.0};
  /// Top speed (m/s). In (0, 20].
  double max_speed_mps{8.0};
  /// Acceleration and deceleration limits (m/s^2) of the wheel-speed ramp.
  double max_accel_mps2{2.0};
  double max_decel_mps2{4.0};
  /// Turn rate (v, omega) -> wheel speeds uses this effective track (m) =
  /// track_m * skid_track_factor, since a skid-steer robot slips sideways
  /// when it turns (1.5-2 on loose ground: Mandow et al. 2007). In [1, 4].
  double skid_track_factor{1.6};
  /// Slip angle (rad) at which a tyre's side force reaches the ground's
  /// friction limit; below it the force grows in proportion (6 degrees:
  /// off-road rubber tyres on firm soil). In (0, 1.5].
  double cornering_saturation_rad{0.1};
  /// Outline of the robot on the ground (m): length and width.
  Eigen::Vector2d footprint_m{1.1, 0.76};

  void Validate() const;
};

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

}  // namespace trail::sim
