#include "trail/sim/eval.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <stdexcept>
#include <unistd.h>

#include "trail/sim/camera_effects.hpp"
#include "trail/sim/fisheye.hpp"
#include "trail/sim/kinect.hpp"
#include "trail/sim/renderer.hpp"
#include "trail/tracker/arc_tracker.hpp"
#include "trail/tracker/kinect_tracker.hpp"

namespace trail::sim {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(mid), v.end());
  return v[mid];
}

void Require(bool ok, const char* key, double value, const char* rule) {
  if (!ok) throw std::invalid_argument(std::string("eval ") + key + " = " + std::to_string(value) + " is invalid: must be " + rule);
}

// One frame of the driver's drive along the trail.
struct DrivenFrame {
  Eigen::Isometry3d X_WV;
  tracker::PlanarMotion motion;  // the truth's, since the previous frame
  tracker::TrailState truth;     // as the bed's trace gives it
  std::string section;           // its type's name
  bool counted{false};           // past the frames the filters converge in
};

// The robot driven by the truth from run.start_s_m, a frame every step_m:
// along the centreline weaving by weave_m (heading along the weave), the
// odometry exact (as in seed 001's logs, the robot's own). `frame` is called
// on each.
template <class Frame>
void DriveAlongTrail(const worlds::World& world, const Scenario& scenario, const ArcEvalOptions& options,
                     ArcEvalResult& result, Frame&& frame) {
  const worlds::Trail& trail = world.trail();
  const double s0 = scenario.run.start_s_m;
  const double s1 = options.length_m > 0 ? std::min(trail.length() - 1.0, s0 + options.length_m)
                                         : trail.length() - scenario.run.end_margin_m;
  auto pose = [&](double s) {
    const double k = 2 * std::numbers::pi / options.weave_wavelength_m;
    const double l = options.weave_m * std::sin(k * (s - s0));
    const double h = trail.HeadingAt(s);
    const Eigen::Vector2d p = trail.PointAt(s) + l * Eigen::Vector2d(-std::sin(h), std::cos(h));
    return Eigen::Vector3d(p.x(), p.y(), h + std::atan(options.weave_m * k * std::cos(k * (s - s0))));
  };
  Eigen::Vector3d last = pose(s0);
  int n = 0;
  for (double s = s0; s <= s1; s += options.step_m, ++n) {
    const Eigen::Vector3d now = pose(s);
    DrivenFrame f;
    f.X_WV = Eigen::Isometry3d::Identity();
    f.X_WV.translation() = Eigen::Vector3d(now.x(), now.y(), world.SurfaceHeightAt(now.x(), now.y()));
    f.X_WV.linear() = Eigen::AngleAxisd(now.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const double c = std::cos(last.z()), sn = std::sin(last.z());
    const Eigen::Vector2d d = now.head<2>() - last.head<2>();
    f.motion = {c * d.x() + sn * d.y(), -sn * d.x() + c * d.y(), std::remainder(now.z() - last.z(), 2 * std::numbers::pi)};
    last = now;
    const worlds::TrailPoint here = trail.Nearest(now.head<2>(), s - 2, s + 2);
    // The true state: curvature over +-0.5 m.
    const double sa = std::max(0.0, here.s - 0.5), sb = std::min(trail.length(), here.s + 0.5);
    const double kappa = sb > sa ? std::remainder(trail.HeadingAt(sb) - trail.HeadingAt(sa), 2 * std::numbers::pi) / (sb - sa) : 0.0;
    f.truth = {here.width, kappa, -here.lateral, std::remainder(here.heading - now.z(), 2 * std::numbers::pi)};
    f.section = std::string(worlds::Name(world.SectionAt(here.s).type));
    f.counted = n >= options.converge_frames;
    frame(f);
    if (f.counted) ++result.frames;
  }
  result.evaluated_m = s1 - s0;
}

// Seed 001's errors of one cue set's estimates, per section and over all.
struct Errors {
  std::vector<double> overlap, theta, dx, w;
};
using ErrorTable = std::map<std::pair<std::string, int>, Errors>;  // (section, cue set)

void AddErrors(ErrorTable& table, const DrivenFrame& f, int cues, double overlap, const tracker::TrailState& estimate) {
  for (const std::string& key : {f.section, std::string("all")}) {
    Errors& er = table[{key, cues}];
    er.overlap.push_back(overlap);
    er.theta.push_back(std::abs(std::remainder(estimate.theta - f.truth.theta, 2 * std::numbers::pi)) * 180.0 /
                       std::numbers::pi);
    er.dx.push_back(std::abs(estimate.dx - f.truth.dx));
    er.w.push_back(std::abs(estimate.w - f.truth.w));
  }
}

void AddRows(const ErrorTable& table, const std::array<const char*, 3>& names, ArcEvalResult& result) {
  for (const auto& [key, er] : table) {
    ArcEvalRow row;
    row.section = key.first;
    row.cues = names[static_cast<size_t>(key.second)];
    row.frames = static_cast<int>(er.overlap.size());
    row.median_overlap = Median(er.overlap);
    row.median_theta_error_deg = Median(er.theta);
    row.median_dx_error_m = Median(er.dx);
    row.median_w_error_m = Median(er.w);
    result.rows.push_back(row);
  }
}

}  // namespace

void ArcEvalOptions::Validate() const {
  Require(step_m >= 0.01 && step_m <= 5, "--step", step_m, "in [0.01, 5] (m)");
  Require(weave_m >= 0 && weave_m <= 1, "--weave", weave_m, "in [0, 1] (m)");
  Require(weave_wavelength_m >= 1 && weave_wavelength_m <= 1000, "--weave-wavelength", weave_wavelength_m,
          "in [1, 1000] (m)");
  Require(converge_frames >= 0, "--converge-frames", converge_frames, ">= 0");
}

ArcEvalResult EvaluateArcTracker(const Scenario& scenario, const ArcEvalOptions& options) {
  scenario.Validate();
  options.Validate();
  const auto wall0 = std::chrono::steady_clock::now();
  const worlds::World world = worlds::World::Generate(scenario.world);
  Renderer renderer(world, scenario.light);
  const FisheyeRigSpec& rig = scenario.fisheye;
  FisheyeCamera lens(rig.lens, rig.cube_face_px);
  std::array<CameraEffects, 2> effects{CameraEffects(rig.effects, worlds::StreamSeed(scenario.seed, "camera/fisheye_left")),
                                       CameraEffects(rig.effects, worlds::StreamSeed(scenario.seed, "camera/fisheye_right"))};
  // The tracker knows the lenses from their calibration files only.
  FisheyeLensSpec calibrated = rig.lens;
  if (calibrated.model == LensModel::kScaramuzza && calibrated.pol.empty())
    calibrated.pol = FitScaramuzza(calibrated.focal_px, calibrated.focal_px * 0.5 * calibrated.fov_deg * std::numbers::pi / 180.0);
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(getpid());
  const std::filesystem::path lf = dir / ("trailbed_eval_left_" + tag + ".yaml");
  const std::filesystem::path rf = dir / ("trailbed_eval_right_" + tag + ".yaml");
  SaveFisheyeCalibration(calibrated, rig.Mount(true), lf.string());
  SaveFisheyeCalibration(calibrated, rig.Mount(false), rf.string());
  const tracker::FisheyeModel left = tracker::FisheyeModel::Load(lf.string());
  const tracker::FisheyeModel right = tracker::FisheyeModel::Load(rf.string());
  std::filesystem::remove(lf);
  std::filesystem::remove(rf);

  tracker::ArcTrackerOptions base = scenario.arc_tracker;
  if (options.table1_setting) {
    // Seed 001 Table I: "d_max = 2 m, fixed state kappa = 0".
    base.d_max = 2.0;
    base.limits.kappa_max = 0.0;
  }
  std::vector<tracker::ArcTracker> trackers;
  for (int c = 0; c < 3; ++c) {
    tracker::ArcTrackerOptions o = base;
    o.appearance_weight = c == 1 ? 0.0 : 1.0;
    o.structure_weight = c == 0 ? 0.0 : std::max(1.0, base.structure_weight);
    trackers.emplace_back(left, right, o);
  }
  ErrorTable errors;
  ArcEvalResult result;
  DriveAlongTrail(world, scenario, options, result, [&](const DrivenFrame& f) {
    renderer.SetRobotPose(f.X_WV);
    renderer.SetHeadlightPose(f.X_WV);
    const std::vector<RenderedView> atlases = lens.RenderFaces(
        renderer, {f.X_WV * rig.Mount(true), f.X_WV * rig.Mount(false)}, rig.near_m, rig.far_m,
        {effects[0].exposure(), effects[1].exposure()});
    const cv::Mat lp = effects[0].Apply(lens.Remap(atlases[0]).bgr);
    const cv::Mat rp = effects[1].Apply(lens.Remap(atlases[1]).bgr);
    for (int k = 0; k < 3; ++k) {
      tracker::ArcTracker& t = trackers[static_cast<size_t>(k)];
      const tracker::ArcEstimate e = t.Update(lp, k == 0 ? cv::Mat() : rp, f.motion);
      if (f.counted)
        AddErrors(errors, f, k, tracker::RegionOverlap(t.ground(), e.state, f.truth, base.d_min, base.d_max), e.state);
    }
  });
  AddRows(errors, {"L_appear", "L_structure", "L_appear+L_structure"}, result);
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

ArcEvalResult EvaluateKinectTracker(const Scenario& scenario, const ArcEvalOptions& options) {
  scenario.Validate();
  options.Validate();
  const auto wall0 = std::chrono::steady_clock::now();
  const worlds::World world = worlds::World::Generate(scenario.world);
  Renderer renderer(world, scenario.light);
  // The scenario's pair, or seed 002's when it lists none; each Kinect its
  // own streams, as in a run, and known to the tracker by its calibration
  // file only.
  std::vector<KinectSpec> specs = scenario.kinects;
  if (specs.empty()) specs = {KinectLeft(), KinectRight()};
  if (specs.size() != 2)
    throw std::invalid_argument("eval --tracker kinect: the scenario's kinects list has " + std::to_string(specs.size()) +
                                " entries; seed 002's tracker takes a pair (2 entries, or none for seed 002's mounts)");
  std::vector<Kinect> kinects;
  std::vector<tracker::PinholeCamera> calibrations;
  for (const KinectSpec& spec : specs) {
    kinects.emplace_back(spec, worlds::StreamSeed(scenario.seed, "kinect/" + spec.name));
    const std::filesystem::path file =
        std::filesystem::temp_directory_path() / ("trailbed_eval_" + spec.name + "_" + std::to_string(getpid()) + ".yaml");
    CalibrationOf(spec).Save(file.string());
    calibrations.push_back(tracker::PinholeCamera::Load(file.string()));
    std::filesystem::remove(file);
  }
  // Colour alone, structure alone (fixed weights), and seed 002's
  // automatic weighting of the two by the valid-depth and well-exposed
  // shares (the tracker as it steers).
  std::vector<tracker::KinectTracker> trackers;
  for (int c = 0; c < 3; ++c) {
    tracker::KinectTrackerOptions o = scenario.kinect_tracker;
    o.automatic_weighting = c == 2;
    if (c < 2) {
      o.appearance_weight = c == 0 ? 1.0 : 0.0;
      o.structure_weight = c == 1 ? 1.0 : 0.0;
    }
    trackers.emplace_back(calibrations, o);
  }
  const tracker::KinectTrackerOptions& base = scenario.kinect_tracker;
  ErrorTable errors;
  ArcEvalResult result;
  DriveAlongTrail(world, scenario, options, result, [&](const DrivenFrame& f) {
    renderer.SetRobotPose(f.X_WV);
    renderer.SetHeadlightPose(f.X_WV);
    const std::vector<KinectFrame> pair =
        Kinect::CaptureTogether(renderer, f.X_WV, {&kinects[0], &kinects[1]}, {&kinects[1], &kinects[0]});
    const std::vector<tracker::KinectImage> images{{pair[0].bgr, pair[0].depth}, {pair[1].bgr, pair[1].depth}};
    for (int k = 0; k < 3; ++k) {
      tracker::KinectTracker& t = trackers[static_cast<size_t>(k)];
      const tracker::KinectEstimate e = t.Update(images, f.motion);
      if (f.counted)
        AddErrors(errors, f, k, tracker::RegionOverlap(t.ground_cells(), e.arc.state, f.truth, base.d_min, base.d_max),
                  e.arc.state);
    }
  });
  AddRows(errors, {"L_colour", "L_structure", "weighted"}, result);
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

}  // namespace trail::sim
