#pragma once
/// What one closed-loop run produced: every frame the robot software took,
/// the segments it drove on its own, why the run ended, the metrics of the
/// registry (trail::specs::Metrics) and the scenario's expectations checked
/// against them. Filled by the loop, written and read by the reports and the
/// batch runners.

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "trail/specs/enums.hpp"
#include "trail/specs/metrics.hpp"
#include "trail/specs/run.hpp"

namespace trail::report {

/// The trail's state in the robot frame (Rasmussen et al. 2011): width,
/// curvature (+ left), the centreline's offset left of the robot, its
/// direction relative to the robot's heading (counter-clockwise).
struct TrailStateValues {
  double w_m{0}, kappa_per_m{0}, dx_m{0}, theta_rad{0};
};

/// One frame the robot software took, as trace.csv has it.
struct FrameRecord {
  /// When the frame was taken (s, simulated) and the segment it belongs to
  /// (0 until the first restart, then 1, ...).
  double t_s{0};
  int segment{0};
  /// The vehicle's true pose then (world frame; yaw counter-clockwise from x).
  double x_m{0}, y_m{0}, z_m{0}, yaw_rad{0};
  /// Where that is on the trail: arc length, offset left of the centreline,
  /// heading error against the trail, the trail's width there.
  double s_m{0}, lateral_m{0}, heading_error_rad{0}, width_m{0};
  /// What the robot software reported: the cue it used (its own name, may
  /// be empty), its confidence, whether it sees a trail.
  std::string cue;
  double likelihood{0};
  bool trail{false};
  /// Its estimate of the trail's state in the robot frame, when it
  /// estimates one (the arc and Kinect trackers).
  std::optional<TrailStateValues> estimate;
  /// Its own trace columns (RunResult::software_columns), in their order.
  std::vector<double> software;
  /// The command it gave.
  double v_mps{0}, omega_radps{0};
  /// Its estimate against the truth, in [0, 1] (the robot software's own
  /// measure: the triangle against the true mask, the arc's region against
  /// the true state's).
  double overlap{0};
  /// Wheel odometry (world frame, from the segment's start pose) and the
  /// gyro's yaw rate at the frame.
  double odom_x_m{0}, odom_y_m{0}, odom_yaw_rad{0};
  double gyro_yaw_rate_radps{0};
  /// The exposure the frame's camera used.
  double exposure{0};
  /// The true trail in the robot frame (w is width_m).
  double trail_kappa_per_m{0}, trail_dx_m{0}, trail_theta_rad{0};

  /// The software's trace value named `column`, or nullopt.
  std::optional<double> Software(const std::vector<std::string>& columns, const std::string& column) const;
};

/// Wall time (s) spent per stage; reported, never used inside the loop.
struct StageTimes {
  double world_s{0}, render_s{0}, tracker_s{0}, physics_s{0}, lidar_s{0}, fisheye_s{0}, kinect_s{0};
  /// Time the loop stood still for the tracker's result (its critical path).
  double waiting_for_tracker_s{0};
};

/// One expectation of the scenario (`expect`) checked against a run.
struct ExpectationOutcome {
  /// The metric's name (or "failure_reason").
  std::string metric;
  bool passed{false};
  /// What was expected and what the run gave, e.g. "autonomous_distance_m
  /// = 212.4, expected >= 300 (88 short)".
  std::string message;
};

/// A stretch the robot drove on its own: from the start or a restart to
/// the failure that ended it (or the end of the route).
struct Segment {
  double start_s_m{0}, end_s_m{0};  // arc length where it began, and the farthest it reached
  double start_t_s{0}, end_t_s{0};
  specs::FailureReason reason{specs::FailureReason::kNone};  // what ended it
  std::string collision_with;  // for a collision: the asset run into
  double distance_m() const { return end_s_m - start_s_m; }
};

/// Outcome of one run.
struct RunResult {
  /// Arc length (m) covered along the centreline before the first failure.
  double autonomous_distance_m{0};
  /// Why the run ended (off_trail ... tipped_over only with run.mode
  /// until_failure; end_of_trail, time_limit, intervention_limit).
  specs::FailureReason failure_reason{specs::FailureReason::kNone};
  /// Every stretch driven on its own (one with until_failure); the sum of
  /// their distances, the longest, the restarts between them, and restarts
  /// per km of autonomous distance (the papers' live-run figures).
  std::vector<Segment> segments;
  double total_autonomous_distance_m{0};
  double longest_segment_m{0};
  int interventions{0};
  double interventions_per_km{0};
  /// For a collision (the run's first): the asset the robot's body ran
  /// into (e.g. "log"), where (m, world) and at what speed (m/s).
  std::string collision_with;
  Eigen::Vector3d collision_at_m{0, 0, 0};
  double collision_speed_mps{0};
  /// Odometry's position error (m) against the true pose at the end of
  /// each segment, per metre driven (summed over segments).
  double odometry_drift_per_m{0};
  double sim_time_s{0};
  double wall_time_s{0};
  /// sim_time_s / wall_time_s.
  double real_time_factor{0};
  /// Median per-frame overlap of the estimate with the true trail.
  double median_overlap{0};
  /// Fraction of frames in which the robot software reported a trail.
  double trail_reported_fraction{0};
  StageTimes stages;
  /// The names of the robot software's own trace columns.
  std::vector<std::string> software_columns;
  std::vector<FrameRecord> frames;
  /// Lidar scans taken (all lidars), fisheye pair frames rendered.
  long scans{0};
  long fisheye_frames{0};
  /// Kinect frames (all Kinects) and the sum of their valid-depth fractions.
  long kinect_frames{0};
  double kinect_valid_sum{0};
  std::uint64_t world_hash{0};
  /// The scenario's expectations checked against this run, in its order.
  std::vector<ExpectationOutcome> expectations;
  /// Every expectation met (true when there are none).
  bool passed() const;
};

/// The value of `metric` in `result` (nullopt when the run has none, e.g.
/// the Kinects' valid fraction of a run without Kinects).
std::optional<double> MetricValue(const RunResult& result, specs::Metric metric);

/// Checks `expect` against `result`.
std::vector<ExpectationOutcome> CheckExpectations(const specs::Expectations& expect, const RunResult& result);

}  // namespace trail::report
