#pragma once
/// The downward fisheye stereo pair of Rasmussen et al. 2011 (their
/// omnidirectional rig): the lens model and the pair's mount and rate.

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "trail/specs/camera.hpp"

namespace trail::specs {

/// Lens models: r is the image radius (px) of a ray theta off the axis.
enum class LensModel {
  kEquidistant,    ///< r = f theta (the Fujinon FE185C046HA-1's design)
  kEquisolid,      ///< r = 2 f sin(theta / 2)
  kKannalaBrandt,  ///< r = f theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8) (OpenCV fisheye)
  kScaramuzza,     ///< OCamCalib: the ray of a pixel rho from the centre is (x, y, pol(rho))
};

std::string_view Name(LensModel model);

struct FisheyeLensSpec {
  LensModel model{LensModel::kEquidistant};
  int width{640}, height{480};
  /// Focal length (px) of the equidistant, equisolid and Kannala-Brandt
  /// models; with the default 190 px the 185-degree circle has a radius of
  /// 307 px: it spans the 640 px along travel, and the 480 px across cut it
  /// to ~145 degrees (Rasmussen et al. 2011: 180 x 145 degrees). In [20, 5000].
  double focal_px{190.0};
  /// Principal point (px); negative: the image centre.
  double cx{-1.0}, cy{-1.0};
  /// Rays farther off the axis than fov / 2 are not imaged (black). In [10, 270].
  double fov_deg{185.0};
  /// Kannala-Brandt distortion k1..k4.
  std::array<double, 4> kb{0, 0, 0, 0};
  /// Scaramuzza polynomial a0, a1, ... (a0 > 0: +z is the optical axis);
  /// empty: fitted to the equidistant lens of focal_px.
  std::vector<double> pol;

  void Validate() const;
  double CentreX() const { return cx < 0 ? 0.5 * (width - 1) : cx; }
  double CentreY() const { return cy < 0 ? 0.5 * (height - 1) : cy; }
};

struct FisheyeRigSpec {
  /// The pair is rendered in the loop only when enabled.
  bool enabled{false};
  FisheyeLensSpec lens;
  /// Midpoint of the two lenses in the vehicle frame (m).
  Eigen::Vector3d position_m{0.6, 0.0, 1.15};
  /// Distance between the lenses, across the robot (left at +y). In [0, 2].
  double baseline_m{0.2};
  /// Frame rate (Hz); must divide the physics rate. In (0, 100].
  double rate_hz{10.0};
  /// Edge of a cube face (px) the views are rendered into: 288 px give 144
  /// px per radian at a face's centre, 288 at its edges (the lens: 190
  /// radially everywhere). In [64, 2048].
  int cube_face_px{288};
  /// Clipping (m): beyond 60 m the lens sees only the last 6 px below its
  /// horizon, in haze.
  double near_m{0.05};
  double far_m{60.0};
  /// Both cameras' exposure, noise and processing (each its own controllers).
  CameraEffectsSpec effects;

  void Validate() const;
  /// Mount of the left (+y) or right camera: optical axis down, image x
  /// along travel, image y to the robot's right.
  Eigen::Isometry3d Mount(bool left) const;
};

}  // namespace trail::specs
