#include "trail/specs/scenario.hpp"

#include <cmath>
#include <string>

#include "trail/common/validation.hpp"

namespace trail::specs {
namespace {

using common::Require;
using common::Within;

// Whether the physics rate is a whole multiple of `rate_hz`.
bool Divides(double physics_rate_hz, double rate_hz) {
  const double steps = physics_rate_hz / rate_hz;
  return std::abs(steps - std::round(steps)) <= 1e-9;
}

}  // namespace

void RobotSoftwareSpec::Validate() const {
  Require(plugin.empty() || python.empty(), "plugin", plugin, "must be empty when python is set (one or the other)");
  const size_t colon = python.find(':');
  Require(python.empty() || (colon != std::string::npos && colon > 0 && colon + 1 < python.size() &&
                             python.find(':', colon + 1) == std::string::npos),
          "python", python, "must be module:Class (e.g. my_tracker:Follower)");
}

void Scenario::Validate() const {
  Require(common::IsSafeName(name), "name", name, common::kSafeNameRule);
  Within("world", [&] { world.Validate(); });
  Within("light", [&] { light.Validate(); });
  Within("camera", [&] { camera.Validate(); });
  Within("robot", [&] { robot.Validate(); });
  Within("robot_software", [&] { robot_software.Validate(); });
  Within("proprioception", [&] { proprioception.Validate(); });
  Within("tracker", [&] { tracker.Validate(); });
  Within("tracker.arc", [&] { arc_tracker.Validate(); });
  Within("tracker.kinect", [&] { kinect_tracker.Validate(); });
  const std::string kind(Name(tracker_kind));
  Require(tracker_kind != TrackerKind::kArc || fisheye.enabled, "tracker.kind", kind,
          "needs fisheye.enabled: true (the arc tracker tracks on the left fisheye)");
  Require(tracker_kind != TrackerKind::kKinect || !kinects.empty(), "tracker.kind", kind,
          "needs at least one Kinect in kinects (the Kinect tracker's pair: kinects: [{side: left}, {side: right}])");
  if (tracker_kind == TrackerKind::kKinect)
    for (size_t i = 1; i < kinects.size(); ++i)
      Require(kinects[i].rate_hz == kinects[0].rate_hz, "kinects[" + std::to_string(i) + "].rate_hz", kinects[i].rate_hz,
              "must be kinects[0]'s rate (" + common::ValueText(kinects[0].rate_hz) +
                  " Hz) with tracker.kind kinect: the tracker takes their frames together");
  Within("planner", [&] { planner.Validate(); });
  Within("run", [&] { run.Validate(); });
  Within("population", [&] { population.Validate(); });
  Within("fisheye", [&] { fisheye.Validate(); });
  const std::string physics = " (" + common::ValueText(run.physics_rate_hz) + " Hz)";
  if (fisheye.enabled)
    Require(Divides(run.physics_rate_hz, fisheye.rate_hz), "fisheye.rate_hz", fisheye.rate_hz,
            "must divide run.physics_rate_hz" + physics);
  for (size_t i = 0; i < kinects.size(); ++i) {
    const std::string key = "kinects[" + std::to_string(i) + "]";
    Within(key, [&] { kinects[i].Validate(); });
    Require(Divides(run.physics_rate_hz, kinects[i].rate_hz), key + ".rate_hz", kinects[i].rate_hz,
            "must divide run.physics_rate_hz" + physics);
    for (size_t j = 0; j < i; ++j)
      Require(kinects[j].name != kinects[i].name, key + ".name", kinects[i].name,
              "must differ from every other Kinect's name");
  }
  for (size_t i = 0; i < lidars.size(); ++i) {
    const std::string key = "lidars[" + std::to_string(i) + "]";
    Within(key, [&] { lidars[i].Validate(); });
    for (size_t j = 0; j < i; ++j)
      Require(lidars[j].name != lidars[i].name, key + ".name", lidars[i].name,
              "must differ from every other lidar's name");
  }
  Require(Divides(run.physics_rate_hz, camera.rate_hz), "camera.rate_hz", camera.rate_hz,
          "must divide run.physics_rate_hz" + physics);
  const double camera_rate = tracker_kind == TrackerKind::kArc                         ? fisheye.rate_hz
                             : tracker_kind == TrackerKind::kKinect && !kinects.empty() ? kinects[0].rate_hz
                                                                                         : camera.rate_hz;
  Require(tracker_rate_hz > 0 && tracker_rate_hz <= camera_rate + 1e-9 && Divides(run.physics_rate_hz, tracker_rate_hz),
          "tracker.rate_hz", tracker_rate_hz,
          "must be positive, at most its camera's rate (" + common::ValueText(camera_rate) +
              " Hz) and divide run.physics_rate_hz" + physics);
  Require(run.distance_m <= 0 || run.start_s_m + run.distance_m <= world.trail.length_m - run.end_margin_m,
          "run.distance_m", run.distance_m, "must keep start_s_m + distance_m at most world.trail.length_m - end_margin_m");
  Require(run.start_s_m + run.end_margin_m < world.trail.length_m, "run.start_s_m", run.start_s_m,
          "must keep start_s_m + end_margin_m below world.trail.length_m");
}

}  // namespace trail::specs
