#pragma once
/// A scenario: everything that defines one closed-loop run, as plain
/// structs with SI units and in-class defaults, loaded from strict YAML
/// (unknown keys, wrong types and out-of-range values are errors that name
/// the file, the key and the allowed values).

#include <cstdint>
#include <optional>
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
#include "trail/tracker/kinect_tracker.hpp"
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
  /// Write video.mp4: every tracker frame with its overlay, shown in
  /// report.html. Off by default: H.264 encoding costs about 40 % of a
  /// run's wall time on two cores.
  bool video{false};
  /// Write log/: every tracker frame's image(s), the calibration, the
  /// odometry and the truth, the folder `trailbed replay` reads
  /// (`trailbed run --record`).
  bool record{false};
  /// How the run goes on after a failure: "until_failure" (it ends there),
  /// "restarts" (as in the papers' live runs, a person puts the robot back
  /// on the centreline restart_advance_m past the farthest point it reached,
  /// facing along the trail, and it goes on to the end of its route), or
  /// "fixed_distance" (restarts over a route of exactly distance_m).
  std::string mode{"until_failure"};
  /// Length (m) of the route from start_s_m (0: to the end of the trail, less
  /// end_margin_m). Required (> 0) by fixed_distance. >= 0.
  double distance_m{0.0};
  /// Where a restart puts the robot: this far (m) past the farthest arc
  /// length it reached (past the log it ran into). In [0, 50].
  double restart_advance_m{2.0};
  /// The run ends (intervention_limit) at this many restarts. >= 1.
  int max_interventions{100};

  void Validate() const;
};

/// A bound on one metric of a run's report (`expect.<metric>: {min, max}`).
struct MetricBound {
  std::string metric;
  std::optional<double> min, max;
};

/// What a run must achieve to pass (`expect`): what a regression scenario
/// promises, so that a drop is caught.
struct Expectations {
  /// Bounds on report metrics, in the order the file gives them.
  std::vector<MetricBound> bounds;
  /// `expect.failure_reason: [..]`: the run must end for one of these
  /// reasons (empty: any).
  std::vector<std::string> failure_reasons;

  bool empty() const { return bounds.empty() && failure_reasons.empty(); }
};

/// The metrics `expect` may bound: the deterministic numbers of a run's
/// report (never wall time).
const std::vector<std::string>& ExpectableMetrics();
/// The reasons a run ends (RunResult::failure_reason).
const std::vector<std::string>& FailureReasons();

struct Scenario {
  /// Name used in reports. A scenario file that does not set it (itself,
  /// not through an include) is named after the file.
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
  /// forward camera, "arc", seed 001's on the left fisheye (needs
  /// fisheye.enabled), or "kinect", seed 002's on the listed Kinects (needs
  /// at least one, all at one rate); the forward camera is rendered only
  /// for the triangle tracker.
  std::string tracker_kind{"triangle"};
  /// The rate (Hz) the tracker runs at (`tracker.rate_hz`; seed 001's live
  /// target): at each tick it takes the newest frame of its camera (the
  /// forward camera, or the fisheye pair), frames it has no time for are
  /// dropped. At most its camera's rate; must divide run.physics_rate_hz.
  double tracker_rate_hz{8.0};
  tracker::TriangleTrackerOptions tracker;
  /// Seed 001's arc tracker (`tracker.arc`).
  tracker::ArcTrackerOptions arc_tracker;
  /// Seed 002's Kinect tracker (tracker.kind: kinect), on the listed Kinects.
  tracker::KinectTrackerOptions kinect_tracker;
  tracker::PlannerOptions planner;
  RunSpec run;
  /// What the run must achieve (`expect`; none by default).
  Expectations expect;
  /// The files this scenario was read from: itself, then what it includes,
  /// nearest first (empty for a scenario parsed from text).
  std::vector<std::string> files;

  /// Checks every part; throws std::invalid_argument naming the key.
  void Validate() const;
};

/// Bad scenario input: the message names the file, the key and the rule.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses YAML text; `source` names it in error messages. An `include`
/// is read relative to `source`'s folder.
Scenario ParseScenario(const std::string& yaml_text, const std::string& source);
/// Reads and parses a scenario file. `include: BASE.yaml` (a path relative
/// to the including file, or a list of them, later ones overriding earlier
/// ones) makes the file an override of its bases: maps merge key by key,
/// any other value (a number, a list) replaces the base's.
Scenario LoadScenario(const std::string& path);
/// The scenario file with its includes merged, as YAML text (prop meshes
/// as absolute paths): what a generated override needs to change one item
/// of a list it inherits. Throws ScenarioError like LoadScenario.
std::string ResolvedScenarioYaml(const std::string& path);

/// docs/scenario-reference.md: every key with its type, default, unit and
/// allowed values, generated from the structs and their validation.
std::string ScenarioReference();
/// The embedded default scenario (a copy of scenarios/default.yaml).
Scenario DefaultScenario();
/// Text of the embedded default scenario.
const std::string& DefaultScenarioText();

}  // namespace trail::sim
