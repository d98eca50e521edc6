#include "trail/loop/eval.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>

#include "calibration.hpp"
#include "names.hpp"
#include "tick.hpp"
#include "workers.hpp"
#include "trail/common/files.hpp"
#include "trail/common/json_text.hpp"
#include "trail/common/output.hpp"
#include "trail/common/random.hpp"
#include "trail/common/statistics.hpp"
#include "trail/common/validation.hpp"
#include "trail/robot/rigs.hpp"
#include "trail/scenario/load.hpp"

namespace trail::loop {
namespace {

namespace fs = std::filesystem;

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
// odometry exact (as in the paper's logs, the robot's own). `frame` is
// called on each.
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
    return robot::OdometryPose{p.x(), p.y(), h + std::atan(options.weave_m * k * std::cos(k * (s - s0)))};
  };
  robot::OdometryPose last = pose(s0);
  int n = 0;
  for (double s = s0; s <= s1; s += options.step_m, ++n) {
    common::ThrowIfInterrupted();
    const robot::OdometryPose now = pose(s);
    DrivenFrame f;
    f.X_WV = Eigen::Isometry3d::Identity();
    f.X_WV.translation() = Eigen::Vector3d(now.x_m, now.y_m, world.SurfaceHeightAt(now.x_m, now.y_m));
    f.X_WV.linear() = Eigen::AngleAxisd(now.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    f.motion = robot::MotionBetween(last, now);
    last = now;
    const worlds::TrailPoint here = trail.Nearest(Eigen::Vector2d(now.x_m, now.y_m), s - 2, s + 2);
    const worlds::Trail::LocalState x = trail.StateSeenFrom(here, now.yaw_rad);
    f.truth = {x.w_m, x.kappa_per_m, x.dx_m, x.theta_rad};
    f.section = std::string(worlds::Name(world.SectionAt(here.s).type));
    f.counted = n >= options.converge_frames;
    frame(f);
    if (f.counted) ++result.frames;
  }
  result.evaluated_m = s1 - s0;
}

// The paper's errors of one cue set's estimates, per section and over all.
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
    row.median_overlap = common::Median(er.overlap);
    row.median_theta_error_deg = common::Median(er.theta);
    row.median_dx_error_m = common::Median(er.dx);
    row.median_w_error_m = common::Median(er.w);
    row.overlap = er.overlap;
    row.theta_error_deg = er.theta;
    row.dx_error_m = er.dx;
    row.w_error_m = er.w;
    result.rows.push_back(row);
  }
}

// Ticks each of `rigs` on the frame's measurements and adds its errors.
void TickAll(std::vector<std::unique_ptr<robot::RobotSoftware>>& rigs, const robot::Measurements& m,
             const DrivenFrame& f, ErrorTable& errors) {
  robot::Truth truth;
  truth.state = f.truth;
  for (size_t k = 0; k < rigs.size(); ++k) {
    const detail::TickResult r = detail::Tick(*rigs[k], m, truth, false);
    if (f.counted) AddErrors(errors, f, static_cast<int>(k), r.overlap, r.output.state.value_or(tracker::TrailState{}));
  }
}

}  // namespace

void ArcEvalOptions::Validate() const {
  using common::Require;
  Require(step_m >= 0.01 && step_m <= 5, "--step", step_m, "must be in [0.01, 5] (m)");
  Require(weave_m >= 0 && weave_m <= 1, "--weave", weave_m, "must be in [0, 1] (m)");
  Require(weave_wavelength_m >= 1 && weave_wavelength_m <= 1000, "--weave-wavelength", weave_wavelength_m,
          "must be in [1, 1000] (m)");
  Require(converge_frames >= 0, "--converge-frames", converge_frames, "must be >= 0");
}

ArcEvalResult EvaluateArcTracker(const Scenario& scenario, const ArcEvalOptions& options) {
  scenario.Validate();
  options.Validate();
  const auto wall0 = std::chrono::steady_clock::now();
  const worlds::World world = worlds::World::Generate(scenario.world);
  Renderer renderer(world, scenario.light);
  const FisheyeRigSpec& rig = scenario.fisheye;
  FisheyeCamera lens(rig.lens, rig.cube_face_px);
  std::array<CameraEffects, 2> effects{CameraEffects(rig.effects, common::StreamSeed(scenario.seed, "camera/fisheye_left")),
                                       CameraEffects(rig.effects, common::StreamSeed(scenario.seed, "camera/fisheye_right"))};
  // The tracker knows the lenses from their calibration files only.
  const tracker::FisheyeModel left = detail::FisheyeCalibration(rig, true, detail::ScratchFile("eval_left"), true, false);
  const tracker::FisheyeModel right =
      detail::FisheyeCalibration(rig, false, detail::ScratchFile("eval_right"), true, false);

  tracker::ArcTrackerOptions base = scenario.arc_tracker;
  if (options.table1_setting) {
    // Table I: "d_max = 2 m, fixed state kappa = 0".
    base.d_max = 2.0;
    base.limits.kappa_max = 0.0;
  }
  // Appearance alone, structure alone, and both.
  std::vector<std::unique_ptr<robot::RobotSoftware>> rigs;
  for (int c = 0; c < 3; ++c) {
    tracker::ArcTrackerOptions o = base;
    o.appearance_weight = c == 1 ? 0.0 : 1.0;
    o.structure_weight = c == 0 ? 0.0 : std::max(1.0, base.structure_weight);
    rigs.push_back(std::make_unique<robot::ArcRig>(o, scenario.planner, left, right, std::vector<robot::LidarMount>{}));
  }
  ErrorTable errors;
  ArcEvalResult result;
  DriveAlongTrail(world, scenario, options, result, [&](const DrivenFrame& f) {
    renderer.SetRobotPose(f.X_WV);
    renderer.SetHeadlightPose(f.X_WV);
    const std::vector<RenderedView> atlases = lens.RenderFaces(
        renderer, {f.X_WV * rig.Mount(true), f.X_WV * rig.Mount(false)}, rig.near_m, rig.far_m,
        {effects[0].exposure(), effects[1].exposure()});
    robot::Measurements m;
    m.motion = f.motion;
    m.fisheye_left = effects[0].Apply(lens.Remap(atlases[0]).bgr);
    m.fisheye_right = effects[1].Apply(lens.Remap(atlases[1]).bgr);
    TickAll(rigs, m, f, errors);
  });
  AddRows(errors, {"L_appear", "L_structure", "L_appear+L_structure"}, result);
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

ArcEvalResult EvaluateKinectTracker(const Scenario& scenario, const ArcEvalOptions& options) {
  scenario.Validate();
  options.Validate();
  const auto wall0 = std::chrono::steady_clock::now();
  // The scenario's pair, or the paper's when it lists none; each Kinect its
  // own streams, as in a run, and known to the tracker by its calibration
  // file only.
  std::vector<KinectSpec> specs = scenario.kinects;
  if (specs.empty()) specs = {KinectLeft(), KinectRight()};
  if (specs.size() != 2)
    throw common::InputError("eval --tracker kinect: the scenario's kinects list has " + std::to_string(specs.size()) +
                             " entries; the Kinect tracker takes a pair (2 entries, or none for the paper's mounts)");
  const worlds::World world = worlds::World::Generate(scenario.world);
  Renderer renderer(world, scenario.light);
  std::vector<Kinect> kinects;
  std::vector<tracker::PinholeCamera> calibrations;
  for (const KinectSpec& spec : specs) {
    kinects.emplace_back(spec, common::StreamSeed(scenario.seed, "kinect/" + spec.name));
    calibrations.push_back(detail::KinectCalibration(spec, detail::ScratchFile("eval_" + spec.name), false));
  }
  // Colour alone, structure alone (fixed weights), and the paper's automatic
  // weighting of the two by the valid-depth and well-exposed shares (the
  // tracker as it steers).
  std::vector<std::unique_ptr<robot::RobotSoftware>> rigs;
  for (int c = 0; c < 3; ++c) {
    tracker::KinectTrackerOptions o = scenario.kinect_tracker;
    o.automatic_weighting = c == 2;
    if (c < 2) {
      o.appearance_weight = c == 0 ? 1.0 : 0.0;
      o.structure_weight = c == 1 ? 1.0 : 0.0;
    }
    rigs.push_back(std::make_unique<robot::KinectRig>(o, scenario.planner, calibrations, std::vector<robot::LidarMount>{}));
  }
  ErrorTable errors;
  ArcEvalResult result;
  DriveAlongTrail(world, scenario, options, result, [&](const DrivenFrame& f) {
    renderer.SetRobotPose(f.X_WV);
    renderer.SetHeadlightPose(f.X_WV);
    const std::vector<KinectFrame> pair =
        Kinect::CaptureTogether(renderer, f.X_WV, {&kinects[0], &kinects[1]}, {&kinects[1], &kinects[0]});
    robot::Measurements m;
    m.motion = f.motion;
    m.kinects = {{pair[0].bgr, pair[0].depth}, {pair[1].bgr, pair[1].depth}};
    TickAll(rigs, m, f, errors);
  });
  AddRows(errors, {"L_colour", "L_structure", "weighted"}, result);
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

void EvalPopulationOptions::Validate() const {
  eval.Validate();
  common::Require(tracker == "arc" || tracker == "kinect", "--tracker", tracker, "must be arc or kinect");
  common::Require(worlds >= 0 && worlds <= 1000, "--worlds", worlds, "must be in [0, 1000]");
  common::Require(jobs >= 1 && jobs <= 64, "--jobs", jobs, "must be in [1, 64]");
}

namespace {

// Bootstrap resamples of the pooled medians' intervals (as the suites').
constexpr int kEvalResamples = 2000;

nlohmann::json RowJson(const ArcEvalRow& row, bool samples) {
  nlohmann::json j = {{"section", row.section},
                      {"cues", row.cues},
                      {"frames", row.frames},
                      {"median_overlap", row.median_overlap},
                      {"median_theta_error_deg", row.median_theta_error_deg},
                      {"median_dx_error_m", row.median_dx_error_m},
                      {"median_w_error_m", row.median_w_error_m}};
  if (samples) {
    j["overlap"] = row.overlap;
    j["theta_error_deg"] = row.theta_error_deg;
    j["dx_error_m"] = row.dx_error_m;
    j["w_error_m"] = row.w_error_m;
  }
  return j;
}

nlohmann::json WorldJson(const EvalWorld& w, bool samples) {
  nlohmann::json rows = nlohmann::json::array();
  for (const ArcEvalRow& row : w.result.rows) rows.push_back(RowJson(row, samples));
  return {{"name", w.name},
          {"seed", w.seed},
          {"frames", w.result.frames},
          {"evaluated_m", w.result.evaluated_m},
          {"wall_time_s", w.result.wall_time_s},
          {"rows", rows}};
}

EvalWorld WorldFromJson(const nlohmann::json& j) {
  EvalWorld w;
  w.name = j.at("name").get<std::string>();
  w.seed = j.at("seed").get<std::uint64_t>();
  w.result.frames = j.at("frames").get<int>();
  w.result.evaluated_m = j.at("evaluated_m").get<double>();
  w.result.wall_time_s = j.at("wall_time_s").get<double>();
  for (const nlohmann::json& r : j.at("rows")) {
    ArcEvalRow row;
    row.section = r.at("section").get<std::string>();
    row.cues = r.at("cues").get<std::string>();
    row.frames = r.at("frames").get<int>();
    row.median_overlap = r.at("median_overlap").get<double>();
    row.median_theta_error_deg = r.at("median_theta_error_deg").get<double>();
    row.median_dx_error_m = r.at("median_dx_error_m").get<double>();
    row.median_w_error_m = r.at("median_w_error_m").get<double>();
    row.overlap = r.at("overlap").get<std::vector<double>>();
    row.theta_error_deg = r.at("theta_error_deg").get<std::vector<double>>();
    row.dx_error_m = r.at("dx_error_m").get<std::vector<double>>();
    row.w_error_m = r.at("w_error_m").get<std::vector<double>>();
    w.result.rows.push_back(std::move(row));
  }
  return w;
}

// The values of `member` of every row in `rows` named by `picked` (world
// indices, repeats counted), pooled.
std::vector<double> Pooled(const std::vector<const ArcEvalRow*>& rows, const std::vector<size_t>& picked,
                           std::vector<double> ArcEvalRow::*member) {
  std::vector<double> all;
  for (size_t i : picked) all.insert(all.end(), (rows[i]->*member).begin(), (rows[i]->*member).end());
  return all;
}

}  // namespace

std::vector<EvalPooledRow> PoolEvalRows(const std::vector<EvalWorld>& worlds) {
  std::vector<std::pair<std::string, std::string>> keys;
  for (const EvalWorld& w : worlds)
    for (const ArcEvalRow& row : w.result.rows)
      if (std::find(keys.begin(), keys.end(), std::make_pair(row.section, row.cues)) == keys.end())
        keys.emplace_back(row.section, row.cues);
  std::vector<EvalPooledRow> out;
  for (const auto& [section, cues] : keys) {
    EvalPooledRow p;
    p.section = section;
    p.cues = cues;
    std::vector<const ArcEvalRow*> have;  // the worlds with frames here, in seed order
    for (const EvalWorld& w : worlds) {
      const ArcEvalRow* found = nullptr;
      for (const ArcEvalRow& row : w.result.rows)
        if (row.section == section && row.cues == cues && !row.overlap.empty()) found = &row;
      p.world_median_overlap.push_back(found ? found->median_overlap : std::nan(""));
      if (found) {
        have.push_back(found);
        p.frames += found->frames;
      }
    }
    p.worlds = static_cast<int>(have.size());
    std::vector<size_t> every(have.size());
    for (size_t i = 0; i < every.size(); ++i) every[i] = i;
    // A world's frames follow each other along one trail: the unit drawn
    // is the world.
    p.median_overlap = common::Bootstrap(
        have.size(), [&](const std::vector<size_t>& picked) { return common::Median(Pooled(have, picked, &ArcEvalRow::overlap)); },
        kEvalResamples, common::StreamSeed(common::StreamSeed(1, "eval"), section + "/" + cues));
    p.median_theta_error_deg = common::Median(Pooled(have, every, &ArcEvalRow::theta_error_deg));
    p.median_dx_error_m = common::Median(Pooled(have, every, &ArcEvalRow::dx_error_m));
    p.median_w_error_m = common::Median(Pooled(have, every, &ArcEvalRow::w_error_m));
    out.push_back(std::move(p));
  }
  return out;
}

EvalPopulationResult EvaluatePopulation(const std::string& file, const EvalPopulationOptions& options,
                                        const std::string& scratch_dir,
                                        const std::function<void(int, int)>& world_done) {
  options.Validate();
  const auto wall0 = std::chrono::steady_clock::now();
  const Scenario base = scenario::LoadScenario(file);
  const int n = options.worlds > 0 ? options.worlds : base.population.worlds;
  // A population of one on the file's own seed is the file itself, as in a
  // suite; otherwise world k is the file with seed first_seed + k.
  const bool itself = n == 1 && base.population.first_seed == base.seed;
  std::vector<Scenario> scenarios;
  std::vector<std::uint64_t> seeds;
  for (int k = 0; k < n; ++k) {
    const std::uint64_t seed = base.population.first_seed + static_cast<std::uint64_t>(k);
    scenarios.push_back(itself ? base : scenario::LoadPopulationWorld(file, seed));
    seeds.push_back(itself ? base.world.seed : seed);
    scenarios.back().Validate();
    const size_t kinects = scenarios.back().kinects.size();
    if (options.tracker == "kinect" && kinects != 0 && kinects != 2)
      throw common::InputError(file + ": eval --tracker kinect: the scenario's kinects list has " +
                               std::to_string(kinects) +
                               " entries; the Kinect tracker takes a pair (2 entries, or none for the paper's mounts)");
  }
  const fs::path scratch(scratch_dir);
  fs::create_directories(scratch);
  auto file_of = [&](size_t k) { return scratch / (scenarios[k].name + ".json"); };
  auto evaluate = [&](size_t k) {
    EvalWorld w;
    w.name = scenarios[k].name;
    w.seed = seeds[k];
    w.result = options.tracker == "kinect" ? EvaluateKinectTracker(scenarios[k], options.eval)
                                           : EvaluateArcTracker(scenarios[k], options.eval);
    common::WriteFileAtomically(file_of(k), common::JsonText(WorldJson(w, true)));
  };
  int jobs = std::min(options.jobs, n);
  if (jobs > 1 && detail::ThreadsOfThisProcess() > 1) jobs = 1;  // cannot fork safely (workers.hpp)
  int done = 0;
  if (jobs <= 1) {
    for (int k = 0; k < n; ++k) {
      evaluate(static_cast<size_t>(k));
      if (world_done) world_done(++done, n);
    }
  } else {
    detail::RunWorkers(
        jobs, "eval",
        [&](int job, const std::function<void()>&, const std::function<void()>& one_done) {
          for (int k = job; k < n; k += jobs) {
            evaluate(static_cast<size_t>(k));
            one_done();
          }
        },
        [] {}, [&] { if (world_done) world_done(++done, n); }, "");
  }
  // Every world read back from its file, however many processes made
  // them: the same numbers whatever -j.
  EvalPopulationResult r;
  r.scenario = base.name;
  for (int k = 0; k < n; ++k) {
    r.worlds.push_back(WorldFromJson(nlohmann::json::parse(common::ReadFile(file_of(static_cast<size_t>(k))))));
    r.frames += r.worlds.back().result.frames;
    r.evaluated_m += r.worlds.back().result.evaluated_m;
  }
  r.rows = PoolEvalRows(r.worlds);
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

std::string EvalPopulationJson(const EvalPopulationResult& r, const EvalPopulationOptions& options) {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json rows = nlohmann::json::array();
  for (const EvalPooledRow& p : r.rows) {
    nlohmann::json per = nlohmann::json::array();
    for (double v : p.world_median_overlap) per.push_back(number(v));
    rows.push_back({{"section", p.section},
                    {"cues", p.cues},
                    {"worlds", p.worlds},
                    {"frames", p.frames},
                    {"median_overlap", number(p.median_overlap.estimate)},
                    {"median_overlap_lo", number(p.median_overlap.lo)},
                    {"median_overlap_hi", number(p.median_overlap.hi)},
                    {"median_theta_error_deg", number(p.median_theta_error_deg)},
                    {"median_dx_error_m", number(p.median_dx_error_m)},
                    {"median_w_error_m", number(p.median_w_error_m)},
                    {"world_median_overlap", per}});
  }
  nlohmann::json worlds = nlohmann::json::array();
  for (const EvalWorld& w : r.worlds) worlds.push_back(WorldJson(w, false));
  const nlohmann::json j = {{"scenario", r.scenario},
                            {"tracker", options.tracker},
                            {"frames", r.frames},
                            {"evaluated_m", r.evaluated_m},
                            {"step_m", options.eval.step_m},
                            {"table1_setting", options.eval.table1_setting},
                            {"wall_time_s", r.wall_time_s},
                            {"rows", rows},
                            {"worlds", worlds}};
  return common::JsonText(j);
}

std::string EvalPopulationText(const EvalPopulationResult& r) {
  std::string out;
  char line[512];
  const bool many = r.worlds.size() > 1;
  std::snprintf(line, sizeof line, "%-8s %-22s %7s %8s %17s %10s %8s %8s%s\n", "section", "cues", "frames", "overlap",
                many ? "95 % over worlds" : "", "theta deg", "dx m", "w m", many ? "  per world" : "");
  out += line;
  for (const EvalPooledRow& p : r.rows) {
    std::string interval, per;
    if (many) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "[%.3f, %.3f]", p.median_overlap.lo, p.median_overlap.hi);
      interval = buf;
      per = " ";
      for (double v : p.world_median_overlap) {
        std::snprintf(buf, sizeof buf, " %.3f", v);
        per += std::isfinite(v) ? buf : " -";
      }
    }
    std::snprintf(line, sizeof line, "%-8s %-22s %7d %8.3f %17s %10.2f %8.3f %8.3f%s\n", p.section.c_str(),
                  p.cues.c_str(), p.frames, p.median_overlap.estimate, interval.c_str(), p.median_theta_error_deg,
                  p.median_dx_error_m, p.median_w_error_m, per.c_str());
    out += line;
  }
  return out;
}

}  // namespace trail::loop
