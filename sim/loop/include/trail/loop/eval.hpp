#pragma once
/// Offline evaluation of the arc tracker (Rasmussen et al. 2011), as its
/// Table I: the robot
/// driven along the trail by the truth (a person's weave about the
/// centreline, not the tracker's steering), the fisheye pair rendered at
/// fixed spacing, and the tracker run in sequence on the left picture (and
/// the right, for structure) with three cue sets — L_appear, L_structure,
/// L_appear + L_structure — against the bed's ground truth. Per section type:
/// median overlap (the paper's, of the estimated and the true state's
/// regions) and median absolute errors of theta, dx and w. The trackers are
/// the robot software the closed loop runs (trail::robot's rigs), ticked the
/// same way.

#include <string>
#include <vector>

#include "trail/specs/scenario.hpp"

namespace trail::loop {

struct ArcEvalOptions {
  /// Spacing of the frames along the trail (m): 0.075 is the paper's 10 Hz
  /// at 0.75 m/s. In [0.01, 5].
  double step_m{0.15};
  /// The driver's weave about the centreline: amplitude (m) and wavelength
  /// (m). Amplitude in [0, 1], wavelength in [1, 1000].
  double weave_m{0.2};
  double weave_wavelength_m{12.0};
  /// Evaluate at most this much trail from run.start_s_m (m); <= 0: to
  /// run.end_margin_m before its end.
  double length_m{0};
  /// Frames skipped at the start while the filters converge. >= 0.
  int converge_frames{10};
  /// Table I's setting: d_max = 2 m and kappa fixed at 0. When
  /// false the scenario's tracker.arc range and limits are used.
  bool table1_setting{true};
  /// Throws common::ValidationError naming the option ("--step").
  void Validate() const;
};

struct ArcEvalRow {
  std::string section;  ///< field, mixed, forest, campus, park, or "all"
  std::string cues;     ///< "L_appear", "L_structure", "L_appear+L_structure"
  int frames{0};
  double median_overlap{0};
  double median_theta_error_deg{0}, median_dx_error_m{0}, median_w_error_m{0};
};

struct ArcEvalResult {
  std::vector<ArcEvalRow> rows;
  int frames{0};
  double evaluated_m{0};
  double wall_time_s{0};
};

/// Runs the evaluation on the scenario's world, light and fisheye rig (the
/// pair is used whether or not the scenario enables it).
ArcEvalResult EvaluateArcTracker(const specs::Scenario& scenario, const ArcEvalOptions& options);

/// The same drive for the Kinect tracker on the scenario's Kinect pair (the
/// paper's mounts when it lists none), three trackers on the same
/// frames: "L_colour" (the colour map alone), "L_structure" (height and
/// normal MAD alone), "weighted" (the paper's automatic weighting, as it
/// steers); overlap over the map cells the pair sees. The tracker's own
/// arc range (table1_setting does not apply). Throws common::InputError when
/// the scenario lists other than two Kinects.
ArcEvalResult EvaluateKinectTracker(const specs::Scenario& scenario, const ArcEvalOptions& options);

/// eval.json: the table with what produced it (`tracker`: "arc" or "kinect").
std::string EvalJson(const ArcEvalResult& result, const std::string& scenario, const std::string& tracker,
                     const ArcEvalOptions& options);

}  // namespace trail::loop
