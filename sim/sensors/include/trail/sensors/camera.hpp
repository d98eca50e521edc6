#pragma once
/// The simulated perspective camera: its mount on the robot and its ideal
/// pinhole projection. This is the renderer's own lens model, written apart
/// from the tracker's calibrated model (tracker/pinhole_camera.hpp) so that
/// a test can check one against the other.

#include <Eigen/Geometry>
#include <array>
#include <opencv2/core.hpp>

#include "trail/sensors/camera_effects.hpp"
#include "trail/specs/camera.hpp"
#include "trail/render/renderer.hpp"
#include "trail/tracker/pinhole_camera.hpp"

namespace trail::sensors {

using specs::CameraMount;
using specs::CameraSpec;
using specs::Intrinsics;
using specs::IntrinsicsOf;
using render::RenderedView;
using render::Renderer;



/// The calibration a robot would carry for this camera (what the bed writes
/// to camera.yaml): intrinsics, distortion, mount pose.
tracker::PinholeCamera CalibrationOf(const CameraSpec& spec);
/// A distortion-free calibration from intrinsics and the camera's pose on
/// the vehicle (the Kinects').
tracker::PinholeCamera CalibrationOf(const Intrinsics& k, const Eigen::Isometry3d& X_VC);

/// Pixel of p_C (camera coordinates); false behind the camera.
bool ProjectPinhole(const Intrinsics& k, const Eigen::Vector3d& p_C, Eigen::Vector2d* uv);

/// Motion blur of a pinhole view `bgr` (CV_8UC3, sRGB-encoded) with its
/// depth (CV_32F along the axis, 0 for the sky: infinitely far) while the
/// camera moves by X_C0_C1 (the camera frame at the shutter's close in the
/// frame at its open, when the view was rendered): each pixel averages, in
/// linear light, the image along the path its scene point travels (its
/// flow), sampled every 1.5 pixels of the longest flow (2 to 12 samples,
/// bilinear between pixels).
/// Exactly the view when the camera does not move.
cv::Mat MotionBlur(const cv::Mat& bgr, const cv::Mat& depth, const Intrinsics& k, const Eigen::Isometry3d& X_C0_C1);

/// The perspective camera as rendered: an ideal pinhole view when the spec
/// has no distortion; otherwise a wider pinhole view remapped through the
/// Brown-Conrady model (the sim's own inversion of it, written apart from
/// the tracker's and OpenCV's projections, which a test checks it against).
class PerspectiveCamera {
 public:
  explicit PerspectiveCamera(const CameraSpec& spec);
  /// The view at X_WC (camera frame in the world), at `exposure`; motion
  /// blurred when the camera moves by X_C0_C1 while the shutter is open.
  RenderedView Render(Renderer& renderer, const Eigen::Isometry3d& X_WC, double exposure, bool with_depth = false,
                      const Eigen::Isometry3d* X_C0_C1 = nullptr);
  const CameraSpec& spec() const { return spec_; }

 private:
  CameraSpec spec_;
  bool distorted_{false};
  Intrinsics canvas_;       // the pinhole view rendered
  // Output pixel -> canvas pixel in cv::remap's fixed point (bilinear:
  // integer pixel and 1/32 fraction; nearest: the rounded pixel).
  cv::Mat map_fixed_, map_fraction_, map_nearest_;
};

}  // namespace trail::sensors
