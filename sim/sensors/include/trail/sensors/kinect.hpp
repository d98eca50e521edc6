#pragma once
/// Kinect-style RGB-D cameras as on the Kinect paper's robot: two, 1.2 m up, yawed
/// 30 degrees out and tilted 45 degrees down, 57-degree colour and depth
/// views, the depth registered to the colour image.
///
/// Depth is the renderer's exact depth, then, as separate stages:
///   range limits (0.5-4.5 m; outside reads 0, "no return");
///   shadows of the IR projector (7.5 cm beside the IR camera): pixels the
///   projector's pattern cannot reach read 0, found by warping each row into
///   the projector's view (geometry outside the image is not considered);
///   sunlight wash-out: the chance a pixel keeps its depth falls with the
///   near-infrared irradiance on its surface, 1 / (1 + (E / E50)^k), so none
///   survive in direct sun, all at night, some in shade and twilight;
///   interference where the other Kinect's pattern lands too: dropouts and
///   triple noise;
///   axial noise growing with range and incidence (Nguyen et al. 2012:
///   sigma = 0.0012 + 0.0019 (z - 0.4)^2 + 0.0001 / sqrt(z) theta^2 /
///   (pi/2 - theta)^2 m);
///   disparity quantisation (1/8 px of f b / z, so the step grows as z^2).
/// Each stage draws from the sensor's own counter-based stream.

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "trail/sensors/camera.hpp"
#include "trail/sensors/camera_effects.hpp"
#include "trail/render/renderer.hpp"
#include "trail/specs/kinect.hpp"
#include "trail/tracker/pinhole_camera.hpp"

namespace trail::sensors {

using render::RenderedView;
using render::Renderer;
using specs::KinectLeft;
using specs::KinectRight;
using specs::KinectSpec;


/// The calibration the robot gets for a Kinect (its registered colour and
/// depth view, no distortion), as the sim writes it to <name>.yaml.
tracker::PinholeCamera CalibrationOf(const KinectSpec& spec);

struct KinectFrame {
  cv::Mat bgr;          ///< colour picture (after the camera effects)
  cv::Mat depth;        ///< CV_32F metres along the optical axis, 0 = no return
  cv::Mat truth_depth;  ///< CV_32F the renderer's exact depth (0: sky)
  cv::Mat trail_mask;   ///< CV_8UC1 ground truth
  /// Fraction of pixels with a true surface in range that kept their depth.
  double valid_fraction{0};
};

class Kinect {
 public:
  Kinect(const KinectSpec& spec, std::uint64_t seed);
  /// One frame from the vehicle pose X_WV. `other` (may be null) is the
  /// other Kinect of the pair and its pose, for the interference.
  KinectFrame Capture(Renderer& renderer, const Eigen::Isometry3d& X_WV, const Kinect* other = nullptr);
  /// Frames of several Kinects at one vehicle pose (the pair, when both are
  /// due), each as Capture gives it, their views drawn in one batch
  /// (Renderer::Render of several views). `others[i]` is kinects[i]'s
  /// partner for the interference (may be null).
  static std::vector<KinectFrame> CaptureTogether(Renderer& renderer, const Eigen::Isometry3d& X_WV,
                                                  const std::vector<Kinect*>& kinects,
                                                  const std::vector<const Kinect*>& others);
  const KinectSpec& spec() const { return spec_; }
  /// The colour camera's exposure now (for the next frame).
  double exposure() const { return effects_.exposure(); }

  /// The depth stages alone, on an exact depth image and its near-infrared
  /// irradiance (CV_8UC1, 127 = 1), as Capture applies them. `other_X_CO`
  /// is the other Kinect's camera in this one's frame (null: none).
  cv::Mat MeasureDepth(const cv::Mat& truth_depth, const cv::Mat& sun_ir, const Eigen::Isometry3d* other_X_CO,
                       const KinectSpec* other_spec);

 private:
  // The depth stages and camera effects on this Kinect's rendered view.
  KinectFrame Measure(const RenderedView& view, const Kinect* other);

  KinectSpec spec_;
  std::uint64_t seed_;
  long frame_{0};
  CameraEffects effects_;
};

}  // namespace trail::sensors
