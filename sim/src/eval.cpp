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
#include "trail/sim/renderer.hpp"
#include "trail/tracker/arc_tracker.hpp"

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
  const worlds::Trail& trail = world.trail();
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
  const std::array<const char*, 3> names{"L_appear", "L_structure", "L_appear+L_structure"};
  std::vector<tracker::ArcTracker> trackers;
  for (int c = 0; c < 3; ++c) {
    tracker::ArcTrackerOptions o = base;
    o.appearance_weight = c == 1 ? 0.0 : 1.0;
    o.structure_weight = c == 0 ? 0.0 : std::max(1.0, base.structure_weight);
    trackers.emplace_back(left, right, o);
  }

  const double s0 = scenario.run.start_s_m;
  const double s1 = options.length_m > 0 ? std::min(trail.length() - 1.0, s0 + options.length_m)
                                         : trail.length() - scenario.run.end_margin_m;
  // The driver's path: the centreline weaving by weave_m, heading along it.
  auto pose = [&](double s) {
    const double k = 2 * std::numbers::pi / options.weave_wavelength_m;
    const double l = options.weave_m * std::sin(k * (s - s0));
    const double h = trail.HeadingAt(s);
    const Eigen::Vector2d p = trail.PointAt(s) + l * Eigen::Vector2d(-std::sin(h), std::cos(h));
    return Eigen::Vector3d(p.x(), p.y(), h + std::atan(options.weave_m * k * std::cos(k * (s - s0))));
  };
  struct Errors {
    std::vector<double> overlap, theta, dx, w;
  };
  std::map<std::pair<std::string, int>, Errors> errors;  // (section, cue set)
  ArcEvalResult result;
  Eigen::Vector3d last = pose(s0);
  int frame = 0;
  for (double s = s0; s <= s1; s += options.step_m, ++frame) {
    const Eigen::Vector3d now = pose(s);
    Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
    X_WV.translation() = Eigen::Vector3d(now.x(), now.y(), world.SurfaceHeightAt(now.x(), now.y()));
    X_WV.linear() = Eigen::AngleAxisd(now.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    renderer.SetRobotPose(X_WV);
    renderer.SetHeadlightPose(X_WV);
    const std::vector<RenderedView> atlases = lens.RenderFaces(
        renderer, {X_WV * rig.Mount(true), X_WV * rig.Mount(false)}, rig.near_m, rig.far_m,
        {effects[0].exposure(), effects[1].exposure()});
    const cv::Mat lp = effects[0].Apply(lens.Remap(atlases[0]).bgr);
    const cv::Mat rp = effects[1].Apply(lens.Remap(atlases[1]).bgr);
    // Odometry: exact here (the truth's motion), as in seed 001's logs the
    // robot's own.
    const double c = std::cos(last.z()), sn = std::sin(last.z());
    const Eigen::Vector2d d = now.head<2>() - last.head<2>();
    const tracker::PlanarMotion motion{c * d.x() + sn * d.y(), -sn * d.x() + c * d.y(),
                                       std::remainder(now.z() - last.z(), 2 * std::numbers::pi)};
    last = now;
    const worlds::TrailPoint here = trail.Nearest(now.head<2>(), s - 2, s + 2);
    // The true state as the bed's trace gives it (curvature over +-0.5 m).
    const double sa = std::max(0.0, here.s - 0.5), sb = std::min(trail.length(), here.s + 0.5);
    const double kappa = sb > sa ? std::remainder(trail.HeadingAt(sb) - trail.HeadingAt(sa), 2 * std::numbers::pi) / (sb - sa) : 0.0;
    const tracker::TrailState truth{here.width, kappa, -here.lateral, std::remainder(here.heading - now.z(), 2 * std::numbers::pi)};
    const std::string section(worlds::Name(world.SectionAt(here.s).type));
    for (int k = 0; k < 3; ++k) {
      const tracker::ArcEstimate e = trackers[static_cast<size_t>(k)].Update(lp, k == 0 ? cv::Mat() : rp, motion);
      if (frame < options.converge_frames) continue;
      for (const std::string& key : {section, std::string("all")}) {
        Errors& er = errors[{key, k}];
        er.overlap.push_back(tracker::RegionOverlap(trackers[static_cast<size_t>(k)].ground(), e.state, truth, base.d_min,
                                                    base.d_max));
        er.theta.push_back(std::abs(std::remainder(e.state.theta - truth.theta, 2 * std::numbers::pi)) * 180.0 /
                           std::numbers::pi);
        er.dx.push_back(std::abs(e.state.dx - truth.dx));
        er.w.push_back(std::abs(e.state.w - truth.w));
      }
    }
    if (frame >= options.converge_frames) ++result.frames;
  }
  result.evaluated_m = s1 - s0;
  for (const auto& [key, er] : errors) {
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
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

}  // namespace trail::sim
