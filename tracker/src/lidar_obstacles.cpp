#include "trail/tracker/lidar_obstacles.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "trail/common/random.hpp"
#include "trail/common/validation.hpp"

namespace trail::tracker {

std::vector<Eigen::Vector3d> ScanPoints(const PlanarScan& scan, const Eigen::Isometry3d& X_VL) {
  std::vector<Eigen::Vector3d> points;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const float r = scan.ranges[i];
    if (!(r >= scan.range_min_m) || r >= scan.range_max_m) continue;  // too near, or no return
    const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    points.push_back(X_VL * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0));
  }
  return points;
}

void GroundstrikeOptions::Validate() const {
  auto fail = [](const char* key, double v, const char* rule) {
    throw common::ValidationError(key, common::ValueText(v), rule);
  };
  if (!(above_robot_m > 0)) fail("above_robot_m", above_robot_m, "must be > 0");
  if (!(inlier_m > 0 && inlier_m <= 1)) fail("inlier_m", inlier_m, "must be in (0, 1]");
  if (iterations < 1) fail("iterations", iterations, "must be >= 1");
  if (min_inliers < 2) fail("min_inliers", min_inliers, "must be >= 2");
  if (!(margin_m >= 0)) fail("margin_m", margin_m, "must be >= 0");
  if (!(min_ahead_m >= 0)) fail("min_ahead_m", min_ahead_m, "must be >= 0");
  if (!(min_slope >= 0)) fail("min_slope", min_slope, "must be >= 0");
}

std::optional<GroundLine> FitGroundProfile(const PlanarScan& hokuyo, const Eigen::Isometry3d& X_VH,
                                           const GroundstrikeOptions& options) {
  options.Validate();
  // The profile ahead in the vehicle's x-z plane, points above the robot removed.
  std::vector<Eigen::Vector2d> p;
  const double x_min = X_VH.translation().x() + options.min_ahead_m;
  for (const Eigen::Vector3d& q : ScanPoints(hokuyo, X_VH))
    if (q.x() >= x_min && q.z() < options.above_robot_m) p.emplace_back(q.x(), q.z());
  if (static_cast<int>(p.size()) < options.min_inliers) return std::nullopt;
  common::Rng rng(options.seed);
  auto count = [&](double z0, double slope, std::vector<size_t>* in) {
    int n = 0;
    const double norm = std::sqrt(1 + slope * slope);
    for (size_t i = 0; i < p.size(); ++i)
      if (std::abs(p[i].y() - (z0 + slope * p[i].x())) / norm <= options.inlier_m) {
        ++n;
        if (in) in->push_back(i);
      }
    return n;
  };
  int best = 0;
  double best_z0 = 0, best_slope = 0;
  for (int it = 0; it < options.iterations; ++it) {
    const auto i = static_cast<size_t>(rng.Uniform() * static_cast<double>(p.size()));
    const auto j = static_cast<size_t>(rng.Uniform() * static_cast<double>(p.size()));
    if (i >= p.size() || j >= p.size() || std::abs(p[i].x() - p[j].x()) < 0.05) continue;
    const double slope = (p[j].y() - p[i].y()) / (p[j].x() - p[i].x());
    const double z0 = p[i].y() - slope * p[i].x();
    const int n = count(z0, slope, nullptr);
    if (n > best) {
      best = n;
      best_z0 = z0;
      best_slope = slope;
    }
  }
  if (best < options.min_inliers) return std::nullopt;
  // Least squares on the best line's inliers.
  std::vector<size_t> in;
  count(best_z0, best_slope, &in);
  double sx = 0, sz = 0, sxx = 0, sxz = 0;
  for (size_t i : in) {
    sx += p[i].x();
    sz += p[i].y();
    sxx += p[i].x() * p[i].x();
    sxz += p[i].x() * p[i].y();
  }
  const double n = static_cast<double>(in.size()), det = n * sxx - sx * sx;
  GroundLine g;
  g.inliers = static_cast<int>(in.size());
  if (std::abs(det) > 1e-12) {
    g.slope = (n * sxz - sx * sz) / det;
    g.z0 = (sz - g.slope * sx) / n;
  } else {
    g.slope = best_slope;
    g.z0 = best_z0;
  }
  return g;
}

std::optional<double> GroundstrikeDistance(const GroundLine& ground, double sick_height_m, double min_slope) {
  if (ground.slope < min_slope) return std::nullopt;  // level or falling: the plane stays above it
  const double x = (sick_height_m - ground.z0) / ground.slope;
  if (x <= 0) return std::nullopt;
  return x;
}

std::vector<Eigen::Vector2d> SickObstacles(const PlanarScan& sick, const Eigen::Isometry3d& X_VS,
                                           std::optional<double> groundstrike_x, double margin_m) {
  std::vector<Eigen::Vector2d> out;
  for (const Eigen::Vector3d& q : ScanPoints(sick, X_VS)) {
    if (groundstrike_x && q.x() >= *groundstrike_x - margin_m) continue;  // the ground ahead, not an obstacle
    out.emplace_back(q.x(), q.y());
  }
  return out;
}

}  // namespace trail::tracker
