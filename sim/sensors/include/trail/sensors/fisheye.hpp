#pragma once
/// The simulated fisheye cameras of Rasmussen et al. 2011: two 185-degree lenses at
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

#include "trail/sensors/camera_effects.hpp"
#include "trail/render/renderer.hpp"
#include "trail/specs/fisheye.hpp"

namespace trail::sensors {

using render::RenderedView;
using render::Renderer;
using specs::FisheyeLensSpec;
using specs::Intrinsics;
using specs::FisheyeRigSpec;
using specs::LensModel;


/// Ray (unit, camera frame: x right, y down, z the optical axis) of pixel
/// (u, v); false when the pixel lies outside the lens' field of view.
bool FisheyeRay(const FisheyeLensSpec& lens, double u, double v, Eigen::Vector3d* ray);
/// Pixel of a point p_C in the camera frame (any direction, behind the
/// lens plane too); false outside the field of view.
bool FisheyeProject(const FisheyeLensSpec& lens, const Eigen::Vector3d& p_C, Eigen::Vector2d* uv);
/// The Scaramuzza polynomial of an equidistant lens of `focal_px` over the
/// radii up to `rho_max` (least squares, degree `degree`).
std::vector<double> FitScaramuzza(double focal_px, double rho_max, int degree = 6);
/// The lens as its calibration describes it: a Scaramuzza lens given no
/// polynomial gets the one fitted to the equidistant lens of its focal
/// length over its field of view.
FisheyeLensSpec CalibratedLens(const FisheyeLensSpec& lens);

/// Writes the lens' calibration as a robot would carry it: OpenCV YAML
/// (cv::FileStorage) with model, image size, and per model: camera_matrix
/// and distortion_coefficients (Kannala-Brandt k1..k4; the equidistant lens
/// is k = 0, the equisolid one a fit), the Scaramuzza pol / invpol / centre /
/// affine (c, d, e), fov_deg, and the mount T_vehicle_camera (4x4, camera in
/// vehicle), as the pinhole calibration names it.
void SaveFisheyeCalibration(const FisheyeLensSpec& lens, const Eigen::Isometry3d& X_VC, const std::string& path);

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

}  // namespace trail::sensors
