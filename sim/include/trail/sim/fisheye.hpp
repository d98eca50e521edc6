#pragma once
/// The simulated fisheye cameras of seed 001: two 185-degree lenses at
/// 1.15 m pointing straight down, 0.2 m apart across the robot, the long
/// image axis along travel, 640x480. Each view is rendered as the faces of
/// a cube around the lens (only the parts of each face the lens images),
/// then remapped through the lens model.
///
/// The lens mappings here are the renderer's own; the tracker has its own
/// reading of the calibration file this writes (tracker/fisheye_camera),
/// and a test checks one against the other.

#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "trail/sim/camera_effects.hpp"
#include "trail/sim/renderer.hpp"

namespace trail::sim {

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
  /// to ~145 degrees (seed 001: 180 x 145 degrees). In [20, 5000].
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

  void Validate(const std::string& key = "fisheye.lens") const;
  double CentreX() const { return cx < 0 ? 0.5 * (width - 1) : cx; }
  double CentreY() const { return cy < 0 ? 0.5 * (height - 1) : cy; }
};

/// Ray (unit, camera frame: x right, y down, z the optical axis) of pixel
/// (u, v); false when the pixel lies outside the lens' field of view.
bool FisheyeRay(const FisheyeLensSpec& lens, double u, double v, Eigen::Vector3d* ray);
/// Pixel of a point p_C in the camera frame (any direction, behind the
/// lens plane too); false outside the field of view.
bool FisheyeProject(const FisheyeLensSpec& lens, const Eigen::Vector3d& p_C, Eigen::Vector2d* uv);
/// The Scaramuzza polynomial of an equidistant lens of `focal_px` over the
/// radii up to `rho_max` (least squares, degree `degree`).
std::vector<double> FitScaramuzza(double focal_px, double rho_max, int degree = 6);

/// Writes the lens' calibration as a robot would carry it: OpenCV YAML
/// (cv::FileStorage) with model, image size, and per model: camera_matrix
/// and distortion_coefficients (Kannala-Brandt k1..k4; the equidistant lens
/// is k = 0, the equisolid one a fit), the Scaramuzza pol / invpol / centre /
/// affine (c, d, e), fov_deg, and the mount T_vehicle_camera (4x4, camera in
/// vehicle), as the pinhole calibration names it.
void SaveFisheyeCalibration(const FisheyeLensSpec& lens, const Eigen::Isometry3d& X_VC, const std::string& path);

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

/// Renders one fisheye lens through a cube of pinhole views and a remap.
class FisheyeCamera {
 public:
  explicit FisheyeCamera(const FisheyeLensSpec& lens, int cube_face_px = 288);
  /// View at X_WC (camera frame in the world): colour (raw sensor, as
  /// Renderer::Render) and trail mask, black outside the lens' circle; with
  /// depth, `depth` holds each pixel's range along its ray (m, 0: sky or
  /// outside the circle).
  RenderedView Render(Renderer& renderer, const Eigen::Isometry3d& X_WC, double near_m, double far_m,
                      double exposure, bool with_depth = false);
  /// Render in two halves: the cube faces (on the renderer's thread; the
  /// atlas, faces stacked, depth along each face's axis) and the remap to
  /// the lens (CPU only, const: may run on another thread meanwhile).
  RenderedView RenderFaces(Renderer& renderer, const Eigen::Isometry3d& X_WC, double near_m, double far_m,
                           double exposure, bool with_depth = false) const;
  /// The atlases of this lens at several poses of one moment (a stereo
  /// pair), each exposed as given, drawn in one batch (Renderer::Render of
  /// several views).
  std::vector<RenderedView> RenderFaces(Renderer& renderer, const std::vector<Eigen::Isometry3d>& X_WC, double near_m,
                                        double far_m, const std::vector<double>& exposure,
                                        bool with_depth = false) const;
  RenderedView Remap(const RenderedView& atlas) const;
  /// Pixels of the cube faces rendered per view (a measure of the work).
  long face_pixels() const;
  /// Which pixels the lens images (CV_8UC1, 255 inside its field of view).
  const cv::Mat& valid_mask() const { return valid_; }

 private:
  struct Face {
    Eigen::Matrix3d R_CF;  // face camera in the lens camera frame
    Intrinsics k;          // of the cropped face
    int atlas_row{0};
  };
  FisheyeLensSpec lens_;
  std::vector<Face> faces_;
  // Fisheye pixel -> atlas pixel in cv::remap's fixed point: integer pixel
  // and 1/32 fraction for the bilinear lookups, the rounded pixel for the nearest.
  cv::Mat map_fixed_, map_fraction_, map_nearest_;
  cv::Mat valid_;
  int atlas_width_{0}, atlas_height_{0};
  cv::Mat range_scale_;  // atlas pixel: range along its ray per depth along its face's axis
};

}  // namespace trail::sim
