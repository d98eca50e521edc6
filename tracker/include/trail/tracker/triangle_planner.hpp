#pragma once
/// A first controller for the image-triangle tracker: the triangle's bottom
/// midpoint and apex are taken to the ground through the camera calibration,
/// giving the trail's centreline ahead in vehicle coordinates; the robot
/// follows it by pure pursuit at constant speed, slowing as the tracker's
/// confidence drops and stopping when it reports no trail.

#include <Eigen/Core>

#include "trail/tracker/pinhole_camera.hpp"
#include "trail/tracker/triangle_tracker.hpp"
#include "trail/tracker/types.hpp"

namespace trail::tracker {

struct PlannerOptions {
  /// Cruise speed (m/s) at full confidence. In [0, 8].
  double speed_mps{0.75};
  /// Pure-pursuit look-ahead (m) along the estimated centreline. In [0.2, 50].
  double lookahead_m{2.5};
  /// An apex whose ray meets the ground farther than this (or not at all)
  /// gives only the centreline's direction (m). In [1, 500].
  double max_range_m{15.0};
  /// Largest commanded turn rate (rad/s). In (0, 10].
  double max_turn_rate_radps{1.0};
  /// Confidence at or above which the robot drives at full speed; below it
  /// the speed falls linearly to min_speed_fraction at the tracker's
  /// threshold. In [0, 1].
  double full_speed_confidence{0.7};
  /// Fraction of the cruise speed kept just above the threshold. In [0, 1].
  double min_speed_fraction{0.4};
  /// Lidar obstacles (the arc planner): the robot's half width plus a
  /// clearance (m, in [0.1, 3]); an obstacle inside the trail region nearer
  /// than stop_distance_m (m, in [0, 20]) with no room beside it stops the
  /// robot, one farther on moves the aim to the side with room.
  double clearance_half_width_m{0.5};
  double stop_distance_m{1.5};
  /// Hits this close inside the tread's edges are its border's foliage, not
  /// obstacles (m, in [0, 2]).
  double edge_tolerance_m{0.2};
  /// Whether the bed hands the arc planner the lidar's obstacles. Off by
  /// default: the SICK, 0.5 m up, reads tall grass leaning over the tread as
  /// obstacles, and the robot then stops where a real one pushes through
  /// (measured on omni_rig: no_progress at 27 m with it, the end at 229 m
  /// without).
  bool avoid_lidar_obstacles{false};

  void Validate() const;
};

/// The trail centreline ahead as the planner sees it (vehicle frame).
struct TrailLine {
  bool valid{false};
  Eigen::Vector2d near{0, 0};  ///< ground point under the triangle's bottom midpoint (m)
  Eigen::Vector2d direction{1, 0};  ///< unit direction of the centreline
  double lateral_offset_m{0};  ///< vehicle origin's signed distance from it, + left
  double heading_rad{0};  ///< its angle from the vehicle's x axis, + left
};

/// Trail line of a triangle estimate through a calibrated camera.
TrailLine TriangleToTrailLine(const TriangleEstimate& estimate, const PinholeCamera& camera,
                              double max_range_m);

class TrianglePlanner {
 public:
  TrianglePlanner(PlannerOptions options, double confidence_threshold);
  /// Command for one tracker estimate.
  Command Plan(const TriangleEstimate& estimate, const PinholeCamera& camera) const;
  const PlannerOptions& options() const { return options_; }

 private:
  PlannerOptions options_;
  double threshold_;
};

}  // namespace trail::tracker
