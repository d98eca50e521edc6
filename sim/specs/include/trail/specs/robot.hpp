#pragma once
/// The Segway RMP 400 as the physics builds it: size, masses, wheels,
/// motors and the command limits.

#include <Eigen/Core>

namespace trail::specs {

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
  /// Payload (kg): the arc tracker's rig carries a mast with the fisheye pair at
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

}  // namespace trail::specs
