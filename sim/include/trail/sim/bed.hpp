#pragma once
/// The closed loop: world -> OSMesa camera (or the fisheye pair) -> seed
/// 000's tracker (or seed 001's arc tracker) -> planner -> Bullet RMP 400,
/// stepped in simulated time at fixed rates, with the ground-truth metrics
/// and the report of one run.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "trail/sim/scenario.hpp"

namespace trail::sim {

/// One camera frame of a run, as written to trace.csv.
struct FrameRecord {
  double t_s{0};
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

/// Outcome of one run.
struct RunResult {
  /// Arc length (m) covered along the centreline before the run ended.
  double autonomous_distance_m{0};
  /// off_trail, collision, no_progress, tracker_lost, tipped_over,
  /// end_of_trail, time_limit.
  std::string failure_reason;
  /// For a collision: the asset the robot's body ran into (e.g. "log"),
  /// where (m, world) and at what speed (m/s).
  std::string collision_with;
  Eigen::Vector3d collision_at_m{0, 0, 0};
  double collision_speed_mps{0};
  /// Odometry's position error (m) against the true pose when the run ended,
  /// per metre driven.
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
  std::uint64_t world_hash{0};
};

/// Runs `scenario` until its first failure. When `out_dir` is not empty, it
/// holds afterwards: camera.yaml (the calibration the tracker read),
/// trace.csv, overlays/*.png, lidar_<name>.csv when run.record_scans, and
/// report.json (written last, atomically).
RunResult RunScenario(const Scenario& scenario, const std::string& out_dir);

/// Draws the estimated triangle (red LAB, green AB, blue L) and the true
/// trail's outline (yellow) on a copy of `bgr`.
cv::Mat DrawOverlay(const cv::Mat& bgr, const cv::Mat& trail_mask,
                    const tracker::TriangleEstimate& estimate, const std::string& caption);

/// Draws the arc tracker's estimated region (its cue's colour) and the true
/// state's region (yellow) over [d_min, d_max], through the calibrated
/// fisheye, on a copy of `bgr`.
cv::Mat DrawArcOverlay(const cv::Mat& bgr, const tracker::FisheyeModel& camera, const tracker::TrailState& truth,
                       const tracker::ArcEstimate& estimate, double d_min, double d_max, const std::string& caption);

}  // namespace trail::sim
