#pragma once
/// What a real camera does to the light the renderer computes, as separate
/// stages with their own parameters: exposure (fixed or automatic, the
/// automatic one lagging some frames behind the scene, so entering shade
/// under-exposes for a while as in seed 001's park run), vignetting,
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

namespace trail::sim {

struct ExposureSpec {
  /// Fixed exposure, or automatic (metering the last frames).
  bool automatic{true};
  /// Scene radiance to sensor value: the fixed exposure, or where the
  /// automatic one starts. In (0, 100].
  double value{1.6};
  /// Mean linear sensor level the automatic exposure aims at (of the
  /// image's lower two thirds: the ground, not the sky): 18 % grey, the
  /// metering convention (the Freiburg forest photos average 0.13 there).
  /// In (0, 1).
  double target_level{0.18};
  /// Frames between an image and the exposure set from it taking effect
  /// (the camera's metering and register pipeline). In [0, 30].
  int delay_frames{2};
  /// Fraction of the log-exposure error corrected per frame. In (0, 1].
  double gain{0.5};
  /// Range of the automatic exposure (the slowest shutter and highest
  /// gain set the maximum: at night the image stays dark and noisy).
  /// 0 < min <= max <= 1000.
  double min{0.05};
  double max{25.0};
  /// The exposure the longest shutter reaches at unity gain; beyond it the
  /// camera adds analog gain, which amplifies shot and read noise alike
  /// (fewer photons make the same level). In (0, 1000].
  double max_shutter_exposure{3.0};
};

struct CameraEffectsSpec {
  ExposureSpec exposure;
  /// Illumination falloff to the image's corners: the lens passes
  /// 1 - vignetting r^2 of the light at relative radius r (1 at a corner).
  /// In [0, 0.9]. 0: none.
  double vignetting{0.25};
  /// Full-well capacity (electrons) at full scale: shot noise has variance
  /// g x / full_well for a linear level x in [0, 1] at analog gain g (read
  /// noise: g read_noise). In [100, 1e6]; 0 turns all sensor noise off.
  double full_well_electrons{8000};
  /// Read noise (standard deviation, fraction of full scale). In [0, 0.1].
  double read_noise{0.003};
  /// Automatic white balance (grey world along the warm-cool axis: red and
  /// blue gains move the red/blue ratio of the means towards that of
  /// daylit trail scenes, their product 1, lagging like the exposure), or
  /// fixed gains.
  bool auto_white_balance{true};
  /// Fixed white-balance gains (r, g, b), or where the automatic ones start.
  /// Each in [0.1, 10].
  std::array<double, 3> white_balance{1.0, 1.0, 1.0};
  /// Fraction of the white-balance error corrected per frame. In (0, 1].
  double white_balance_gain{0.3};
  /// Output encoding: y = x^(1 / gamma); 0 for the sRGB curve. In {0} or [1, 3].
  double gamma{0.0};
  /// Motion blur (perspective camera): each pixel averages the scene along
  /// the path its point travels in the image while the shutter is open.
  bool motion_blur{false};
  /// Shutter time (s) at exposure.max_shutter_exposure; shorter exposures
  /// shorten it in proportion (beyond, gain takes over). In (0, 0.5].
  double max_shutter_s{1.0 / 30.0};
  /// Shutter time (s) of a frame taken at `exposure`.
  double ShutterSeconds(double exposure) const;

  /// Throws std::invalid_argument naming <prefix>.<key> (the effects of the
  /// camera at `prefix`).
  void Validate(const std::string& prefix = "camera.effects") const;
};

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

}  // namespace trail::sim
