#pragma once
/// Colour textons of Rasmussen et al. 2009 (II-A): CIE-Lab pixels, saturated pixels set
/// aside, k-means over the rest for one of three feature sets (cues).

#include <array>
#include <opencv2/core.hpp>
#include <string_view>

namespace trail::tracker {

/// Feature set used for clustering: all of Lab, chroma only, lightness only.
enum class Cue { kLab = 0, kAb = 1, kL = 2 };
inline constexpr int kCueCount = 3;
/// "LAB", "AB" or "L".
std::string_view CueName(Cue cue);

struct TextonOptions {
  /// Number of k-means clusters; the label count is k + 2 (Rasmussen et al. 2009: k = 8).
  /// In [2, 32].
  int k{8};
  /// A pixel whose brightest channel is at or above this 8-bit value is
  /// over-saturated (label k + 1). In [1, 255].
  int over_saturated{250};
  /// A pixel whose brightest channel is at or below this 8-bit value is
  /// under-saturated (label k). In [0, 254], below over_saturated.
  int under_saturated{6};
  /// k-means iterations per frame, at most. >= 1.
  int max_iterations{10};
  /// k-means stops when no centre moves more than this (Lab units). > 0.
  double epsilon{0.2};

  /// Throws std::invalid_argument naming the key and the rule.
  void Validate() const;
};

/// An image converted for clustering: CIE-Lab float pixels and the
/// saturation class of each pixel (0 valid, 1 under, 2 over).
struct LabImage {
  cv::Mat lab;         ///< CV_32FC3, L in [0, 100], a and b in about [-128, 127]
  cv::Mat saturation;  ///< CV_8UC1
};

/// Converts an 8-bit BGR image (already at processing size) to Lab and marks
/// its saturated pixels.
LabImage ToLab(const cv::Mat& bgr, const TextonOptions& options);

/// k-means labelling, warm-started from the previous call's centres for each
/// cue (a trail sequence changes little from frame to frame). Deterministic:
/// cold starts use k-means++ seeding from a fixed per-instance seed.
class Textonizer {
 public:
  explicit Textonizer(TextonOptions options = {});

  /// Labels in [0, k + 2) for `cue`: k-means clusters 0..k-1, k for
  /// under-saturated, k+1 for over-saturated pixels. CV_8UC1.
  cv::Mat Label(const LabImage& image, Cue cue);
  /// Forgets the warm-start centres (next call starts cold).
  void Reset();
  const TextonOptions& options() const { return options_; }
  /// Number of distinct labels, k + 2.
  int label_count() const { return options_.k + 2; }

 private:
  TextonOptions options_;
  std::array<cv::Mat, kCueCount> centres_;  // k x dims, CV_32F, per cue
};

}  // namespace trail::tracker
