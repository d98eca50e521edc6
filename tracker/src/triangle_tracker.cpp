#include "trail/tracker/triangle_tracker.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "trail/common/validation.hpp"

namespace trail::tracker {
namespace {

[[noreturn]] void Fail(const std::string& key, double value, const std::string& rule) {
  throw common::ValidationError(key, common::ValueText(value), "must be " + rule);
}

// Systematic resampling: one uniform draw, N evenly spaced pointers.
void Resample(std::vector<Triangle>& particles, const std::vector<double>& weights,
              double total, common::Rng& rng) {
  const size_t n = particles.size();
  std::vector<Triangle> out(n);
  const double step = total / static_cast<double>(n);
  double u = rng.Uniform() * step, cumulative = weights[0];
  size_t i = 0;
  for (size_t m = 0; m < n; ++m) {
    while (u > cumulative && i + 1 < n) cumulative += weights[++i];
    out[m] = particles[i];
    u += step;
  }
  particles.swap(out);
}

}  // namespace

TrianglePrior TrianglePrior::Learn(const std::vector<Triangle>& examples, cv::Size image_size) {
  if (examples.size() < 2)
    throw std::invalid_argument("TrianglePrior::Learn needs at least 2 labelled triangles, got " +
                                std::to_string(examples.size()));
  const double w = image_size.width, h = image_size.height;
  std::vector<Eigen::Vector4d> v;
  for (const auto& t : examples)
    v.emplace_back((t.x_top + 0.5) / w, (t.y_top + 0.5) / h, (t.x_left + 0.5) / w,
                   (t.x_right + 0.5) / w);
  TrianglePrior prior;
  prior.kind = Kind::kGaussian;
  prior.mean.setZero();
  for (const auto& x : v) prior.mean += x;
  prior.mean /= static_cast<double>(v.size());
  prior.covariance.setZero();
  for (const auto& x : v) prior.covariance += (x - prior.mean) * (x - prior.mean).transpose();
  prior.covariance /= static_cast<double>(v.size() - 1);
  prior.covariance += 1e-5 * Eigen::Matrix4d::Identity();
  return prior;
}

void TrianglePrior::Validate() const {
  if (kind == Kind::kUniform) return;
  if (!mean.allFinite()) throw common::ValidationError("mean", "", "must be finite");
  Eigen::LLT<Eigen::Matrix4d> llt(covariance);
  if (llt.info() != Eigen::Success || !covariance.isApprox(covariance.transpose()))
    throw common::ValidationError("covariance", "", "must be symmetric positive definite");
}

void TriangleTrackerOptions::Validate() const {
  if (processing_size.width < 8 || processing_size.height < 6 || processing_size.width > 4096 ||
      processing_size.height > 4096)
    Fail("processing_size", processing_size.width, "at least 8 x 6 and at most 4096 x 4096");
  if (particles < 1 || particles > 100000) Fail("particles", particles, "in [1, 100000]");
  // The iteration counts bound a frame's work (particles x iterations x
  // pixels); the limits are 100x the paper's values.
  if (iterations_per_generation < 1 || iterations_per_generation > 1000)
    Fail("iterations_per_generation", iterations_per_generation, "in [1, 1000]");
  if (single_image_iterations < 1 || single_image_iterations > 10000)
    Fail("single_image_iterations", single_image_iterations, "in [1, 10000]");
  if (sequence_iterations < 1 || sequence_iterations > 1000)
    Fail("sequence_iterations", sequence_iterations, "in [1, 1000]");
  if (!(confidence_threshold >= 0 && confidence_threshold <= 1))
    Fail("confidence_threshold", confidence_threshold, "in [0, 1]");
  if (!(weight_exponent > 0 && weight_exponent <= 100))
    Fail("weight_exponent", weight_exponent, "in (0, 100]");
  for (int i = 0; i < 4; ++i)
    if (!(diffusion[i] >= 0 && diffusion[i] <= 1)) Fail("diffusion", diffusion[i], "in [0, 1]");
  if (!(reinit_fraction >= 0 && reinit_fraction <= 1))
    Fail("reinit_fraction", reinit_fraction, "in [0, 1]");
  common::Within("textons", [&] { textons.Validate(); });
  common::Within("appearance", [&] { appearance.Validate(); });
  common::Within("prior", [&] { prior.Validate(); });
}

TriangleTracker::TriangleTracker(TriangleTrackerOptions options)
    : options_(std::move(options)), textonizer_(options_.textons), rng_(options_.seed) {
  options_.Validate();
  prior_cholesky_ = Eigen::LLT<Eigen::Matrix4d>(options_.prior.covariance).matrixL();
}

void TriangleTracker::Reset() {
  textonizer_.Reset();
  rng_ = common::Rng(options_.seed);
  particles_.clear();
  weights_.clear();
}

void TriangleTracker::Prepare(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::invalid_argument("TriangleTracker: expects a non-empty 8-bit BGR image");
  input_size_ = bgr.size();
  cv::Mat small;
  if (bgr.size() == options_.processing_size)
    small = bgr;
  else
    cv::resize(bgr, small, options_.processing_size, 0, 0, cv::INTER_AREA);
  const LabImage lab = ToLab(small, options_.textons);
  for (int c = 0; c < kCueCount; ++c) {
    labels_[c] = textonizer_.Label(lab, static_cast<Cue>(c));
    integrals_[c] = LabelIntegral(labels_[c], textonizer_.label_count());
  }
}

Triangle TriangleTracker::Clamp(Triangle t) const {
  const double w = options_.processing_size.width, h = options_.processing_size.height;
  t.x_top = std::clamp(t.x_top, 0.0, w - 1);
  t.y_top = std::clamp(t.y_top, 0.0, h - 3);
  t.x_left = std::clamp(t.x_left, -w, 2 * w - 3);
  t.x_right = std::clamp(t.x_right, t.x_left + 2, 2 * w - 1);
  return t;
}

Triangle TriangleTracker::SamplePrior() {
  const double w = options_.processing_size.width, h = options_.processing_size.height;
  Eigen::Vector4d f;
  if (options_.prior.kind == TrianglePrior::Kind::kGaussian) {
    Eigen::Vector4d z;
    for (int i = 0; i < 4; ++i) z[i] = rng_.NormalPolar();
    f = options_.prior.mean + prior_cholesky_ * z;
  } else {
    // Uniform: apex anywhere in the image, bottom corners anywhere from half
    // an image left of it to half an image right of it.
    const double a = rng_.Uniform(-0.5, 1.5), b = rng_.Uniform(-0.5, 1.5);
    f = {rng_.Uniform(), rng_.Uniform(), std::min(a, b), std::max(a, b)};
  }
  return Clamp({f[0] * w - 0.5, f[1] * h - 0.5, f[2] * w - 0.5, f[3] * w - 0.5});
}

double TriangleTracker::Likelihood(const Triangle& t, Cue cue) const {
  return AppearanceLikelihood(t, integrals_[static_cast<int>(cue)], options_.appearance);
}

Cue TriangleTracker::RunGeneration(int iterations, Best& best) {
  const double w = options_.processing_size.width, h = options_.processing_size.height;
  const Eigen::Vector4d sd = options_.diffusion.cwiseProduct(Eigen::Vector4d(w, h, w, w));
  const size_t n = particles_.size();
  Cue best_cue = Cue::kLab;
  double best_cue_score = -1;
  std::vector<Triangle> kept;
  std::vector<double> kept_weights;
  for (int c = 0; c < kCueCount; ++c) {
    const Cue cue = static_cast<Cue>(c);
    std::vector<Triangle> clone = particles_;
    std::vector<double> weights(n);
    double cue_score = -1;
    for (int it = 0; it < iterations; ++it) {
      // Predict: random walk in image space.
      for (auto& t : clone)
        t = Clamp({t.x_top + sd[0] * rng_.NormalPolar(), t.y_top + sd[1] * rng_.NormalPolar(),
                   t.x_left + sd[2] * rng_.NormalPolar(), t.x_right + sd[3] * rng_.NormalPolar()});
      // Weigh by the appearance likelihood.
      double total = 0;
      for (size_t i = 0; i < n; ++i) {
        const double l = Likelihood(clone[i], cue);
        if (l > cue_score) cue_score = l;
        if (l > best.likelihood) best = {clone[i], cue, l};
        weights[i] = std::pow(l, options_.weight_exponent);
        total += weights[i];
      }
      if (it + 1 == iterations) break;  // the last weighted set is the state
      if (total > 0) {
        Resample(clone, weights, total, rng_);
      } else {
        for (auto& t : clone) t = SamplePrior();
      }
    }
    if (cue_score > best_cue_score) {
      best_cue_score = cue_score;
      best_cue = cue;
      kept = std::move(clone);
      kept_weights = std::move(weights);
    }
  }
  particles_ = std::move(kept);
  weights_ = std::move(kept_weights);
  return best_cue;
}

TriangleEstimate TriangleTracker::Report(const Triangle& t, Cue cue, double likelihood) const {
  TriangleEstimate e;
  const double sx = static_cast<double>(input_size_.width) / options_.processing_size.width;
  const double sy = static_cast<double>(input_size_.height) / options_.processing_size.height;
  e.triangle = t.Scaled(sx, sy);
  e.cue = cue;
  e.likelihood = std::max(0.0, likelihood);
  e.trail = e.likelihood >= options_.confidence_threshold;
  e.image_size = input_size_;
  return e;
}

TriangleEstimate TriangleTracker::FindInImage(const cv::Mat& bgr) {
  Reset();
  Prepare(bgr);
  particles_.resize(static_cast<size_t>(options_.particles));
  for (auto& t : particles_) t = SamplePrior();
  Best best;
  for (int done = 0; done < options_.single_image_iterations;) {
    const int it = std::min(options_.iterations_per_generation,
                            options_.single_image_iterations - done);
    RunGeneration(it, best);
    // Carry the kept clone on, resampled by its last weights.
    double total = 0;
    for (double wgt : weights_) total += wgt;
    if (total > 0)
      Resample(particles_, weights_, total, rng_);
    else
      for (auto& t : particles_) t = SamplePrior();
    done += it;
  }
  return Report(best.triangle, best.cue, best.likelihood);
}

TriangleEstimate TriangleTracker::Track(const cv::Mat& bgr) {
  Prepare(bgr);
  if (particles_.empty()) {
    particles_.resize(static_cast<size_t>(options_.particles));
    for (auto& t : particles_) t = SamplePrior();
  } else {
    // Resample the previous frame's weighted set, then redraw a fraction
    // from the prior for recovery.
    double total = 0;
    for (double wgt : weights_) total += wgt;
    if (total > 0)
      Resample(particles_, weights_, total, rng_);
    else
      for (auto& t : particles_) t = SamplePrior();
    const auto fresh = static_cast<size_t>(std::lround(options_.reinit_fraction *
                                                       static_cast<double>(particles_.size())));
    for (size_t i = 0; i < fresh; ++i) particles_[particles_.size() - 1 - i] = SamplePrior();
  }
  Best best;
  const Cue cue = RunGeneration(options_.sequence_iterations, best);
  // The estimate is taken directly from the filter state (Rasmussen et al. 2009, II): the
  // heaviest particle of the kept clone's last weighted set. Its weighted
  // mean would blur a multi-modal set into a triangle that fits neither mode.
  const auto heaviest = std::max_element(weights_.begin(), weights_.end());
  if (heaviest == weights_.end() || *heaviest <= 0) return Report(best.triangle, best.cue, 0.0);
  const Triangle& estimate = particles_[static_cast<size_t>(heaviest - weights_.begin())];
  return Report(estimate, cue, Likelihood(estimate, cue));
}

}  // namespace trail::tracker
