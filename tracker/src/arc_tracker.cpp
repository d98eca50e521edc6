#include "trail/tracker/arc_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <opencv2/imgproc.hpp>

#include "arc_regions.hpp"
#include "trail/common/validation.hpp"
#include "trail/tracker/appearance.hpp"

namespace trail::tracker {
namespace {

using common::Require;

}  // namespace

void GroundLookupOptions::Validate() const {
  Require(max_range_m > 0 && max_range_m <= 100, "max_range_m", max_range_m, "must be in (0, 100]");
  for (int a = 0; a < 3; ++a) {
    Require(std::isfinite(body_min[a]), "body_min", body_min[a], "must be finite");
    Require(body_max[a] >= body_min[a], "body_max", body_max[a], "must not be below body_min on any axis");
  }
}

GroundLookup::GroundLookup(const FisheyeModel& camera, cv::Size processing, const GroundLookupOptions& options)
    : size_(processing) {
  options.Validate();
  const double sx = static_cast<double>(camera.width) / processing.width;
  const double sy = static_cast<double>(camera.height) / processing.height;
  const Eigen::Vector3d o = camera.X_VC.translation();
  const Eigen::Matrix3d R = camera.X_VC.linear();
  for (int v = 0; v < processing.height; ++v)
    for (int u = 0; u < processing.width; ++u) {
      // The processing pixel's centre in the camera's own pixels.
      const auto ray = camera.Ray({sx * (u + 0.5) - 0.5, sy * (v + 0.5) - 0.5});
      if (!ray) continue;
      const Eigen::Vector3d r = R * *ray;
      if (r.z() > -1e-6 || (options.forward_half_only && r.x() <= 0)) continue;
      const double t = -o.z() / r.z();
      const Eigen::Vector3d p = o + t * r;
      if (t <= 0 || p.head<2>().norm() > options.max_range_m) continue;
      if (SegmentMeetsBox(o, r, options.body_min, options.body_max, t)) continue;
      points_.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()), v * processing.width + u});
    }
}

void ArcTrackerOptions::Validate() const {
  Require(particles >= 1 && particles <= 100000, "particles", particles, "must be in [1, 100000]");
  Require(d_min >= 0 && d_min < d_max, "d_min", d_min, "must be in [0, d_max)");
  Require(d_max <= 30, "d_max", d_max, "must be at most 30 m");
  Require(neighbour_width_factor > 0 && neighbour_width_factor <= 3, "neighbour_width_factor", neighbour_width_factor,
          "must be in (0, 3]");
  common::Within("limits", [&] { limits.Validate(); });
  // kappa d must stay within (-pi, pi) over the region for ToArc.
  Require(limits.kappa_max * d_max < 3.0, "limits.kappa_max", limits.kappa_max, "times d_max must be below 3 rad");
  for (int i = 0; i < 4; ++i) Require(diffusion[i] >= 0, "diffusion", diffusion[i], "must be >= 0");
  Require(cue_switch_probability >= 0 && cue_switch_probability <= 1, "cue_switch_probability", cue_switch_probability,
          "must be in [0, 1]");
  Require(reinit_fraction >= 0 && reinit_fraction <= 1, "reinit_fraction", reinit_fraction, "must be in [0, 1]");
  Require(homogeneity_weight >= 0 && homogeneity_weight <= 1, "homogeneity_weight", homogeneity_weight,
          "must be in [0, 1]");
  Require(weight_exponent >= 1 && weight_exponent <= 64, "weight_exponent", weight_exponent, "must be in [1, 64]");
  Require(min_region_pixels >= 1, "min_region_pixels", min_region_pixels, "must be >= 1");
  Require(confidence_threshold >= 0 && confidence_threshold <= 1, "confidence_threshold", confidence_threshold,
          "must be in [0, 1]");
  Require(processing_size.width >= 16 && processing_size.height >= 12, "processing_size", processing_size.width,
          "must be at least 16x12");
  Require(appearance_weight >= 0 && appearance_weight <= 10, "appearance_weight", appearance_weight, "must be in [0, 10]");
  Require(structure_weight >= 0 && structure_weight <= 10, "structure_weight", structure_weight, "must be in [0, 10]");
  Require(appearance_weight + structure_weight > 0, "appearance_weight", appearance_weight,
          "plus structure_weight must be above 0");
  Require(structure_scale_m > 0 && structure_scale_m <= 1, "structure_scale_m", structure_scale_m, "must be in (0, 1]");
  Require(lidar_weight >= 0 && lidar_weight <= 10, "lidar_weight", lidar_weight, "must be in [0, 10]");
  Require(obstacle_radius_m >= 0.01 && obstacle_radius_m <= 2, "obstacle_radius_m", obstacle_radius_m,
          "must be in [0.01, 2]");
  common::Within("stereo", [&] { stereo.Validate(); });
  common::Within("structure", [&] { structure.Validate(); });
  common::Within("textons", [&] { textons.Validate(); });
  common::Within("ground", [&] { ground.Validate(); });
}

std::array<int, 3> ArcHistograms(const TrailState& x, double d_min, double d_max, double neighbour_width,
                                 const std::vector<GroundLookup::Point>& points, const std::uint8_t* labels,
                                 int label_count, int* left, int* trail, int* right, const std::uint8_t* flags,
                                 int* flagged_in_trail) {
  if (flagged_in_trail) *flagged_in_trail = 0;
  std::fill(left, left + label_count, 0);
  std::fill(trail, trail + label_count, 0);
  std::fill(right, right + label_count, 0);
  int* histograms[3] = {left, trail, right};
  return ClassifyArc(x, d_min, d_max, neighbour_width, points.data(), points.size(), [&](std::size_t i, int region) {
    ++histograms[region][labels[i]];
    if (region == 1 && flags && flags[i]) ++*flagged_in_trail;
  });
}

double ArcAppearance(const int* left, const int* trail, const int* right, int label_count,
                     const std::array<int, 3>& pixels, double homogeneity_weight, int min_pixels) {
  if (pixels[0] < min_pixels || pixels[1] < min_pixels || pixels[2] < min_pixels) return 0.0;
  const double contrast = 0.5 * (ChiSquared(trail, left, label_count) + ChiSquared(trail, right, label_count));
  double entropy = 0;
  for (int b = 0; b < label_count; ++b)
    if (trail[b] > 0) {
      const double f = static_cast<double>(trail[b]) / pixels[1];
      entropy -= f * std::log(f);
    }
  const double homogeneity = 1.0 - entropy / std::log(static_cast<double>(label_count));
  return (1.0 - homogeneity_weight) * contrast + homogeneity_weight * homogeneity;
}

double RegionOverlap(const GroundLookup& ground, const TrailState& a, const TrailState& b, double d_min, double d_max) {
  return RegionOverlap(ground.points(), a, b, d_min, d_max);
}

double RegionOverlap(const std::vector<GroundLookup::Point>& points, const TrailState& a, const TrailState& b,
                     double d_min, double d_max) {
  long in_a = 0, in_b = 0, both = 0;
  auto inside = [d_min, d_max](const TrailState& x, const Eigen::Vector2d& g) {
    const ArcCoordinates c = ToArc(x, g);
    return c.d >= d_min && c.d <= d_max && std::abs(c.lateral) <= 0.5 * x.w;
  };
  for (const GroundLookup::Point& p : points) {
    const Eigen::Vector2d g(p.x, p.y);
    const bool ia = inside(a, g), ib = inside(b, g);
    in_a += ia;
    in_b += ib;
    both += ia && ib;
  }
  if (in_a == 0 || in_b == 0) return 0.0;
  return static_cast<double>(both) * static_cast<double>(both) / (static_cast<double>(in_a) * static_cast<double>(in_b));
}

Command PlanAlongArc(const ArcEstimate& estimate, const PlannerOptions& options, double confidence_threshold,
                     const std::vector<Eigen::Vector2d>& obstacles) {
  Command cmd;
  if (!estimate.trail) return cmd;  // no trail: stop
  double fraction = 1.0;
  if (estimate.likelihood < options.full_speed_confidence && options.full_speed_confidence > confidence_threshold) {
    const double u = (estimate.likelihood - confidence_threshold) / (options.full_speed_confidence - confidence_threshold);
    fraction = options.min_speed_fraction + (1 - options.min_speed_fraction) * std::clamp(u, 0.0, 1.0);
  }
  cmd.v_mps = options.speed_mps * fraction;
  // Pure pursuit (Coulter 1992) of the centreline point a look-ahead along
  // the arc from its point nearest the robot: curvature 2 y / |p|^2.
  // Obstacles on the tread ahead: the robot's centre must stay within the
  // tread (its half width plus clearance inside the edges) and that far
  // from every obstacle; the aim moves to the allowed offset nearest the
  // centreline.
  const TrailState& x = estimate.state;
  const double half = 0.5 * x.w, room = options.clearance_half_width_m;
  const double edge = std::max(0.0, half - room);
  std::vector<double> blocking;  // lateral offsets of the obstacles in the way
  bool near = false;
  for (const Eigen::Vector2d& o : obstacles) {
    const ArcCoordinates a = ToArc(x, o);
    // Only what stands on the tread itself: foliage at and over its edges
    // (the SICK sees grass blades 0.5 m up there) bounds the trail, which
    // the tracker already keeps to.
    if (a.d < 0 || a.d > options.lookahead_m + 1.0 || std::abs(a.lateral) > half - options.edge_tolerance_m) continue;
    blocking.push_back(a.lateral);
    near |= a.d < options.stop_distance_m;
  }
  double aim_lateral = 0;
  if (!blocking.empty()) {
    auto allowed = [&](double c) {
      if (std::abs(c) > edge + 1e-9) return false;
      for (double b : blocking)
        if (std::abs(c - b) < room - 1e-9) return false;
      return true;
    };
    std::vector<double> candidates{0.0, -edge, edge};
    for (double b : blocking) {
      candidates.push_back(b - room);
      candidates.push_back(b + room);
    }
    bool found = false;
    for (double c : candidates)
      if (allowed(c) && (!found || std::abs(c) < std::abs(aim_lateral))) {
        aim_lateral = c;
        found = true;
      }
    if (!found) {
      if (near) return Command{};  // no room beside an obstacle this near: stop
      cmd.v_mps *= 0.5;            // blocked farther on: slow, the tracker looks again
      aim_lateral = 0;
    }
  }
  const double hd = CentrelineHeading(x, options.lookahead_m);
  const Eigen::Vector2d aim =
      CentrelinePoint(x, options.lookahead_m) + aim_lateral * Eigen::Vector2d(-std::sin(hd), std::cos(hd));
  const double d2 = aim.squaredNorm();
  const double curvature = d2 > 1e-9 ? 2.0 * aim.y() / d2 : 0.0;
  cmd.omega_radps = std::clamp(cmd.v_mps * curvature, -options.max_turn_rate_radps, options.max_turn_rate_radps);
  // Whatever the estimate says, an obstacle in the robot's own swept path
  // (its half width plus clearance about the arc it is about to drive)
  // nearer than the stop distance stops it: a tracker looking at a scene
  // that no longer moves can slide its region beside the obstacle, and the
  // check above would then let the robot drive into it.
  const double c = cmd.v_mps > 1e-9 ? cmd.omega_radps / cmd.v_mps : 0.0;
  for (const Eigen::Vector2d& o : obstacles) {
    if (o.x() <= 0 || o.norm() > options.stop_distance_m) continue;
    const double off = std::abs(c) < 1e-6 ? std::abs(o.y()) : std::abs((o - Eigen::Vector2d(0, 1 / c)).norm() - 1 / std::abs(c));
    if (off < room) return Command{};
  }
  return cmd;
}

void AdvanceParticles(std::vector<ArcParticle>& particles, const std::vector<double>& weights,
                      const PlanarMotion& motion, const ArcDynamics& dynamics, common::Rng& rng) {
  const auto n = static_cast<size_t>(dynamics.particles);
  const TrailStateLimits& l = dynamics.limits;
  auto sample_limits = [&] {
    return TrailState{rng.Uniform(l.w_min, l.w_max), rng.Uniform(-l.kappa_max, l.kappa_max),
                      rng.Uniform(-l.dx_max, l.dx_max), rng.Uniform(-l.theta_max, l.theta_max)};
  };
  auto random_cue = [&] {
    return static_cast<Cue>(std::min(dynamics.cues - 1, static_cast<int>(rng.Uniform() * dynamics.cues)));
  };
  if (particles.empty() || weights.size() != particles.size()) {
    particles.resize(n);
    for (ArcParticle& p : particles) {
      const TrailState x = sample_limits();
      p = {x, random_cue()};
    }
    return;
  }
  // Resample by the last weights (systematic), predict each survivor by
  // the odometry's motion (Rasmussen et al. 2011: "a prior p(X_t | X_t-1) ... derived
  // from the robot's dynamics") plus a random walk, let its cue change now
  // and then, and redraw a few from the limits.
  double total = 0;
  for (double w : weights) total += w;
  std::vector<ArcParticle> next(n);
  if (total > 0) {
    const double step = total / static_cast<double>(n);
    double target = rng.Uniform() * step, acc = weights[0];
    size_t j = 0;
    for (size_t i = 0; i < n; ++i) {
      while (acc < target && j + 1 < particles.size()) acc += weights[++j];
      next[i] = particles[j];
      target += step;
    }
  } else {
    for (ArcParticle& p : next) {
      const TrailState x = sample_limits();
      p = {x, random_cue()};
    }
  }
  const Eigen::Vector4d& sd = dynamics.diffusion;
  for (ArcParticle& p : next) {
    TrailState x = Predict(p.state, motion);
    x.w += sd[0] * rng.NormalPolar();
    x.kappa += sd[1] * rng.NormalPolar();
    x.dx += sd[2] * rng.NormalPolar();
    x.theta += sd[3] * rng.NormalPolar();
    p.state = l.Clamp(x);
    if (rng.Uniform() < dynamics.cue_switch_probability) p.cue = random_cue();
  }
  const auto fresh = static_cast<size_t>(std::lround(dynamics.reinit_fraction * static_cast<double>(n)));
  for (size_t i = 0; i < fresh && i < n; ++i) {
    const TrailState x = sample_limits();
    next[n - 1 - i] = {x, random_cue()};
  }
  particles = std::move(next);
}

ArcTracker::ArcTracker(const FisheyeModel& camera, ArcTrackerOptions options)
    : options_((options.Validate(), options)),
      ground_(camera, options.processing_size, options.ground),
      textonizer_(options.textons),
      rng_(options.seed) {
  unlabelled_.assign(ground_.points().size(), 0);
  buckets_ = std::make_shared<const BucketedPoints>(ground_.points(), 0.5);
}

ArcTracker::ArcTracker(const FisheyeModel& left, const FisheyeModel& right, ArcTrackerOptions options)
    : ArcTracker(left, options) {
  if (options_.structure_weight > 0) stereo_ = std::make_unique<StereoRig>(left, right, options_.stereo);
}

void ArcTracker::SetObstacles(const std::vector<Eigen::Vector2d>& obstacles) {
  const std::vector<GroundLookup::Point>& points = ground_.points();
  obstacle_flags_.assign(points.size(), 0);
  any_obstacle_ = false;
  if (options_.lidar_weight <= 0) return;  // not in the likelihood: nothing to mark
  const double r2 = options_.obstacle_radius_m * options_.obstacle_radius_m;
  for (const Eigen::Vector2d& o : obstacles)
    for (size_t i = 0; i < points.size(); ++i) {
      const double dx = points[i].x - o.x(), dy = points[i].y - o.y();
      if (dx * dx + dy * dy <= r2) {
        obstacle_flags_[i] = 1;
        any_obstacle_ = true;
      }
    }
}

void ArcTracker::Reset() {
  particles_.clear();
  weights_.clear();
  textonizer_.Reset();
}

void ArcTracker::Prepare(const cv::Mat& bgr, const cv::Mat& right_bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw std::invalid_argument("ArcTracker: expects an 8-bit BGR image");
  heights_ = {};
  if (stereo_ && !right_bgr.empty()) heights_ = stereo_->Compute(bgr, right_bgr).heights;
  cv::Mat small;
  cv::resize(bgr, small, options_.processing_size, 0, 0, cv::INTER_AREA);
  if (options_.appearance_weight <= 0) return;  // structure alone: no labels needed
  // Only the ground points' pixels are clustered: one row of them (a row,
  // not a column: OpenCV converts colour row by row).
  const std::vector<GroundLookup::Point>& points = ground_.points();
  cv::Mat row(1, static_cast<int>(points.size()), CV_8UC3);
  const auto* px = small.ptr<cv::Vec3b>(0);
  auto* out = row.ptr<cv::Vec3b>(0);
  for (size_t i = 0; i < points.size(); ++i) out[i] = px[points[i].pixel];
  const LabImage lab = ToLab(row, options_.textons);
  for (int c = 0; c < kCueCount; ++c) {
    const cv::Mat labels = textonizer_.Label(lab, static_cast<Cue>(c));
    labels_[c].assign(labels.ptr<std::uint8_t>(0), labels.ptr<std::uint8_t>(0) + points.size());
  }
}

double ArcTracker::Likelihood(const TrailState& x, Cue cue) const {
  double l = 0;
  if (options_.structure_weight > 0 && !heights_.height.empty())
    l += options_.structure_weight *
         HeightSnakes(heights_, x, options_.d_min, options_.d_max, options_.structure) / options_.structure_scale_m;
  if (options_.appearance_weight <= 0 && !any_obstacle_) return std::max(0.0, l);
  const int bins = textonizer_.label_count();
  // (Structure alone labels nothing: every point counts as label 0 there.)
  const std::vector<std::uint8_t>& labels =
      labels_[static_cast<int>(cue)].size() == ground_.points().size() ? labels_[static_cast<int>(cue)] : unlabelled_;
  std::vector<int> h(static_cast<size_t>(3 * bins));
  int flagged = 0;
  // ArcHistograms over the buckets the regions reach (the same counts).
  int* histograms[3] = {h.data(), h.data() + bins, h.data() + 2 * bins};
  const std::uint8_t* label = labels.data();
  const std::uint8_t* flags = any_obstacle_ ? obstacle_flags_.data() : nullptr;
  const std::array<int, 3> n = buckets_->Classify(x, options_.d_min, options_.d_max,
                                                  options_.neighbour_width_factor * x.w, [&](std::size_t i, int region) {
                                                    ++histograms[region][label[i]];
                                                    if (region == 1 && flags && flags[i]) ++flagged;
                                                  });
  if (any_obstacle_ && n[1] > 0) l -= options_.lidar_weight * static_cast<double>(flagged) / n[1];
  if (options_.appearance_weight <= 0) return std::max(0.0, l);
  l += options_.appearance_weight * ArcAppearance(h.data(), h.data() + bins, h.data() + 2 * bins, bins, n,
                                                 options_.homogeneity_weight, options_.min_region_pixels);
  return std::max(0.0, l);
}

ArcEstimate ArcTracker::Update(const cv::Mat& bgr, const PlanarMotion& motion) {
  return Update(bgr, cv::Mat(), motion);
}

ArcEstimate ArcTracker::Update(const cv::Mat& bgr, const cv::Mat& right_bgr, const PlanarMotion& motion) {
  Prepare(bgr, right_bgr);
  const auto n = static_cast<size_t>(options_.particles);
  AdvanceParticles(particles_, weights_, motion,
                   {options_.particles, options_.limits, options_.diffusion, options_.cue_switch_probability,
                    options_.reinit_fraction, kCueCount},
                   rng_);
  weights_.assign(n, 0.0);
  size_t best = 0;
  double best_l = -1;
  std::vector<double> l(n);
  for (size_t i = 0; i < n; ++i) {
    l[i] = Likelihood(particles_[i].state, particles_[i].cue);
    weights_[i] = std::pow(l[i], options_.weight_exponent);
    if (l[i] > best_l) {
      best_l = l[i];
      best = i;
    }
  }
  // The estimate is the heaviest particle (as the triangle tracker reports:
  // a weighted mean would blur two modes into a state fitting neither).
  ArcEstimate e;
  e.state = particles_[best].state;
  e.cue = particles_[best].cue;
  e.likelihood = std::max(0.0, best_l);
  e.trail = e.likelihood >= options_.confidence_threshold;
  return e;
}

}  // namespace trail::tracker
