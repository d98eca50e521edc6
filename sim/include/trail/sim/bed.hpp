#pragma once
/// The closed loop: world -> OSMesa camera (or the fisheye pair) -> seed
/// 000's tracker (or seed 001's arc tracker) -> planner -> Bullet RMP 400,
/// stepped in simulated time at fixed rates, with the ground-truth metrics
/// and the report of one run.

#include <Eigen/Core>
#include <algorithm>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "trail/sim/scenario.hpp"

namespace trail::sim {

/// One camera frame of a run, as written to trace.csv.
struct FrameRecord {
  double t_s{0};
  int segment{0};                                    // 0 until the first restart, then 1, ...
  double x_m{0}, y_m{0}, z_m{0}, yaw_rad{0};        // vehicle pose (truth)
  double s_m{0}, lateral_m{0}, heading_error_rad{0}, width_m{0};  // truth vs trail
  tracker::Triangle triangle;                        // estimate (image px)
  tracker::Cue cue{tracker::Cue::kLab};
  double likelihood{0};
  bool trail{false};
  double v_mps{0}, omega_radps{0};                   // command
  double overlap{0};                                 // estimate vs true mask
  double odom_x_m{0}, odom_y_m{0}, odom_yaw_rad{0};  // wheel odometry (world frame, from the start pose)
  double gyro_yaw_rate_radps{0};                     // gyro reading
  double exposure{0};                                // the camera's exposure for this frame
  // The true trail in the robot frame (seed 001's state; w is width_m):
  // curvature (+ left), the centreline's offset left of the robot, its
  // direction relative to the robot's heading (counter-clockwise).
  double trail_kappa_per_m{0}, trail_dx_m{0}, trail_theta_rad{0};
  // Seed 001's arc tracker's estimate of that state (tracker.kind arc; all
  // zero with the triangle tracker).
  tracker::TrailState arc{0, 0, 0, 0};
};

/// Wall time (s) spent per stage; reported, never used inside the loop.
struct StageTimes {
  double world_s{0}, render_s{0}, tracker_s{0}, physics_s{0}, lidar_s{0}, fisheye_s{0}, kinect_s{0};
  /// Time the loop stood still for the tracker's result (its critical path).
  double waiting_for_tracker_s{0};
};

/// One expectation of the scenario (`expect`) checked against a run.
struct ExpectationOutcome {
  /// The metric (or "failure_reason").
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
  std::string reason;               // what ended it (RunResult::failure_reason's names)
  std::string collision_with;       // for a collision: the asset run into
  double distance_m() const { return end_s_m - start_s_m; }
};

/// Outcome of one run.
struct RunResult {
  /// Arc length (m) covered along the centreline before the first failure.
  double autonomous_distance_m{0};
  /// Why the run ended: off_trail, collision, no_progress, tracker_lost,
  /// tipped_over (these only with run.mode until_failure), end_of_trail
  /// (the end of the route), time_limit, intervention_limit.
  std::string failure_reason;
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
  /// Median per-frame overlap of the estimated triangle with the true trail.
  double median_overlap{0};
  /// Fraction of frames in which the tracker reported a trail.
  double trail_reported_fraction{0};
  StageTimes stages;
  std::vector<FrameRecord> frames;
  /// Lidar scans taken (all lidars), fisheye pair frames rendered.
  long scans{0};
  long fisheye_frames{0};
  /// Kinect frames (all Kinects) and the sum of their valid-depth fractions.
  long kinect_frames{0};
  double kinect_valid_sum{0};
  /// Frames seed 002's tracker took, and the sum of the weight it gave the
  /// structural cues (seed 002 III's automatic weighting).
  long kinect_tracked_frames{0};
  double kinect_structure_weight_sum{0};
  std::uint64_t world_hash{0};
  /// The scenario's expectations checked against this run, in its order.
  std::vector<ExpectationOutcome> expectations;
  /// Every expectation met (true when there are none).
  bool passed() const;
};

/// The value of one of ExpectableMetrics() in `result` (nullopt when the
/// run has none, e.g. the Kinects' valid fraction of a run without Kinects).
std::optional<double> MetricValue(const RunResult& result, const std::string& metric);

/// Checks `expect` against `result`.
std::vector<ExpectationOutcome> CheckExpectations(const Expectations& expect, const RunResult& result);

/// How far a run has got, for a progress display.
struct RunProgress {
  double sim_time_s{0}, max_time_s{0};
  /// Arc length gained so far, and what is left to the end of the trail (m).
  double distance_m{0}, route_m{0};
  /// Fraction done: the larger of distance and time.
  double fraction() const {
    return std::min(1.0, std::max(route_m > 0 ? distance_m / route_m : 0.0, max_time_s > 0 ? sim_time_s / max_time_s : 0.0));
  }
};

/// Runs `scenario` until its first failure. When `out_dir` is not empty, it
/// holds afterwards: camera.yaml (the calibration the tracker read),
/// trace.csv, overlays/*.png, lidar_<name>.csv when run.record_scans, and
/// report.json (written last, atomically).
/// `progress`, when given, is called once per simulated second (it cannot
/// change the run).
RunResult RunScenario(const Scenario& scenario, const std::string& out_dir,
                      const std::function<void(const RunProgress&)>& progress = {});

/// Draws the estimated triangle (red LAB, green AB, blue L) and the true
/// trail's outline (yellow) on a copy of `bgr`.
cv::Mat DrawOverlay(const cv::Mat& bgr, const cv::Mat& trail_mask,
                    const tracker::TriangleEstimate& estimate, const std::string& caption);

/// Draws the arc tracker's estimated region (its cue's colour) and the true
/// state's region (yellow) over [d_min, d_max], through the calibrated
/// fisheye, on a copy of `bgr`.
cv::Mat DrawArcOverlay(const cv::Mat& bgr, const tracker::FisheyeModel& camera, const tracker::TrailState& truth,
                       const tracker::ArcEstimate& estimate, double d_min, double d_max, const std::string& caption);

/// Seed 002's view of one frame: the Kinects' pictures side by side with the
/// estimated (red; thick when reported as trail) and true (yellow) regions
/// over [d_min, d_max] projected through their calibrations, and under them
/// the tracker's three vehicle-coordinate maps (mode label, height MAD,
/// normal MAD of `maps`, the tracker's of that frame; x forward up the
/// page) with the same two outlines.
cv::Mat DrawKinectOverlay(const std::vector<cv::Mat>& pictures, const tracker::KinectTracker& tracker,
                          const tracker::KinectMaps& maps, const tracker::TrailState& truth,
                          const tracker::KinectEstimate& estimate, const std::string& caption);

}  // namespace trail::sim
