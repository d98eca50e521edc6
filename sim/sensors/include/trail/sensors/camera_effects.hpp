#pragma once
/// What a real camera does to the light the renderer computes, as separate
/// stages with their own parameters: exposure (fixed or automatic, the
/// automatic one lagging some frames behind the scene, so entering shade
/// under-exposes for a while as in Rasmussen et al. 2011's park run), vignetting,
/// Poisson-Gaussian sensor noise, clipping at full well, white balance
/// (fixed or grey-world automatic), gamma encoding, and optional motion
/// blur (MotionBlur in camera.hpp: it needs the camera's geometry).
///
/// The renderer already multiplies radiance by the frame's exposure and
/// clips at the sensor's full scale (its 8-bit sRGB output is the raw
/// sensor value); this stage decodes it to linear, adds the rest and
/// encodes the picture the robot's software sees.

#include <array>
#include <cstdint>
#include <deque>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "trail/specs/camera.hpp"

namespace trail::sensors {

using specs::CameraEffectsSpec;
using specs::ExposureSpec;


/// The camera's state from frame to frame (exposure and white balance
/// controllers, the noise stream). One per camera.
class CameraEffects {
 public:
  CameraEffects(const CameraEffectsSpec& spec, std::uint64_t seed);

  /// Exposure the renderer must use for the next frame.
  double exposure() const;
  /// Turns the renderer's raw frame (CV_8UC3, sRGB-encoded linear sensor
  /// values at exposure()) into the camera's picture and updates the
  /// controllers. Deterministic: the noise of frame n depends only on the
  /// seed and n.
  cv::Mat Apply(const cv::Mat& raw_bgr);

  /// Metered mean linear level of the last frame (lower two thirds), and
  /// the white-balance gains (r, g, b) in effect.
  double last_level() const { return last_level_; }
  const std::array<double, 3>& white_balance() const { return wb_; }
  long frames() const { return frame_; }

 private:
  CameraEffectsSpec spec_;
  std::uint64_t seed_;
  long frame_{0};
  double exposure_now_;
  std::deque<double> exposure_queue_;  // set, not yet in effect
  std::array<double, 3> wb_;
  double last_level_{0};
  cv::Mat vignette_;  // CV_32F, per pixel
  std::array<float, 256> decode_{};  // raw sRGB byte -> linear
  std::vector<std::uint8_t> encode_;  // linear level in 1/4096 -> output byte
  std::vector<float> sigma_;          // linear level in 1/4096 -> the noise's sigma this frame
};

}  // namespace trail::sensors
