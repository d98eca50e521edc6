#pragma once
/// Rasmussen et al. 2009's trail-triangle finder and tracker: a particle filter over
/// t = (x_top, y_top, x_left, x_right) on a downsampled image, run in
/// generations; each generation clones the particles once per cue (LAB, AB,
/// L), and only the clone of the cue that saw the highest appearance
/// likelihood goes on.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "trail/tracker/appearance.hpp"
#include "trail/common/random.hpp"
#include "trail/tracker/textons.hpp"
#include "trail/tracker/triangle.hpp"

namespace trail::tracker {

/// The distribution that particles are drawn from (Rasmussen et al. 2009's "deformation
/// distribution"): uniform over the image, or a Gaussian learned from
/// labelled triangles. State in image fractions: (x_top / w, y_top / h,
/// x_left / w, x_right / w), with pixel centres at (x + 0.5) / w.
struct TrianglePrior {
  enum class Kind { kUniform, kGaussian };
  Kind kind{Kind::kUniform};
  /// Mean of the Gaussian prior (image fractions).
  Eigen::Vector4d mean{0.5, 0.35, 0.2, 0.8};
  /// Covariance of the Gaussian prior (image fractions squared).
  Eigen::Matrix4d covariance{Eigen::Vector4d(0.02, 0.01, 0.04, 0.04).asDiagonal()};

  /// Gaussian prior fitted to labelled triangles of images of `image_size`
  /// (maximum-likelihood mean and covariance, plus a small ridge).
  static TrianglePrior Learn(const std::vector<Triangle>& examples, cv::Size image_size);
  /// Throws std::invalid_argument if the covariance is not positive definite.
  void Validate() const;
};

struct TriangleTrackerOptions {
  /// Size of the image the filter works on (Rasmussen et al. 2009: 80 x 60).
  cv::Size processing_size{80, 60};
  /// Particles per cue clone. In [1, 100000].
  int particles{100};
  /// Filter iterations in one generation (Rasmussen et al. 2009: "a block of, say, 10").
  int iterations_per_generation{10};
  /// Single-image mode: iterations in all (Rasmussen et al. 2009, IV: 100).
  int single_image_iterations{100};
  /// Sequence mode: iterations per frame, run as one generation.
  int sequence_iterations{3};
  /// L_appear at or above which a trail is reported present (Rasmussen et al. 2009, II-B).
  double confidence_threshold{0.6};
  /// Particle weight = L_appear ^ weight_exponent. Rasmussen et al. 2009 weights by L
  /// itself (exponent 1); larger exponents select harder.
  double weight_exponent{1.0};
  /// Random-walk standard deviation per iteration of (x_top, y_top, x_left,
  /// x_right), as fractions of the image width/height.
  Eigen::Vector4d diffusion{0.015, 0.015, 0.03, 0.03};
  /// Sequence mode: fraction of particles redrawn from the prior each frame,
  /// so a lost filter can find the trail again. In [0, 1].
  double reinit_fraction{0.1};
  /// Seed of the particle stream.
  std::uint64_t seed{1};
  TextonOptions textons;
  AppearanceOptions appearance;
  TrianglePrior prior;

  void Validate() const;
};

/// What the tracker reports for one image.
struct TriangleEstimate {
  /// Best triangle in the input image's pixels.
  Triangle triangle;
  /// Cue that produced it.
  Cue cue{Cue::kLab};
  /// Its appearance likelihood L_appear in [0, 1] (the tracker's confidence).
  double likelihood{0};
  /// likelihood >= confidence_threshold.
  bool trail{false};
  /// Size of the input image.
  cv::Size image_size;
};

class TriangleTracker {
 public:
  explicit TriangleTracker(TriangleTrackerOptions options = {});

  /// Single-image mode: a fresh filter on `bgr` (8-bit BGR, any size); the
  /// estimate is the best particle seen in single_image_iterations.
  TriangleEstimate FindInImage(const cv::Mat& bgr);
  /// Sequence mode: carries the filter over from the previous frame and runs
  /// one generation; the estimate is the heaviest particle of its last
  /// weighted set.
  TriangleEstimate Track(const cv::Mat& bgr);
  /// Forgets all state (particles, k-means centres, random stream).
  void Reset();

  const TriangleTrackerOptions& options() const { return options_; }
  /// Label image of the last frame for `cue` (processing size).
  const cv::Mat& labels(Cue cue) const { return labels_[static_cast<int>(cue)]; }
  /// L_appear of `t` (processing pixels) on the last frame with `cue`.
  double Likelihood(const Triangle& t, Cue cue) const;

 private:
  struct Best {
    Triangle triangle;
    Cue cue{Cue::kLab};
    double likelihood{-1};
  };
  void Prepare(const cv::Mat& bgr);
  Triangle SamplePrior();
  Triangle Clamp(Triangle t) const;
  // Runs `iterations` filter iterations for every cue clone and keeps the
  // best cue's clone. Returns that cue; updates `best` with every particle.
  Cue RunGeneration(int iterations, Best& best);
  TriangleEstimate Report(const Triangle& t, Cue cue, double likelihood) const;

  TriangleTrackerOptions options_;
  Textonizer textonizer_;
  common::Rng rng_;
  Eigen::Matrix4d prior_cholesky_;
  std::array<cv::Mat, kCueCount> labels_;
  std::array<LabelIntegral, kCueCount> integrals_;
  std::vector<Triangle> particles_;
  std::vector<double> weights_;  // of the last iteration of the kept clone
  cv::Size input_size_;
};

}  // namespace trail::tracker
