#pragma once
/// A planar laser scanner: mount, sweep, range, rate and noise, with the
/// presets of the SICK LMS 291 and the Hokuyo URG-04LX.

#include <Eigen/Core>
#include <string>

namespace trail::specs {

struct LidarSpec {
  /// Name in reports and file names.
  std::string name{"sick"};
  /// Scan origin in the vehicle frame (m): x forward, y left, z up from the
  /// ground under the robot's centre.
  Eigen::Vector3d position_m{0.55, 0.0, 0.5};
  /// Orientation of the scanner: roll about x, then pitch about y (positive
  /// tilts the scan plane down), then yaw about z (deg); each in [-180, 180].
  /// Beams sweep the scanner's x-y plane counter-clockwise from -fov/2; a
  /// roll of 90 deg makes the sweep sagittal (positive angles upwards).
  double roll_deg{0}, pitch_deg{0}, yaw_deg{0};
  /// Field of view and angular step (deg). fov in (0, 360], step in [0.01, 10].
  double fov_deg{180.0};
  double step_deg{1.0};
  /// Shortest and longest range (m): returns nearer than min read 0 (the
  /// devices' error code), no return reads max. 0 <= min < max <= 100.
  double min_range_m{0.05};
  double max_range_m{8.0};
  /// Scans per second; must divide the physics rate. In (0, 200].
  double rate_hz{75.0};
  /// Range noise: Gaussian with sigma = max(noise_sigma_m, noise_fraction *
  /// range). noise_sigma_m in [0, 1], noise_fraction in [0, 0.2].
  double noise_sigma_m{0.01};
  double noise_fraction{0.0};
  /// Ranges are reported in steps of this (m). In [0, 0.1]; 0: exact.
  double resolution_m{0.001};
  /// Full-angle beam divergence (mrad). In [0, 50]. 0: one ray per beam;
  /// otherwise five rays across the beam's footprint and the first echo.
  double beam_divergence_mrad{0.0};

  int beams() const;
  /// Throws common::ValidationError naming the key (relative: "rate_hz").
  void Validate() const;
};

/// SICK LMS 291 as on the robot of Rasmussen et al. 2009: horizontal, 0.5 m high at the front,
/// 180 deg at 1 deg, 8 m (mm mode), ~1 cm noise, 75 Hz, 4.4 mrad divergence.
LidarSpec SickLms291();

/// Hokuyo URG-04LX in a sagittal mount at the front: 240 deg at 0.36 deg,
/// 4 m, 10 Hz, 1 cm or 1 % noise.
LidarSpec HokuyoUrg04lx();

}  // namespace trail::specs
