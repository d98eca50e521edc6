#include "trail/loop/robot_software_factory.hpp"

#include <stdexcept>

#include "trail/loop/plugin.hpp"
#include "trail/robot/rigs.hpp"

namespace trail::loop {

robot::FrameSource FrameSourceOf(specs::TrackerKind kind) {
  switch (kind) {
    case specs::TrackerKind::kTriangle: return robot::FrameSource::kForwardCamera;
    case specs::TrackerKind::kArc: return robot::FrameSource::kFisheyePair;
    case specs::TrackerKind::kKinect: return robot::FrameSource::kKinects;
  }
  return robot::FrameSource::kForwardCamera;
}

std::unique_ptr<robot::RobotSoftware> MakeRobotSoftware(const specs::Scenario& s, const RigCalibration& c) {
  if (!s.robot_software.plugin.empty() || !s.robot_software.python.empty()) return LoadPlugin(s, c);
  switch (s.tracker_kind) {
    case specs::TrackerKind::kTriangle:
      if (!c.camera) throw std::invalid_argument("the triangle tracker needs the forward camera's calibration");
      return std::make_unique<robot::TriangleRig>(s.tracker, s.planner, *c.camera);
    case specs::TrackerKind::kArc:
      if (!c.fisheye_left) throw std::invalid_argument("the arc tracker needs the left fisheye's calibration");
      return std::make_unique<robot::ArcRig>(s.arc_tracker, s.planner, *c.fisheye_left, c.fisheye_right, c.lidars);
    case specs::TrackerKind::kKinect:
      if (c.kinects.empty()) throw std::invalid_argument("the Kinect tracker needs the Kinects' calibrations");
      return std::make_unique<robot::KinectRig>(s.kinect_tracker, s.planner, c.kinects, c.lidars);
  }
  throw std::invalid_argument("unknown tracker kind");
}

}  // namespace trail::loop
