#include "trail/tracker/trail_state.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "trail/common/validation.hpp"

namespace trail::tracker {
namespace {

// Below this |kappa| (1/m) the arc is taken as straight: over a 6 m region
// it departs from a line by kappa d^2 / 2 < 2e-5 m.
constexpr double kStraight = 1e-6;

// S(d) = sin(kappa d) / kappa and C(d) = (1 - cos(kappa d)) / kappa: the
// centreline's run along and across its tangent at c0.
void RunOf(double kappa, double d, double* along, double* across) {
  if (std::abs(kappa) < kStraight) {
    *along = d;
    *across = 0.5 * kappa * d * d;
    return;
  }
  *along = std::sin(kappa * d) / kappa;
  *across = (1.0 - std::cos(kappa * d)) / kappa;
}

using common::Require;

}  // namespace

void TrailStateLimits::Validate() const {
  Require(w_min > 0 && w_min <= 20, "w_min", w_min, "must be in (0, 20]");
  Require(w_max >= w_min && w_max <= 20, "w_max", w_max, "must be in [w_min, 20]");
  Require(kappa_max >= 0 && kappa_max <= 0.5, "kappa_max", kappa_max, "must be in [0, 0.5] (1/m)");
  Require(dx_max >= 0 && dx_max <= 10, "dx_max", dx_max, "must be in [0, 10] (m)");
  Require(theta_max >= 0 && theta_max <= 1.5, "theta_max", theta_max, "must be in [0, 1.5] (rad)");
}

TrailState TrailStateLimits::Clamp(const TrailState& x) const {
  return {std::clamp(x.w, w_min, w_max), std::clamp(x.kappa, -kappa_max, kappa_max), std::clamp(x.dx, -dx_max, dx_max),
          std::clamp(x.theta, -theta_max, theta_max)};
}

Eigen::Vector2d CentrelinePoint(const TrailState& x, double d) {
  const Eigen::Vector2d t0(std::cos(x.theta), std::sin(x.theta)), n0(-std::sin(x.theta), std::cos(x.theta));
  double along = 0, across = 0;
  RunOf(x.kappa, d, &along, &across);
  return x.dx * n0 + along * t0 + across * n0;
}

double CentrelineHeading(const TrailState& x, double d) { return x.theta + x.kappa * d; }

ArcCoordinates ToArc(const TrailState& x, const Eigen::Vector2d& p) {
  const Eigen::Vector2d t0(std::cos(x.theta), std::sin(x.theta)), n0(-std::sin(x.theta), std::cos(x.theta));
  const Eigen::Vector2d q = p - x.dx * n0;
  const double a = q.dot(t0), b = q.dot(n0);
  if (std::abs(x.kappa) < kStraight) return {a, b};
  // The circle's centre is 1 / kappa along n0 from c0; p's direction from
  // it gives kappa d = atan2(kappa a, 1 - kappa b), and its distance
  // lambda / |kappa| (lambda = 1 on the centreline) the lateral offset.
  const double ka = x.kappa * a, kb = 1.0 - x.kappa * b;
  const double lambda = std::sqrt(ka * ka + kb * kb);
  return {std::atan2(ka, kb) / x.kappa, (1.0 - lambda) / x.kappa};
}

TrailState Predict(const TrailState& x, const PlanarMotion& motion) {
  // The robot's new place in the old frame, on the old arc.
  const ArcCoordinates here = ToArc(x, {motion.x, motion.y});
  TrailState next = x;
  next.dx = -here.lateral;
  next.theta = std::remainder(CentrelineHeading(x, here.d) - motion.yaw, 2 * 3.14159265358979323846);
  return next;
}

RegionOutlines Outlines(const TrailState& x, double d_min, double d_max, double neighbour_width, int samples) {
  // Offsets of the five edges: left neighbour's outer, tread left, tread
  // right, right neighbour's outer; each edge at constant lateral offset.
  auto edge = [&](double lateral) {
    std::vector<Eigen::Vector2d> e;
    for (int i = 0; i < samples; ++i) {
      const double d = d_min + (d_max - d_min) * i / std::max(1, samples - 1);
      const double h = CentrelineHeading(x, d);
      e.push_back(CentrelinePoint(x, d) + lateral * Eigen::Vector2d(-std::sin(h), std::cos(h)));
    }
    return e;
  };
  auto ring = [](std::vector<Eigen::Vector2d> a, const std::vector<Eigen::Vector2d>& b) {
    a.insert(a.end(), b.rbegin(), b.rend());
    return a;
  };
  const double half = 0.5 * x.w;
  RegionOutlines o;
  o.left = ring(edge(half), edge(half + neighbour_width));
  o.trail = ring(edge(-half), edge(half));
  o.right = ring(edge(-half - neighbour_width), edge(-half));
  return o;
}

}  // namespace trail::tracker
