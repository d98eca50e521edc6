#pragma once
/// Logs: everything the robot software saw, frame by frame, in a folder a
/// real robot's data can be put into too (docs/log-format.md). The bed
/// writes one with `run.record` (`trailbed run --record`); `trailbed replay`
/// reads it back into the same Measurements, so a recorded run replays bit
/// for bit.
///
///   log.yaml       format: trailbed-log 1; tracker: triangle | arc | kinect;
///                  cameras: [names] (kinect: the Kinects, in order);
///                  lidars: [{name, sagittal, X_VS, angle_min_rad,
///                  angle_increment_rad, range_min_m, range_max_m}]
///   camera.yaml    the forward camera's calibration (OpenCV YAML; triangle)
///   fisheye_left.yaml, fisheye_right.yaml   the fisheye pair's (arc)
///   <name>.yaml    each Kinect's (kinect; its registered colour and depth)
///   frames.csv     t_s,image,mask,segment,applied (triangle),
///                  t_s,image,image_right,segment,applied (arc) or
///                  t_s,image_0,depth_0,...,segment,applied (kinect; depth as
///                  16-bit PNG in millimetres, 0 = no return); paths relative
///                  to the folder; mask, segment and applied optional
///   odometry.csv   t_s,x_m,y_m,yaw_rad: the wheel odometry at each frame
///   truth.csv      optional: t_s,w_m,kappa_per_m,dx_m,theta_rad
///   scans_<lidar>.csv   frame,t_s,r0,r1,...: the scan the software got with
///                  frame number `frame` (0-based row of frames.csv), ranges
///                  in m as float32

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "trail/robot/measurements.hpp"
#include "trail/robot/robot_software.hpp"
#include "trail/specs/enums.hpp"

namespace trail::loop {

/// Writes a log as a run goes.
class LogWriter {
 public:
  /// The frames hold what `tracker`'s software takes; `calibration_files`
  /// (already written by the bed) are copied in, the Kinects' named after
  /// them; `lidars` are the rig's, in the order of the scans.
  LogWriter(const std::string& dir, specs::TrackerKind tracker, const std::vector<std::string>& calibration_files,
            const std::vector<robot::LidarMount>& lidars);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  /// One frame: the measurements the software took, the truth (the true
  /// mask of a forward camera frame, the true state), the segment, and
  /// whether its command took effect (false: the robot was put back before
  /// it did; the software saw the frame all the same).
  void Add(const robot::Measurements& measurements, const robot::Truth& truth, int segment, bool applied = true);
  /// Writes the CSV files and log.yaml (each atomically).
  void Close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One frame of a log.
struct LogFrame {
  robot::Measurements measurements;
  /// The truth, when the log has it (truth.csv, the mask column).
  std::optional<robot::Truth> truth;
  int segment{0};
  /// Whether the frame's command took effect (frames.csv `applied`).
  bool applied{true};
};

/// A log read and checked whole before anything runs: bad logs (a missing
/// file or column, a number that is not one, an image that does not
/// decode) throw common::InputError naming the file and the line.
class LogReader {
 public:
  explicit LogReader(const std::string& dir);
  ~LogReader();

  /// The tracker the log was recorded for (log.yaml `tracker`).
  specs::TrackerKind tracker() const;
  /// The calibration files in the folder, as the tracker reads them.
  std::string CalibrationPath(const std::string& name) const;
  /// The Kinects' names, in the frames' order (kinect logs).
  const std::vector<std::string>& cameras() const;
  /// The lidars the scans are of.
  const std::vector<robot::LidarMount>& lidars() const;

  size_t size() const;
  /// Frame `i` with its pictures decoded; the motion is the odometry's
  /// since the frame before in the same segment (zero at a segment's first).
  LogFrame Frame(size_t i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trail::loop
