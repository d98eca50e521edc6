#pragma once
/// Rasmussen et al. 2011's trail state (III, after its ref. [14]): the approaching trail
/// as a constant-width arc of a circle in vehicle coordinates,
///   X = (w, kappa, dx, theta):
/// width w (m), curvature kappa (1/m, + turning left), dx the centreline's
/// offset to the left of the robot (m) and theta the trail's direction
/// relative to the robot's heading (rad, counter-clockwise) — the bed's
/// ground-truth convention.
///
/// Vehicle frame V: x forward, y left, z up, origin on the ground under the
/// robot; the region lies on the ground plane z = 0. The centreline's point
/// nearest the robot is c0 = dx (-sin theta, cos theta); arc length d is
/// measured along the centreline from there, and the region covers
/// d in [d_min, d_max] (Rasmussen et al. 2011: "a fixed arc range").

#include <Eigen/Core>
#include <array>
#include <vector>
#include "trail/tracker/types.hpp"

namespace trail::tracker {

/// Absolute limits on the state (Rasmussen et al. 2011: "absolute limits are also set on
/// w and kappa based on any knowledge of the trail properties, as well as on
/// dx and theta under the assumption that the robot is on or close to the
/// trail").
struct TrailStateLimits {
  double w_min{0.5}, w_max{4.0};
  double kappa_max{0.4};  ///< |kappa|, 1/m
  double dx_max{1.5};     ///< |dx|, m
  double theta_max{0.7};  ///< |theta|, rad
  /// Throws std::invalid_argument naming the key and the rule.
  void Validate() const;
  TrailState Clamp(const TrailState& x) const;
};

/// Point (x, y) of the centreline at arc length d.
Eigen::Vector2d CentrelinePoint(const TrailState& x, double d);
/// Direction (rad, in V) of the centreline's tangent at arc length d.
double CentrelineHeading(const TrailState& x, double d);

/// Arc coordinates of ground point p: arc length d of its foot on the
/// centreline's circle and its lateral offset (m, + left of the centreline).
/// For |kappa d| < pi (the limits keep it there within a region).
struct ArcCoordinates {
  double d{0}, lateral{0};
};
ArcCoordinates ToArc(const TrailState& x, const Eigen::Vector2d& p);

/// The state seen from the new vehicle frame after `motion`: the same arc,
/// its nearest point and direction taken again from where the robot is now
/// (w and kappa unchanged).
TrailState Predict(const TrailState& x, const PlanarMotion& motion);

/// The ground outline of the trail region and its left and right neighbours
/// (each `neighbour_width` wide beside the tread) as polygons in V, `samples`
/// points along each edge: for drawing and for projecting into images.
struct RegionOutlines {
  std::vector<Eigen::Vector2d> left, trail, right;
};
RegionOutlines Outlines(const TrailState& x, double d_min, double d_max, double neighbour_width, int samples = 16);

}  // namespace trail::tracker
