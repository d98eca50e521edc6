#pragma once
/// The closed loop: the world rendered into the robot's sensors, the robot
/// software's command driving the Bullet RMP 400, stepped in simulated time
/// at fixed rates (physics 200 Hz, each sensor and the software at their
/// own), with the ground-truth failure rules, restarts, and the report of
/// one run. Nothing in it reads the wall clock but the stage timings.

#include <algorithm>
#include <functional>
#include <memory>
#include <string>

#include "trail/report/run_result.hpp"
#include "trail/robot/robot_software.hpp"
#include "trail/specs/scenario.hpp"

namespace trail::loop {

using report::RunResult;

/// How far a run has got, for a progress display.
struct RunProgress {
  double sim_time_s{0}, max_time_s{0};
  /// Arc length gained so far, and what is left to the end of the trail (m).
  double distance_m{0}, route_m{0};
  /// Fraction done: the larger of distance and time.
  double fraction() const {
    return std::min(1.0, std::max(route_m > 0 ? distance_m / route_m : 0.0, max_time_s > 0 ? sim_time_s / max_time_s : 0.0));
  }
};

/// One run of a scenario.
class ClosedLoop {
 public:
  /// Builds the world, the robot, its sensors and its software: the one
  /// `software` given, or (null) the scenario's tracker.kind's, calibrated
  /// from the files the bed writes. When `out_dir` is not empty the run
  /// writes there: the calibrations the software read (camera.yaml,
  /// fisheye_*.yaml, <kinect>.yaml), and once Run() ends trace.csv,
  /// overlays/, report.json (last, atomically) and report.html; with
  /// run.record the log (log/), with run.record_scans lidar_<name>.csv.
  ClosedLoop(const specs::Scenario& scenario, const std::string& out_dir,
             std::unique_ptr<robot::RobotSoftware> software = nullptr);
  ~ClosedLoop();
  ClosedLoop(const ClosedLoop&) = delete;
  ClosedLoop& operator=(const ClosedLoop&) = delete;

  /// Called on the software's thread right before each Step with that
  /// frame's record (the true pose and where it is on the trail) and its
  /// truth: what a stepped client reports beside the measurements
  /// (SteppedLoop). It cannot change the run.
  using FrameTap = std::function<void(const report::FrameRecord& frame, const robot::Truth& truth)>;
  void SetFrameTap(FrameTap tap);

  /// Runs until the first failure (run.mode until_failure) or over the
  /// route with restarts. `progress`, when given, is called once per
  /// simulated second (it cannot change the run).
  RunResult Run(const std::function<void(const RunProgress&)>& progress = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// ClosedLoop(scenario, out_dir).Run(progress).
RunResult RunScenario(const specs::Scenario& scenario, const std::string& out_dir,
                      const std::function<void(const RunProgress&)>& progress = {});

}  // namespace trail::loop
