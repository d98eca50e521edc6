#pragma once
/// The robot software a scenario names (`tracker.kind`), built from the
/// calibrations its sensors' files give, as a real robot would build it.

#include <memory>
#include <optional>
#include <vector>

#include "trail/robot/robot_software.hpp"
#include "trail/specs/scenario.hpp"
#include "trail/tracker/fisheye_model.hpp"
#include "trail/tracker/pinhole_camera.hpp"

namespace trail::loop {

/// What the robot knows of its sensors.
struct RigCalibration {
  /// The forward camera (the triangle tracker).
  std::optional<tracker::PinholeCamera> camera;
  /// The fisheye pair (the arc tracker; the right one for its structure cue).
  std::optional<tracker::FisheyeModel> fisheye_left, fisheye_right;
  /// The Kinects, in the scenario's order (the Kinect tracker).
  std::vector<tracker::PinholeCamera> kinects;
  /// The lidars, in the scenario's order.
  std::vector<robot::LidarMount> lidars;
};

/// The software of `scenario.tracker_kind` with the scenario's tracker and
/// planner options; throws std::invalid_argument when a calibration it
/// needs is missing.
std::unique_ptr<robot::RobotSoftware> MakeRobotSoftware(const specs::Scenario& scenario,
                                                        const RigCalibration& calibration);

/// The sensor the software of `kind` runs on.
robot::FrameSource FrameSourceOf(specs::TrackerKind kind);

}  // namespace trail::loop
