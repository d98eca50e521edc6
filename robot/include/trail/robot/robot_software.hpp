#pragma once
/// The robot software: what sits on the robot between its sensors and its
/// motors. The bed's closed loop, the replay of a log and the offline
/// evaluations all drive it through this one interface, so the three
/// trackers of the papers and a user's own software are run, recorded,
/// scored and reported the same way.
///
/// A tick: the bed delivers the newest frame of the sensor the software
/// runs on (Frames()) with the odometry and the lidars' newest scans, in
/// simulated time; the software returns a command and what it saw; the
/// command takes effect after the scenario's latency. Between ticks nothing
/// of the software runs. Step() runs on a thread of its own, never two at a
/// time; Overlap() and Overlay() are called on the same thread right after
/// the Step() whose estimate they score or draw, with that frame's truth.
///
/// A deterministic software (no wall clock, its random streams seeded)
/// gives bit-identical runs.

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "trail/robot/measurements.hpp"
#include "trail/tracker/types.hpp"

namespace trail::robot {

/// The sensor whose frames a software's ticks take.
enum class FrameSource {
  kForwardCamera,  ///< the forward perspective camera (Measurements::camera)
  kFisheyePair,    ///< the downward fisheye pair (fisheye_left, fisheye_right)
  kKinects,        ///< every Kinect of the rig, together (kinects)
};

/// What one tick gave.
struct SoftwareOutput {
  /// The command for the robot: forward speed (m/s) and yaw rate (rad/s,
  /// counter-clockwise).
  tracker::Command command;
  /// Whether it sees a trail (the bed's tracker_lost rule counts the time
  /// it does not) and how sure it is (its likelihood or confidence).
  bool trail{false};
  double likelihood{0};
  /// The cue or mode it used, for the trace and overlays ("" if none).
  std::string cue;
  /// Its estimate of the trail's state in the robot frame, when it makes
  /// one (reports show its errors against the truth).
  std::optional<tracker::TrailState> state;
  /// The values of TraceColumns(), in their order.
  std::vector<double> trace;
};

class RobotSoftware {
 public:
  virtual ~RobotSoftware() = default;

  /// The sensor its ticks take frames of.
  virtual FrameSource Frames() const = 0;
  /// The names of the columns it adds to trace.csv (and replay.csv).
  virtual std::vector<std::string> TraceColumns() const = 0;
  /// One tick: the measurements in, a command and what it saw out.
  virtual SoftwareOutput Step(const Measurements& measurements) = 0;
  /// Starts afresh: a person has put the robot back on the trail.
  virtual void Reset() = 0;

  /// The bed's score of the last Step's estimate against the frame's
  /// truth, in [0, 1] (1: the estimated and the true trail regions agree).
  virtual double Overlap(const Truth& truth) const = 0;
  /// The last Step's estimate drawn over the picture it worked on, with the
  /// truth, for a person; empty when it has no picture to draw.
  virtual cv::Mat Overlay(const Measurements& measurements, const Truth& truth, const std::string& caption) const = 0;
};

}  // namespace trail::robot
