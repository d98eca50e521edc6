#pragma once
/// A scenario: everything that defines one closed-loop run, as plain
/// structs with SI units and in-class defaults. The YAML reader is
/// trail::scenario's; the systems that use each part (renderer, sensors,
/// physics, the robot software) are their layers'. Nothing here draws,
/// simulates or parses.

#include <cstdint>
#include <string>
#include <vector>

#include "trail/specs/camera.hpp"
#include "trail/specs/enums.hpp"
#include "trail/specs/fisheye.hpp"
#include "trail/specs/kinect.hpp"
#include "trail/specs/lidar.hpp"
#include "trail/specs/light.hpp"
#include "trail/specs/proprioception.hpp"
#include "trail/specs/robot.hpp"
#include "trail/specs/run.hpp"
#include "trail/tracker/arc_tracker.hpp"
#include "trail/tracker/kinect_tracker.hpp"
#include "trail/tracker/triangle_planner.hpp"
#include "trail/tracker/triangle_tracker.hpp"
#include "trail/worlds/world.hpp"

namespace trail::specs {

/// Free-form settings handed to a plugin (`robot_software.config`): any
/// YAML map, kept as its JSON text.
struct PluginConfig {
  std::string json{"{}"};
};

/// The user's own robot software in place of the built-in tracker of
/// `tracker.kind` (`robot_software`), on the same sensor: a shared library
/// built against the installed trailbed package (trail/robot/plugin.hpp).
struct RobotSoftwareSpec {
  /// The library's path, relative to the file that names it (empty: the
  /// built-in tracker).
  std::string plugin;
  /// Or a Python class, "module:Class" (the module found beside the
  /// scenario's file or on PYTHONPATH), run through the bed's Python bridge.
  std::string python;
  PluginConfig config;

  /// Throws common::ValidationError: not both, and python as module:Class.
  void Validate() const;
};

struct Scenario {
  /// Name used in reports. A scenario file that does not set it (itself,
  /// not through an include) is named after the file.
  std::string name{"default"};
  /// Seed of every random stream of the run (world, sensors, tracker).
  std::uint64_t seed{1};
  worlds::WorldSpec world;
  LightSpec light;
  CameraSpec camera;
  /// The downward fisheye stereo pair of the arc tracker's rig (off unless
  /// enabled).
  FisheyeRigSpec fisheye;
  /// Kinect-style RGB-D cameras (none unless listed).
  std::vector<KinectSpec> kinects;
  /// Laser scanners on the robot (none unless listed); each scans at its own
  /// rate, at the first physics step at or after each of its scan times.
  std::vector<LidarSpec> lidars;
  RobotSpec robot;
  ProprioceptionSpec proprioception;
  /// Which robot software steers (`tracker.kind`): the triangle tracker on
  /// the forward camera, the arc tracker on the left fisheye (needs
  /// fisheye.enabled), or the Kinect tracker on the listed Kinects (needs at
  /// least one, all at one rate); the forward camera is rendered only for
  /// the triangle tracker.
  TrackerKind tracker_kind{TrackerKind::kTriangle};
  /// The rate (Hz) the tracker runs at (`tracker.rate_hz`; the arc tracker's
  /// live target): at each tick it takes the newest frame of its camera (the
  /// forward camera, the fisheye pair or the Kinects), frames it has no time
  /// for are dropped. At most its camera's rate; must divide
  /// run.physics_rate_hz.
  double tracker_rate_hz{8.0};
  /// The triangle tracker (`tracker`).
  tracker::TriangleTrackerOptions tracker;
  /// The arc tracker (`tracker.arc`).
  tracker::ArcTrackerOptions arc_tracker;
  /// The Kinect tracker (`tracker.kinect`).
  tracker::KinectTrackerOptions kinect_tracker;
  tracker::PlannerOptions planner;
  RobotSoftwareSpec robot_software;
  RunSpec run;
  /// The worlds a suite runs it on (`population`; one by default).
  PopulationSpec population;
  /// What the run must achieve (`expect`; none by default).
  Expectations expect;
  /// The files this scenario was read from: itself, then what it includes,
  /// nearest first (empty for a scenario parsed from text).
  std::vector<std::string> files;

  /// Checks every part; throws common::ValidationError whose key is the
  /// scenario key path ("camera.width", "lidars[1].rate_hz").
  void Validate() const;
};

}  // namespace trail::specs
