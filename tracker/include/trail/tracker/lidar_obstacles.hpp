#pragma once
/// Rasmussen et al. 2009's lidar processing (III): a horizontal SICK finds obstacles, but
/// on an incline its plane meets the ground ahead ("groundstrike"). The
/// sagittal Hokuyo's profile of the ground ahead is cleaned of points above
/// the robot, a line is fitted to it by RANSAC, and where that line rises to
/// the SICK's plane is the groundstrike distance: SICK hits at or beyond it
/// are ground, not obstacles.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>
#include "trail/tracker/types.hpp"

namespace trail::tracker {

/// The scan's returns as points in the vehicle frame (X_VL: the scanner's
/// pose in it).
std::vector<Eigen::Vector3d> ScanPoints(const PlanarScan& scan, const Eigen::Isometry3d& X_VL);

struct GroundstrikeOptions {
  /// Profile points higher than this above the ground under the robot
  /// (overhanging branches, the tops of obstacles) are removed first (m).
  double above_robot_m{1.0};
  /// Only the profile this far ahead of the scanner and beyond is fitted
  /// (m): the ground where the SICK's plane could meet it, not the patch
  /// under the robot's nose.
  double min_ahead_m{0.5};
  /// A ground line rising less than this (rise over run) never reaches the
  /// SICK's plane within sight: no groundstrike.
  double min_slope{0.02};
  /// RANSAC: a point within this of a line is its inlier (m); lines tried;
  /// the fit needs at least this many inliers.
  double inlier_m{0.03};
  int iterations{200};
  int min_inliers{20};
  /// SICK hits within this of the groundstrike distance count as ground too (m).
  double margin_m{0.2};
  std::uint64_t seed{1};
  /// Throws std::invalid_argument naming the key.
  void Validate() const;
};

/// The ground ahead as the Hokuyo profile shows it: z = z0 + slope x in the
/// vehicle frame, from the RANSAC line's inliers (least squares refit).
struct GroundLine {
  double z0{0}, slope{0};
  int inliers{0};
};
std::optional<GroundLine> FitGroundProfile(const PlanarScan& hokuyo, const Eigen::Isometry3d& X_VH,
                                           const GroundstrikeOptions& options);

/// Where the ground line reaches height sick_height_m ahead (x, m), or
/// nullopt when it does not rise to it.
std::optional<double> GroundstrikeDistance(const GroundLine& ground, double sick_height_m, double min_slope = 0.02);

/// The SICK's obstacle hits (x, y in the vehicle frame): returns only,
/// those at or beyond the groundstrike distance (less the margin) removed.
std::vector<Eigen::Vector2d> SickObstacles(const PlanarScan& sick, const Eigen::Isometry3d& X_VS,
                                           std::optional<double> groundstrike_x, double margin_m);

}  // namespace trail::tracker
