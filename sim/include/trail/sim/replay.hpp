#pragma once
/// Open-loop replay: the robot's software (seed 000's triangle tracker and
/// its planner, seed 001's arc tracker or seed 002's Kinect tracker and
/// their planner) run over a
/// recorded log — images, calibration, odometry — so the same regression
/// runs on a real robot's data. `trailbed run --record` writes such a log.
///
/// A log is a folder (docs in README, "Logs and replay"):
///   log.yaml        format: trailbed-log 1; tracker: triangle | arc | kinect;
///                   cameras: [names] (kinect: the Kinects, in order)
///   camera.yaml     the forward camera's calibration (OpenCV YAML; triangle)
///   fisheye_left.yaml, fisheye_right.yaml   the fisheye pair's (arc)
///   <name>.yaml     each Kinect's (kinect; its registered colour and depth)
///   frames.csv      t_s,image[,image_right][,mask][,segment]: one row a frame,
///                   paths relative to the folder; kinect:
///                   t_s,image_0,depth_0[,image_1,depth_1 ...][,segment], the
///                   depth 16-bit PNG in millimetres (0 = no return)
///   odometry.csv    t_s,x_m,y_m,yaw_rad: the wheel odometry's pose at each
///                   frame (its first row at the first frame)
///   truth.csv       optional: t_s,w_m,kappa_per_m,dx_m,theta_rad, the true
///                   trail state in the robot frame at each frame (scoring)

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "trail/sim/scenario.hpp"
#include "trail/tracker/trail_state.hpp"

namespace trail::sim {

/// Writes a log as a run goes (the bed's `run.record`).
class LogWriter {
 public:
  /// `tracker_kind` triangle, arc or kinect; the calibration files are
  /// copied from `calibration_files` (already written by the bed; kinect:
  /// one per Kinect, in the frames' order, named after it).
  LogWriter(const std::string& dir, const std::string& tracker_kind, const std::vector<std::string>& calibration_files);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;
  /// One frame: the image(s) the tracker got, the odometry pose then, the
  /// truth, the segment (restarts) and, for the triangle tracker, the true
  /// trail mask (for overlap; empty: none).
  void Add(double t_s, const cv::Mat& image, const cv::Mat& image_right, const cv::Mat& mask, double odom_x_m,
           double odom_y_m, double odom_yaw_rad, const tracker::TrailState& truth, int segment);
  /// One frame of the Kinect tracker: every Kinect's picture and depth.
  void AddKinect(double t_s, const std::vector<tracker::KinectImage>& frames, double odom_x_m, double odom_y_m,
                 double odom_yaw_rad, const tracker::TrailState& truth, int segment);
  /// Writes the CSV files (atomically).
  void Close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct ReplayResult {
  int frames{0};
  /// Frames the tracker reported a trail on.
  int reported{0};
  /// Median overlap with the truth (triangle: the masks; arc: the true
  /// state's region); negative when the log has no truth.
  double median_overlap{-1};
  /// Arc tracker with truth: median absolute errors.
  double median_dx_error_m{-1}, median_theta_error_deg{-1}, median_w_error_m{-1};
  /// Tracker + planner wall time per frame (s).
  double tracker_s_per_frame{0};
};

/// Replays `log_dir` with the tracker and planner options of `scenario`
/// (its tracker.kind must be the log's); writes <out>/replay.csv (one row a
/// frame: the estimate and the command) and replay.json. Bad logs throw
/// ScenarioError naming the file, the line and what is wrong.
ReplayResult ReplayLog(const std::string& log_dir, const Scenario& scenario, const std::string& out_dir);

}  // namespace trail::sim
