#pragma once
/// A calibrated perspective camera as the robot knows it: OpenCV intrinsics
/// with Brown-Conrady distortion and the camera's pose on the vehicle, read
/// from a calibration file (OpenCV FileStorage YAML or JSON).
///
/// Frames: camera C is OpenCV's (x right, y down, z forward); vehicle V has
/// x forward, y left, z up, its origin on the ground under the robot's centre.

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace trail::tracker {

struct PinholeCamera {
  /// Image size (px).
  int width{640}, height{480};
  /// Focal lengths and principal point (px).
  double fx{554.3}, fy{554.3}, cx{319.5}, cy{239.5};
  /// Distortion (k1, k2, p1, p2, k3), OpenCV's order.
  cv::Vec<double, 5> distortion{0, 0, 0, 0, 0};
  /// Pose of the camera in the vehicle frame.
  Eigen::Isometry3d X_VC{Eigen::Isometry3d::Identity()};

  /// Reads a calibration file with keys image_width, image_height,
  /// camera_matrix (3x3), distortion_coefficients (5x1 or 1x5) and
  /// T_vehicle_camera (4x4). Throws common::InputError naming the file and key.
  static PinholeCamera Load(const std::string& path);
  /// Writes the same keys (atomically: temporary file, then rename).
  void Save(const std::string& path) const;

  /// Pixel of a point in camera coordinates (distortion applied); nullopt
  /// behind the camera.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_C) const;
  /// Unit ray in camera coordinates through pixel (u, v) (distortion removed).
  Eigen::Vector3d Ray(const Eigen::Vector2d& uv) const;
  /// Where the ray through (u, v) meets the vehicle's ground plane z = 0, in
  /// vehicle coordinates; nullopt if it points at or above the horizon.
  std::optional<Eigen::Vector3d> GroundPoint(const Eigen::Vector2d& uv) const;
};

}  // namespace trail::tracker
