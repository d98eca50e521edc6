#pragma once
/// A scenario: everything that defines one closed-loop run, as plain
/// structs with SI units and in-class defaults, loaded from strict YAML
/// (unknown keys, wrong types and out-of-range values are errors that name
/// the file, the key and the allowed values).

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "trail/sim/camera.hpp"
#include "trail/sim/fisheye.hpp"
#include "trail/sim/kinect.hpp"
#include "trail/sim/lidar.hpp"
#include "trail/sim/proprioception.hpp"
#include "trail/sim/renderer.hpp"
#include "trail/sim/robot.hpp"
#include "trail/tracker/arc_tracker.hpp"
#include "trail/tracker/triangle_planner.hpp"
#include "trail/tracker/triangle_tracker.hpp"
#include "trail/worlds/world.hpp"

namespace trail::sim {

/// How a run is stepped and when it ends.
struct RunSpec {
  /// Physics rate (Hz); one Bullet sub-step per step. In [200, 5000].
  double physics_rate_hz{200.0};
  /// Time (s) from a camera frame to the moment the command computed from it
  /// takes effect: the robot's compute and actuation latency. A multiple of
  /// the physics step, in [0, 2]. While the command is pending the
  /// simulation goes on with the previous one (and the bed renders the next
  /// frame while the tracker works: with at least one camera period of
  /// latency, both cores are kept busy).
  double command_latency_s{0.1};
  /// Simulated time limit (s). In (0, 1e6].
  double max_time_s{900.0};
  /// Arc length (m) along the trail where the robot starts. >= 0.
  double start_s_m{1.0};
  /// Failure when a footprint corner is farther than this outside the
  /// trail's edge (m). >= 0.
  double off_trail_margin_m{0.5};
  /// Failure when the robot gains less than no_progress_distance_m of arc
  /// length in no_progress_time_s.
  double no_progress_time_s{15.0};
  double no_progress_distance_m{0.5};
  /// Failure when the tracker reports no trail for longer than this (s).
  double lost_time_s{3.0};
  /// The run ends successfully this far (m) before the end of the trail.
  double end_margin_m{10.0};
  /// Failure when roll or pitch exceeds this (deg). In (0, 90].
  double tip_over_deg{45.0};
  /// Write an overlay PNG every this many simulated seconds (0: none).
  double overlay_every_s{10.0};
  /// Write every lidar scan to lidar_<name>.csv (large: a SICK at 75 Hz
  /// writes 4.5 k scans a minute).
  bool record_scans{false};

  void Validate() const;
};

struct Scenario {
  /// Name used in reports.
  std::string name{"default"};
  /// Seed of every random stream of the run (world, tracker).
  std::uint64_t seed{1};
  worlds::WorldSpec world;
  LightSpec light;
  CameraSpec camera;
  /// Seed 001's downward fisheye stereo pair (off unless enabled).
  FisheyeRigSpec fisheye;
  /// Seed 002's Kinect-style RGB-D cameras (none unless listed).
  std::vector<KinectSpec> kinects;
  /// Laser scanners on the robot (none unless listed); each scans at its own
  /// rate, at the first physics step at or after each of its scan times.
  std::vector<LidarSpec> lidars;
  RobotSpec robot;
  ProprioceptionSpec proprioception;
  /// Which tracker steers (`tracker.kind`): "triangle", seed 000's on the
  /// forward camera, or "arc", seed 001's on the left fisheye (needs
  /// fisheye.enabled; the forward camera is then not rendered).
  std::string tracker_kind{"triangle"};
  tracker::TriangleTrackerOptions tracker;
  /// Seed 001's arc tracker (`tracker.arc`).
  tracker::ArcTrackerOptions arc_tracker;
  tracker::PlannerOptions planner;
  RunSpec run;

  /// Checks every part; throws std::invalid_argument naming the key.
  void Validate() const;
};

/// Bad scenario input: the message names the file, the key and the rule.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses YAML text; `source` names it in error messages.
Scenario ParseScenario(const std::string& yaml_text, const std::string& source);
/// Reads and parses a scenario file.
Scenario LoadScenario(const std::string& path);
/// The embedded default scenario (a copy of scenarios/default.yaml).
Scenario DefaultScenario();
/// Text of the embedded default scenario.
const std::string& DefaultScenarioText();

}  // namespace trail::sim
