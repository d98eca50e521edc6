#pragma once
/// The plain values the trackers and the robot software exchange: the
/// trail's state, the odometry's motion, a lidar scan, a Kinect picture, a
/// command. Header-only (Eigen-free; OpenCV's core for the pictures), so a
/// plugin built against the installed interface needs nothing else of the
/// bed. Frames follow REP 103 (x forward, y left, z up); units are SI.

#include <opencv2/core.hpp>
#include <vector>

namespace trail::tracker {

/// Rasmussen et al. 2011's trail state (trail_state.hpp): width w (m),
/// curvature kappa (1/m, + turning left), the centreline's offset dx to
/// the left of the robot (m) and its direction theta relative to the
/// robot's heading (rad, counter-clockwise).
struct TrailState {
  double w{1.2}, kappa{0}, dx{0}, theta{0};
};

/// The robot's motion between two frames, from odometry: where the new
/// vehicle frame is in the old one (x, y in m; yaw in rad).
struct PlanarMotion {
  double x{0}, y{0}, yaw{0};
};

/// A planar scan as a scanner's driver delivers it: beam i at angle_min_rad
/// + i angle_increment_rad in the scanner's x-y plane; a range of
/// range_max_m or more is no return, below range_min_m too near.
struct PlanarScan {
  double angle_min_rad{0}, angle_increment_rad{0};
  float range_min_m{0}, range_max_m{0};
  std::vector<float> ranges;
};

/// One Kinect's picture as the robot receives it: colour and the depth
/// registered to it (the same view; any size of the same aspect).
struct KinectImage {
  cv::Mat bgr;    ///< CV_8UC3
  cv::Mat depth;  ///< CV_32F metres along the optical axis, 0 = no return
};

/// A (v, omega) command, as the RMP 400 accepts: forward speed (m/s) and
/// yaw rate (rad/s, counter-clockwise).
struct Command {
  double v_mps{0};
  double omega_radps{0};
};

}  // namespace trail::tracker
