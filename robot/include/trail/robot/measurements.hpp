#pragma once
/// What the robot software receives: one tick's measurements, the lidars as
/// it knows them, and (for scoring only, never as an input) the truth.
/// Frames follow REP 103: the vehicle frame has x forward, y left, z up;
/// units are SI.

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "trail/tracker/types.hpp"

namespace trail::robot {

/// The wheel odometry's pose (m, rad): where the robot believes it is in the
/// frame its odometry started in.
struct OdometryPose {
  double x_m{0}, y_m{0}, yaw_rad{0};
};

/// The motion from `from` to `to`, in `from`'s vehicle frame (what a
/// tracker's prediction step takes).
inline tracker::PlanarMotion MotionBetween(const OdometryPose& from, const OdometryPose& to) {
  const double c = std::cos(from.yaw_rad), s = std::sin(from.yaw_rad);
  const double dx = to.x_m - from.x_m, dy = to.y_m - from.y_m;
  return {c * dx + s * dy, -s * dx + c * dy, std::remainder(to.yaw_rad - from.yaw_rad, 2 * std::numbers::pi)};
}

/// One lidar as the robot software knows it: its name, its pose in the
/// vehicle frame, and whether it sweeps the ground ahead (sagittal, as the
/// Hokuyo of Rasmussen et al. 2009) or sweeps the horizon (the SICK).
struct LidarMount {
  std::string name;
  Eigen::Isometry3d X_VS{Eigen::Isometry3d::Identity()};
  bool sagittal{false};
};

/// What the robot's sensors delivered for one tick of its software.
struct Measurements {
  /// When the frame was taken (s: simulated time, or the log's clock).
  double t_s{0};
  /// The wheel odometry's pose when the frame was taken, and its motion
  /// since the previous tick's frame (zero at the first tick after a start
  /// or a restart).
  OdometryPose odometry;
  tracker::PlanarMotion motion;
  /// The forward camera's picture (CV_8UC3 BGR), for software that works on it.
  cv::Mat camera;
  /// The downward fisheye pair's pictures (CV_8UC3 BGR), left and right.
  cv::Mat fisheye_left, fisheye_right;
  /// Every Kinect's colour and registered depth, in the rig's order.
  std::vector<tracker::KinectImage> kinects;
  /// Each lidar's newest scan since the previous tick, in the rig's order
  /// (nullopt: that lidar delivered none).
  std::vector<std::optional<tracker::PlanarScan>> scans;
};

/// The ground truth of one frame: what the bed scores the software's
/// estimate against. The software is shown it only after it has stepped.
struct Truth {
  /// The true trail's state in the robot frame (Rasmussen et al. 2011).
  tracker::TrailState state{0, 0, 0, 0};
  /// The true trail mask of the forward camera's picture (CV_8UC1, 255 on
  /// the tread; empty where the frame has none).
  cv::Mat camera_mask;
};

}  // namespace trail::robot
