#pragma once
/// How a run is stepped, when it fails and ends, what it writes, and what it
/// must achieve (`run`, `expect`).

#include <cstdint>
#include <optional>
#include <vector>

#include "trail/specs/enums.hpp"
#include "trail/specs/metrics.hpp"

namespace trail::specs {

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
  /// How the run goes on after a failure: until_failure (it ends there),
  /// restarts (as in the papers' live runs, a person puts the robot back
  /// on the centreline restart_advance_m past the farthest point it reached,
  /// facing along the trail, and it goes on to the end of its route), or
  /// fixed_distance (restarts over a route of exactly distance_m).
  RunMode mode{RunMode::kUntilFailure};
  /// Length (m) of the route from start_s_m (0: to the end of the trail, less
  /// end_margin_m). Required (> 0) by fixed_distance. >= 0.
  double distance_m{0.0};
  /// Where a restart puts the robot: this far (m) past the farthest arc
  /// length it reached (past the log it ran into). In [0, 50].
  double restart_advance_m{2.0};
  /// The run ends (intervention_limit) at this many restarts. >= 1.
  int max_interventions{100};
  /// How long (s) the robot stands at its start and after each restart with
  /// its software running on the sensors before its commands move it, as an
  /// operator waits for the tracker to find the trail before letting the
  /// robot go (0: it drives on the software's first command, cold). The
  /// software's frames then are in the trace; no failure is counted while
  /// it stands. In [0, 30].
  double settle_s{0.0};

  void Validate() const;
};

/// The worlds a suite runs a scenario on (`population`; `trailbed suite
/// --worlds N` overrides `worlds`): world k (0-based) is the scenario with
/// `seed` and `world.seed` set to first_seed + k, everything else equal.
/// Every stream the scenario does not seed itself (the sensors' noise, the
/// tracker's particles) derives from that seed, so it varies with the world;
/// a stream the file seeds explicitly is held. Every candidate compared on
/// the same population meets the same worlds and the same noise (common
/// random numbers). `trailbed run` runs one world: the scenario's own seed.
struct PopulationSpec {
  /// How many worlds. In [1, 1000].
  int worlds{1};
  /// The first world's seed (default: the scenario's seed, so that a
  /// population of one is the scenario itself).
  std::uint64_t first_seed{1};
  /// The population passes when at least this fraction of its worlds meet
  /// every expectation of `expect` (1: all of them). In (0, 1].
  double pass_fraction{1.0};

  void Validate() const;
};

/// A bound on one metric of a run's report (`expect.<metric>: {min, max}`).
struct MetricBound {
  Metric metric{Metric::kAutonomousDistance};
  std::optional<double> min, max;
};

/// What a run must achieve to pass (`expect`): what a regression scenario
/// promises, so that a drop is caught.
struct Expectations {
  /// Bounds on report metrics, in the order the file gives them.
  std::vector<MetricBound> bounds;
  /// `expect.failure_reason: [..]`: the run must end for one of these
  /// reasons (empty: any).
  std::vector<FailureReason> failure_reasons;

  bool empty() const { return bounds.empty() && failure_reasons.empty(); }
};

}  // namespace trail::specs
