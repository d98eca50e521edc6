#pragma once
/// A Kinect-style RGB-D camera (the Kinect tracker's pair): mount, view,
/// range and the depth stages' parameters.

#include <Eigen/Geometry>
#include <string>

#include "trail/specs/camera.hpp"

namespace trail::specs {

struct KinectSpec {
  std::string name{"kinect_left"};
  /// Lens position in the vehicle frame (m).
  Eigen::Vector3d position_m{0.35, 0.1, 1.2};
  /// Yaw left of straight ahead and tilt below the horizon (deg); yaw in
  /// [-180, 180], pitch in [-30, 90].
  double yaw_deg{30.0};
  double pitch_deg{45.0};
  /// Image size: the Kinect delivers 640x480; the Kinect paper recorded both
  /// images downsampled to 320x240 (and used depth at 160x120), so that is
  /// the default. In [16, 4096].
  int width{320}, height{240};
  /// Horizontal field of view (deg), square pixels. In [20, 120].
  double hfov_deg{57.0};
  /// Depth range (m): 0 < min < max <= 20.
  double min_range_m{0.5};
  double max_range_m{4.5};
  /// IR projector to IR camera (m, along the image's +x). In [0, 0.5].
  double baseline_m{0.075};
  /// Disparity resolution (px); 0: no quantisation. In [0, 1].
  double disparity_step_px{0.125};
  /// Axial noise: sigma = a + b (z - z0)^2 + c / sqrt(z) theta^2 / (pi/2 - theta)^2.
  double noise_a_m{0.0012};
  double noise_b_per_m{0.0019};
  double noise_z0_m{0.4};
  double noise_angle_m{0.0001};
  /// Near-infrared irradiance (1: clear noon sun on a facing surface) at
  /// which half the pixels lose their depth, and the curve's steepness.
  /// E50 in (0, 10], steepness in [0.5, 10].
  double washout_half_irradiance{0.08};
  double washout_steepness{2.0};
  /// Where the other Kinect's pattern also lands: this fraction of pixels
  /// drops out, and the noise of the rest is multiplied. Each in [0, 1] and [1, 10].
  double interference_dropout{0.15};
  double interference_noise_gain{3.0};
  /// Frame rate (Hz); must divide the physics rate. In (0, 100].
  double rate_hz{10.0};
  /// Colour image: exposure, noise, white balance.
  CameraEffectsSpec effects;

  void Validate() const;
  Intrinsics intrinsics() const;
  /// Pose of the camera (OpenCV frame) in the vehicle frame.
  Eigen::Isometry3d Mount() const;
};

/// The Kinect paper's pair: left (+y, yawed +30 deg) and right.
KinectSpec KinectLeft();

KinectSpec KinectRight();

}  // namespace trail::specs
