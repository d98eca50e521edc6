#pragma once
/// A calibrated fisheye camera as the robot knows it (Rasmussen et al. 2011's
/// omnidirectional lenses): read from a calibration file, with either of
/// the two models such files carry —
///   kannala_brandt (OpenCV fisheye): theta_d = theta (1 + k1 theta^2 +
///     k2 theta^4 + k3 theta^6 + k4 theta^8), r = f theta_d; equidistant
///     lenses are k = 0;
///   scaramuzza (OCamCalib): the ray of the pixel rho from (xc, yc) is
///     (x, y, pol(rho)); projection through invpol, rho as a polynomial
///     of theta (the angle off the axis), as OCamCalib projects.
/// Projection works for rays beyond 90 degrees off the axis.
///
/// Frames: camera C is OpenCV's (x right, y down, z the optical axis).

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace trail::tracker {

struct FisheyeModel {
  enum class Kind { kKannalaBrandt, kScaramuzza };
  Kind kind{Kind::kKannalaBrandt};
  int width{640}, height{480};
  double fov_deg{185};
  // Kannala-Brandt.
  double fx{190}, fy{190}, cx{319.5}, cy{239.5};
  double k[4]{0, 0, 0, 0};
  // Scaramuzza: centre and affine [[c, d], [e, 1]], pol and invpol.
  double xc{319.5}, yc{239.5}, c{1}, d{0}, e{0};
  std::vector<double> pol, invpol;
  Eigen::Isometry3d X_VC{Eigen::Isometry3d::Identity()};

  /// Reads the file the bed writes (OpenCV FileStorage YAML): key `model`
  /// (equidistant, equisolid, kannala_brandt: the Kannala-Brandt keys
  /// camera_matrix and distortion_coefficients are used; scaramuzza: the
  /// `scaramuzza` map), image_width, image_height, fov_deg,
  /// T_vehicle_camera. Throws common::InputError naming the file and key.
  static FisheyeModel Load(const std::string& path);

  /// Pixel of a point in camera coordinates; nullopt outside the field of view.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_C) const;
  /// Unit ray through pixel (u, v); nullopt outside the field of view.
  std::optional<Eigen::Vector3d> Ray(const Eigen::Vector2d& uv) const;
};

}  // namespace trail::tracker
