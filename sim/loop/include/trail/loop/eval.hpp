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

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "trail/common/inference.hpp"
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
  /// Every counted frame's overlap and absolute errors, in the drive's
  /// order: what the medians are of.
  std::vector<double> overlap, theta_error_deg, dx_error_m, w_error_m;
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

/// The evaluation over a population of worlds: the same drive on each
/// world (its scenario as a suite runs it, scenario::LoadPopulationWorld),
/// the frames of every world pooled per section and cue set.
struct EvalPopulationOptions {
  ArcEvalOptions eval;
  /// "arc" (Table I) or "kinect" (the Kinect tracker's cue sets).
  std::string tracker{"arc"};
  /// Worlds from the file's population.first_seed (`--worlds`); 0: the
  /// file's population.worlds. A population of one world at the file's own
  /// seed is the file itself. In [0, 1000].
  int worlds{0};
  /// Worlds evaluated at the same time, each in a process of its own
  /// (`-j`); the results are the same whatever the number. In [1, 64].
  int jobs{1};
  /// Throws common::ValidationError naming the option.
  void Validate() const;
};

/// One world's evaluation.
struct EvalWorld {
  std::string name;        // the scenario's name for the world (NAME.wSEED, or the file's own)
  std::uint64_t seed{0};   // its world seed
  ArcEvalResult result;
};

/// A section and cue set over the population.
struct EvalPooledRow {
  std::string section, cues;
  int worlds{0};  // worlds with frames in the section
  int frames{0};
  /// The median overlap of all the worlds' frames together (Table I's
  /// statistic over a larger set of images), with its 95 % interval: a
  /// percentile bootstrap over worlds (a world's frames are not
  /// independent of each other), seeded by the section and cue set.
  common::Interval median_overlap;
  /// Pooled medians of the absolute errors.
  double median_theta_error_deg{0}, median_dx_error_m{0}, median_w_error_m{0};
  /// Each world's own median overlap, in seed order (NaN: no frames there).
  std::vector<double> world_median_overlap;
};

struct EvalPopulationResult {
  std::string scenario;  // the file's scenario name
  std::vector<EvalWorld> worlds;
  std::vector<EvalPooledRow> rows;
  int frames{0};
  double evaluated_m{0};  // over all worlds
  double wall_time_s{0};
};

/// Evaluates the worlds of `file` (`world_done(done, total)` after each).
/// Every world is run before any output is written; a world's per-frame
/// values go to `scratch_dir`/NAME.json (the workers' way back to this
/// process). Throws common::InputError for a bad file,
/// common::ValidationError for a bad option.
EvalPopulationResult EvaluatePopulation(const std::string& file, const EvalPopulationOptions& options,
                                        const std::string& scratch_dir,
                                        const std::function<void(int, int)>& world_done = {});

/// The rows of `worlds` pooled (rows in the first world's order, then any
/// section only later worlds have).
std::vector<EvalPooledRow> PoolEvalRows(const std::vector<EvalWorld>& worlds);

/// eval.json: what produced it (`tracker`: "arc" or "kinect"), `rows`
/// pooled over the worlds (median_overlap with its median_overlap_lo /
/// _hi), and `worlds`, each with its own rows.
std::string EvalPopulationJson(const EvalPopulationResult& result, const EvalPopulationOptions& options);
/// The pooled table as the command prints it.
std::string EvalPopulationText(const EvalPopulationResult& result);

}  // namespace trail::loop
