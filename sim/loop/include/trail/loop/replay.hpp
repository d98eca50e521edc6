#pragma once
/// Open-loop replay: the robot software run over a log (log.hpp) — its
/// pictures, scans, odometry and calibrations — exactly as the closed loop
/// ran it, so a recorded run replays to the same estimates and commands,
/// and the same regression runs on a real robot's data.

#include <string>

#include "trail/specs/scenario.hpp"

namespace trail::loop {

struct ReplayResult {
  int frames{0};
  /// Frames the software reported a trail on.
  int reported{0};
  /// Median overlap with the truth (the forward camera's masks, or the true
  /// state's region); negative when the log has no truth.
  double median_overlap{-1};
  /// Median absolute errors of the state estimate, for software that
  /// estimates one and a log with the true state; negative otherwise.
  double median_dx_error_m{-1}, median_theta_error_deg{-1}, median_w_error_m{-1};
  /// The software's wall time per frame (s).
  double tracker_s_per_frame{0};
};

/// Replays `log_dir` with the robot software of `scenario` (its
/// tracker.kind must be the log's) and its options; writes <out>/replay.csv
/// (one row a frame: t_s, the software's trace columns, cue, likelihood,
/// trail, the command, the overlap, and whether the command took effect in
/// the recorded run) and replay.json. Bad logs throw common::InputError
/// naming the file, the line and what is wrong.
ReplayResult ReplayLog(const std::string& log_dir, const specs::Scenario& scenario, const std::string& out_dir);

/// The tracker a log was recorded for (its log.yaml), for choosing the
/// scenario's defaults when none is given; throws common::InputError.
specs::TrackerKind LogTracker(const std::string& log_dir);

}  // namespace trail::loop
