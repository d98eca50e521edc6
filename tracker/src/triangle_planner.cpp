#include "trail/tracker/triangle_planner.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "trail/common/validation.hpp"

namespace trail::tracker {

void PlannerOptions::Validate() const {
  auto check = [](bool ok, const char* key, double v, const std::string& rule) {
    common::Require(ok, key, v, "must be " + rule);
  };
  check(speed_mps >= 0 && speed_mps <= 8, "speed_mps", speed_mps, "in [0, 8]");
  check(lookahead_m >= 0.2 && lookahead_m <= 50, "lookahead_m", lookahead_m, "in [0.2, 50]");
  check(max_range_m >= 1 && max_range_m <= 500, "max_range_m", max_range_m, "in [1, 500]");
  check(max_turn_rate_radps > 0 && max_turn_rate_radps <= 10, "max_turn_rate_radps",
        max_turn_rate_radps, "in (0, 10]");
  check(full_speed_confidence >= 0 && full_speed_confidence <= 1, "full_speed_confidence",
        full_speed_confidence, "in [0, 1]");
  check(min_speed_fraction >= 0 && min_speed_fraction <= 1, "min_speed_fraction",
        min_speed_fraction, "in [0, 1]");
  check(clearance_half_width_m >= 0.1 && clearance_half_width_m <= 3, "clearance_half_width_m", clearance_half_width_m,
        "in [0.1, 3]");
  check(stop_distance_m >= 0 && stop_distance_m <= 20, "stop_distance_m", stop_distance_m, "in [0, 20]");
  check(edge_tolerance_m >= 0 && edge_tolerance_m <= 2, "edge_tolerance_m", edge_tolerance_m, "in [0, 2]");
}

TrailLine TriangleToTrailLine(const TriangleEstimate& estimate, const PinholeCamera& camera,
                              double max_range_m) {
  TrailLine line;
  const auto& t = estimate.triangle;
  const double yb = estimate.image_size.height - 1;
  const auto near = camera.GroundPoint({0.5 * (t.x_left + t.x_right), yb});
  if (!near) return line;  // the camera does not see the ground: no line
  const Eigen::Vector3d o = camera.X_VC.translation();
  Eigen::Vector2d far;
  const auto apex = camera.GroundPoint({t.x_top, t.y_top});
  if (apex && (apex->head<2>() - o.head<2>()).norm() <= max_range_m) {
    far = apex->head<2>();
  } else {
    // At or beyond the horizon only the apex ray's direction is known.
    const Eigen::Vector3d d = camera.X_VC.linear() * camera.Ray({t.x_top, t.y_top});
    Eigen::Vector2d h = d.head<2>();
    if (h.norm() < 1e-9) return line;
    far = o.head<2>() + max_range_m * h.normalized();
  }
  line.near = near->head<2>();
  const Eigen::Vector2d d = far - line.near;
  if (d.norm() < 1e-6) return line;
  line.direction = d.normalized();
  line.heading_rad = std::atan2(line.direction.y(), line.direction.x());
  // The vehicle origin's signed distance from the centreline: + when the
  // vehicle is left of it.
  const Eigen::Vector2d r = -line.near;
  line.lateral_offset_m = line.direction.x() * r.y() - line.direction.y() * r.x();
  line.valid = true;
  return line;
}

TrianglePlanner::TrianglePlanner(PlannerOptions options, double confidence_threshold)
    : options_(options), threshold_(confidence_threshold) {
  options_.Validate();
}

Command TrianglePlanner::Plan(const TriangleEstimate& estimate, const PinholeCamera& camera) const {
  Command cmd;
  if (!estimate.trail) return cmd;  // no trail: stop
  const TrailLine line = TriangleToTrailLine(estimate, camera, options_.max_range_m);
  if (!line.valid) return cmd;
  // Speed falls with confidence between the threshold and full confidence.
  double fraction = 1.0;
  if (estimate.likelihood < options_.full_speed_confidence && options_.full_speed_confidence > threshold_) {
    const double u = (estimate.likelihood - threshold_) / (options_.full_speed_confidence - threshold_);
    fraction = options_.min_speed_fraction + (1 - options_.min_speed_fraction) * std::clamp(u, 0.0, 1.0);
  }
  cmd.v_mps = options_.speed_mps * fraction;
  // Pure pursuit (Coulter 1992): aim at the centreline point a look-ahead
  // beyond the near point; curvature 2 y / d^2 to reach it on an arc.
  const Eigen::Vector2d aim = line.near + options_.lookahead_m * line.direction;
  const double d2 = aim.squaredNorm();
  const double curvature = d2 > 1e-9 ? 2.0 * aim.y() / d2 : 0.0;
  cmd.omega_radps = std::clamp(cmd.v_mps * curvature, -options_.max_turn_rate_radps,
                               options_.max_turn_rate_radps);
  return cmd;
}

}  // namespace trail::tracker
