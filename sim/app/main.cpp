// trailbed: the command line of the test bed.
//   trailbed run [SCENARIO] [--out DIR]      closed-loop run, report.json + trace.csv + overlays
//   trailbed world [SCENARIO] [--out DIR]    overhead map + statistics of the world
//   trailbed view [SCENARIO] --s S --out PNG  the robot camera's image at arc length S
//   trailbed render [SCENARIO] --at S [--out DIR]  every sensor's output at arc length S
//   trailbed find-trail IMAGE... --json OUT  seed-000 single-image mode on photographs
//   trailbed eval-images --images DIR --masks DIR   overlap against segmentation masks
//   trailbed eval [SCENARIO] [--tracker arc|kinect]  seed 001's Table I (arc) or the Kinect tracker's cue sets
//   trailbed replay LOG [--scenario FILE]    the tracker open-loop over a recorded log
//   trailbed check FILE...                   validate scenario files
//   trailbed scenario-reference [--out FILE] every scenario key: type, default, unit, allowed values
//   trailbed suite DIR|FILE... [-j N]        many runs, one process each: junit.xml, summary.json/html
//   trailbed sweep FILE [-j N]               vary scenario keys, plot the metric against them
//   trailbed merge DIR... --out DIR          combine a sharded suite's (or sweep's) folders
//   trailbed tune FILE [-j N]                maximise a metric over scenarios by changing keys (NLopt)

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "trail/sim/bed.hpp"
#include "trail/sim/camera_effects.hpp"
#include "trail/sim/eval.hpp"
#include "trail/sim/fisheye.hpp"
#include "trail/sim/kinect.hpp"
#include "trail/sim/lidar.hpp"
#include "trail/sim/mesh_library.hpp"
#include "trail/sim/renderer.hpp"
#include "trail/sim/replay.hpp"
#include "trail/sim/scenario.hpp"
#include "trail/sim/suite.hpp"
#include "trail/sim/sweep.hpp"
#include "trail/sim/tune.hpp"
#include "trail/sim/world_map.hpp"
#include "trail/tracker/triangle_tracker.hpp"

namespace fs = std::filesystem;
using trail::tracker::Triangle;
using trail::tracker::TriangleEstimate;
using trail::tracker::TriangleTracker;

namespace {

// Bad input: printed as "trailbed: <message>" with exit code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

cv::Mat ReadImage(const std::string& path) {
  if (!fs::is_regular_file(path)) throw InputError(path + ": image file not found");
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty())
    throw InputError(path + ": cannot decode image (allowed: any format OpenCV reads, e.g. JPEG, PNG)");
  return img;
}

void WriteAtomically(const fs::path& path, const std::string& text) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) throw InputError(path.string() + ": cannot write");
  }
  fs::rename(tmp, path);
}

nlohmann::json EstimateJson(const std::string& file, const TriangleEstimate& e) {
  const auto v = e.triangle.Vertices(e.image_size.height);
  return {{"file", file},
          {"triangle", {{v[0].x, v[0].y}, {v[1].x, v[1].y}, {v[2].x, v[2].y}}},
          {"cue", std::string(trail::tracker::CueName(e.cue))},
          {"likelihood", e.likelihood},
          {"trail", e.trail}};
}

// Progress of a long command: on a terminal, one line redrawn in place (at
// most 4 times a second); otherwise (a CI log, a suite's log file) a plain
// line every 30 s.
class ProgressPrinter {
 public:
  ProgressPrinter() : terminal_(isatty(fileno(stderr)) != 0) {}
  ~ProgressPrinter() { Done(); }
  /// `event`: a line that must be seen (a finished run), printed above the
  /// progress line on a terminal, and always in a log.
  void Update(const std::string& line, const std::string& event = "") {
    if (!event.empty()) {
      std::fprintf(stderr, terminal_ ? "\r\033[K%s\n" : "%s\n", event.c_str());
      dirty_ = false;
    }
    const auto now = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (since < (terminal_ ? 0.25 : 30.0) && printed_ && event.empty()) return;
    last_ = now;
    printed_ = true;
    if (terminal_) {
      std::fprintf(stderr, "\r\033[K%s", line.c_str());
      dirty_ = true;
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    std::fflush(stderr);
  }
  void Done() {
    if (dirty_) std::fprintf(stderr, "\n");
    dirty_ = false;
  }

 private:
  bool terminal_;
  bool printed_{false}, dirty_{false};
  std::chrono::steady_clock::time_point last_{};
};

std::string Eta(double seconds) {
  if (!(seconds >= 0) || !std::isfinite(seconds)) return "--";
  const long total = std::lround(seconds);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ldm%02lds", total / 60, total % 60);
  return buf;
}

// Exit codes: 0 ran and met its expectations, 3 ran and missed one, 2 bad
// input, 1 any other error.
constexpr int kExpectationsNotMet = 3;

int Run(const std::string& scenario_path, std::string out_dir, bool record) {
  trail::sim::Scenario scenario =
      scenario_path.empty() ? trail::sim::DefaultScenario() : trail::sim::LoadScenario(scenario_path);
  scenario.run.record = scenario.run.record || record;
  if (out_dir.empty()) out_dir = (fs::path("trailbed-out") / scenario.name).string();
  std::printf("trailbed: running scenario '%s' (%s)\n", scenario.name.c_str(),
              scenario_path.empty() ? "embedded default" : scenario_path.c_str());
  std::fflush(stdout);
  ProgressPrinter printer;
  const auto start = std::chrono::steady_clock::now();
  const trail::sim::RunResult r =
      trail::sim::RunScenario(scenario, out_dir, [&](const trail::sim::RunProgress& p) {
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double f = p.fraction();
        const int filled = static_cast<int>(std::lround(20 * f));
        char line[200];
        std::snprintf(line, sizeof line, "[%s%s] %3.0f%%  %.0f of %.0f m  t = %.0f s  ETA %s",
                      std::string(static_cast<size_t>(filled), '#').c_str(),
                      std::string(static_cast<size_t>(20 - filled), '-').c_str(), 100 * f, p.distance_m, p.route_m,
                      p.sim_time_s, Eta(f > 0.01 ? wall * (1 - f) / f : -1).c_str());
        printer.Update(line);
      });
  printer.Done();
  std::printf("autonomous distance: %.1f m (stopped by %s after %.1f s simulated)\n",
              r.autonomous_distance_m, r.failure_reason.c_str(), r.sim_time_s);
  if (scenario.run.mode != "until_failure")
    std::printf("with restarts: %.1f m on its own in %zu segments (longest %.1f m), %d interventions (%.1f per km)\n",
                r.total_autonomous_distance_m, r.segments.size(), r.longest_segment_m, r.interventions,
                r.interventions_per_km);
  std::printf("median overlap: %.3f   real-time factor: %.1f (%.1f s wall)\n", r.median_overlap,
              r.real_time_factor, r.wall_time_s);
  for (const trail::sim::ExpectationOutcome& e : r.expectations)
    std::printf("expect %s: %s\n", e.passed ? "met" : "NOT MET", e.message.c_str());
  std::printf("report: %s (and report.html)\n", (fs::path(out_dir) / "report.json").string().c_str());
  if (scenario.run.record) std::printf("log for trailbed replay: %s\n", (fs::path(out_dir) / "log").string().c_str());
  return r.passed() ? 0 : kExpectationsNotMet;
}

// The tracker over a recorded log, with a scenario's tracker and planner
// options (default: the structs' defaults for the log's tracker).
int Replay(const std::string& log_dir, const std::string& scenario_path, std::string out_dir) {
  if (!fs::is_directory(log_dir)) throw InputError(log_dir + ": no such log folder");
  trail::sim::Scenario scenario;
  if (!scenario_path.empty()) {
    scenario = trail::sim::LoadScenario(scenario_path);
  } else {
    std::ifstream in(fs::path(log_dir) / "log.yaml");
    for (std::string line; std::getline(in, line);)
      if (line.rfind("tracker: ", 0) == 0) scenario.tracker_kind = line.substr(9);
  }
  if (out_dir.empty()) out_dir = (fs::path(log_dir) / "replay").string();
  const trail::sim::ReplayResult r = trail::sim::ReplayLog(log_dir, scenario, out_dir);
  std::printf("replayed %d frames with the %s tracker: trail reported on %d, %.2f ms a frame\n", r.frames,
              scenario.tracker_kind.c_str(), r.reported, 1000 * r.tracker_s_per_frame);
  if (r.median_overlap >= 0) std::printf("median overlap with the truth: %.3f\n", r.median_overlap);
  if (r.median_dx_error_m >= 0)
    std::printf("median errors: dx %.3f m, theta %.2f deg, w %.3f m\n", r.median_dx_error_m, r.median_theta_error_deg,
                r.median_w_error_m);
  std::printf("estimates: %s\n", (fs::path(out_dir) / "replay.csv").string().c_str());
  return 0;
}

// What a YAML file in scenarios/ is: a sweep (parameters + scenario), a
// tuning file (parameters + scenarios) or a scenario.
std::string KindOf(const std::string& file) {
  std::ifstream in(file);
  std::string line;
  bool parameters = false, scenario = false, scenarios = false;
  while (std::getline(in, line)) {
    parameters = parameters || line.rfind("parameters:", 0) == 0;
    scenario = scenario || line.rfind("scenario:", 0) == 0;
    scenarios = scenarios || line.rfind("scenarios:", 0) == 0;
  }
  return !parameters ? "scenario" : scenarios ? "tuning" : scenario ? "sweep" : "scenario";
}

// A sweep's or tuning file's scenarios, each written and loaded in a
// scratch folder (removed); returns how many.
size_t CheckRuns(const std::string& file, const std::string& kind) {
  const fs::path scratch = fs::temp_directory_path() / ("trailbed_check_" + std::to_string(getpid()));
  fs::remove_all(scratch);
  size_t n = 0;
  try {
    if (kind == "sweep") {
      const trail::sim::SweepSpec spec = trail::sim::LoadSweep(file);
      n = trail::sim::WriteSweepScenarios(spec, trail::sim::PlanSweep(spec), scratch.string()).size();
    } else {
      const trail::sim::TuneSpec spec = trail::sim::LoadTune(file);
      std::vector<std::pair<std::string, std::string>> keys;
      for (const auto& p : spec.parameters) keys.emplace_back(p.key, std::to_string(p.start));
      for (const std::string& s : spec.scenarios)
        trail::sim::WriteOverrideScenario(s, scratch.string(), "start_" + std::to_string(n++), std::nullopt, keys,
                                          spec.overrides, file, "a check of " + file);
    }
  } catch (...) {
    fs::remove_all(scratch);
    throw;
  }
  fs::remove_all(scratch);
  return n;
}

// Loads every file; prints one line per file; 2 when any is bad.
int Check(const std::vector<std::string>& files) {
  int bad = 0;
  for (const std::string& f : files) {
    try {
      const std::string kind = fs::is_regular_file(f) ? KindOf(f) : "scenario";
      if (kind != "scenario") {
        const size_t runs = CheckRuns(f, kind);
        std::printf("ok: %s (%s of %zu scenarios)\n", f.c_str(), kind.c_str(), runs);
        continue;
      }
      const trail::sim::Scenario s = trail::sim::LoadScenario(f);
      std::printf("ok: %s (scenario '%s'%s)\n", f.c_str(), s.name.c_str(),
                  s.files.size() > 1 ? (", with " + std::to_string(s.files.size() - 1) + " included").c_str() : "");
    } catch (const trail::sim::ScenarioError& e) {
      std::fprintf(stderr, "trailbed: %s\n", e.what());
      ++bad;
    } catch (const trail::sim::MeshError& e) {
      std::fprintf(stderr, "trailbed: %s\n", e.what());
      ++bad;
    }
  }
  if (bad > 0) std::fprintf(stderr, "trailbed: %d of %zu scenario files are bad\n", bad, files.size());
  return bad > 0 ? 2 : 0;
}

// The outcome line of a suite, and its exit code: 0 all passed, 3 some
// failed or erred.
int SuiteOutcome(const std::vector<trail::sim::SuiteCase>& cases, const std::string& out) {
  size_t passed = 0;
  for (const auto& c : cases) {
    passed += c.status == "passed";
    if (c.status != "passed")
      std::printf("%s %s: %s\n", c.status == "failed" ? "FAILED" : "ERROR ", c.name.c_str(), c.message.c_str());
  }
  std::printf("%zu of %zu scenarios passed; junit: %s, summary: %s\n", passed, cases.size(),
              (fs::path(out) / "junit.xml").string().c_str(), (fs::path(out) / "summary.html").string().c_str());
  return passed == cases.size() ? 0 : kExpectationsNotMet;
}

int Suite(trail::sim::SuiteOptions options, const std::string& shard, const std::string& sweep_file) {
  if (!shard.empty()) options.shard = trail::sim::Shard::Parse(shard);
  if (options.trailbed.empty()) options.trailbed = fs::read_symlink("/proc/self/exe").string();
  const std::string what = sweep_file.empty() ? "suite" : "sweep";
  ProgressPrinter printer;
  auto progress = [&](const trail::sim::SuiteProgress& p) {
    printer.Update(what + " " + trail::sim::ProgressLine(p, 20), p.finished.empty() ? "" : what + ": " + p.finished);
  };
  if (sweep_file.empty()) {
    const auto cases = trail::sim::RunSuite(options, progress);
    printer.Done();
    return SuiteOutcome(cases, options.out_dir);
  }
  const trail::sim::SweepSpec spec = trail::sim::LoadSweep(sweep_file);
  if (options.out_dir.empty()) options.out_dir = (fs::path("trailbed-out") / ("sweep_" + spec.name)).string();
  const auto cases = trail::sim::RunSweep(spec, options, progress);
  printer.Done();
  size_t errors = 0;
  for (const auto& c : cases) errors += c.status == "error";
  std::printf("sweep '%s': %zu runs (%zu errors) of %s; report: %s\n", spec.name.c_str(), cases.size(), errors,
              spec.metric.c_str(), (fs::path(options.out_dir) / "sweep.html").string().c_str());
  return errors == 0 ? 0 : kExpectationsNotMet;
}

int Tune(const std::string& file, trail::sim::SuiteOptions options) {
  const trail::sim::TuneSpec spec = trail::sim::LoadTune(file);
  if (options.out_dir.empty()) options.out_dir = (fs::path("trailbed-out") / ("tune_" + spec.name)).string();
  if (options.trailbed.empty()) options.trailbed = fs::read_symlink("/proc/self/exe").string();
  const size_t runs = spec.scenarios.size() * spec.seeds.size();
  std::printf("trailbed: tuning '%s' (%s, at most %d evaluations of %zu runs each)\n", spec.name.c_str(),
              spec.algorithm.c_str(), spec.max_evaluations, runs);
  std::fflush(stdout);
  const auto start = std::chrono::steady_clock::now();
  const trail::sim::TuneResult r =
      trail::sim::RunTune(spec, options, [&](int n, const trail::sim::TuneEvaluation& e, double best) {
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::string values;
        for (size_t k = 0; k < spec.parameters.size(); ++k) {
          char buf[96];
          std::snprintf(buf, sizeof buf, "%s%s=%.4g", k ? ", " : "", spec.parameters[k].key.c_str(), e.x[k]);
          values += buf;
        }
        // Every evaluation is a line (a person reads the optimiser's path);
        // the ETA assumes every evaluation takes as long as those so far.
        std::fprintf(stderr, "tune: evaluation %d/%d  %s -> %.4g (best %.4g)  ETA %s\n", n + 1, spec.max_evaluations,
                     values.c_str(), e.value, best, Eta(wall / (n + 1) * (spec.max_evaluations - n - 1)).c_str());
      });
  std::printf("best mean %s: %.4g (start %.4g) after %zu evaluations (%s)\n", spec.objective.c_str(), r.best_value,
              r.history.front().value, r.history.size(), r.stopped_by.c_str());
  for (size_t k = 0; k < spec.parameters.size(); ++k)
    std::printf("  %s: %.6g\n", spec.parameters[k].key.c_str(), r.best_x[k]);
  std::printf("report: %s; tuned scenarios in %s\n", (fs::path(options.out_dir) / "tune.html").string().c_str(),
              (fs::path(options.out_dir) / "tuned").string().c_str());
  return 0;
}

// A suite's shards merged; a sweep's too (its plan comes along).
int Merge(const std::vector<std::string>& dirs, const std::string& out) {
  const auto cases = trail::sim::MergeSuites(dirs, out);
  for (const std::string& d : dirs) {
    const fs::path plan = fs::path(d) / "sweep_plan.json";
    if (!fs::is_regular_file(plan)) continue;
    if (fs::weakly_canonical(plan) != fs::weakly_canonical(fs::path(out) / "sweep_plan.json"))
      fs::copy_file(plan, fs::path(out) / "sweep_plan.json", fs::copy_options::overwrite_existing);
    trail::sim::WriteSweepReport(cases, out);
    std::printf("sweep report: %s\n", (fs::path(out) / "sweep.html").string().c_str());
    break;
  }
  return SuiteOutcome(cases, out);
}

int World(const std::string& scenario_path, std::string out_dir) {
  const trail::sim::Scenario scenario =
      scenario_path.empty() ? trail::sim::DefaultScenario() : trail::sim::LoadScenario(scenario_path);
  if (out_dir.empty()) out_dir = (fs::path("trailbed-out") / scenario.name / "world").string();
  const trail::worlds::World world = trail::worlds::World::Generate(scenario.world);
  trail::sim::WriteWorldReport(world, out_dir);
  std::printf("world of '%s': %.0f m of trail in %zu sections (hash %llu)\n", scenario.name.c_str(),
              world.trail().length(), world.sections().size(), static_cast<unsigned long long>(world.Hash()));
  std::printf("map: %s\nstatistics: %s\n", (fs::path(out_dir) / "map.png").string().c_str(),
              (fs::path(out_dir) / "world.json").string().c_str());
  return 0;
}

// The camera's view from a robot standing on the trail at arc length s,
// `lateral` metres left of the centreline, facing along the trail.
int View(const std::string& scenario_path, double s, double lateral, const std::string& out_png,
         const std::string& mask_png) {
  const trail::sim::Scenario scenario =
      scenario_path.empty() ? trail::sim::DefaultScenario() : trail::sim::LoadScenario(scenario_path);
  const trail::worlds::World world = trail::worlds::World::Generate(scenario.world);
  if (!(s >= 0 && s <= world.trail().length()))
    throw InputError("--s = " + std::to_string(s) + " is invalid: must be in [0, " +
                     std::to_string(world.trail().length()) + "] (the trail's length)");
  const double heading = world.trail().HeadingAt(s);
  const Eigen::Vector2d p = world.trail().PointAt(s) + lateral * Eigen::Vector2d(-std::sin(heading), std::cos(heading));
  Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
  X_WV.translation() = Eigen::Vector3d(p.x(), p.y(), world.SurfaceHeightAt(p.x(), p.y()));
  X_WV.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  trail::sim::Renderer renderer(world, scenario.light);
  trail::sim::PerspectiveCamera perspective(scenario.camera);
  renderer.SetHeadlightPose(X_WV);
  const trail::sim::RenderedView view =
      perspective.Render(renderer, X_WV * trail::sim::CameraMount(scenario.camera), scenario.light.exposure);
  std::vector<uchar> png;
  cv::imencode(".png", view.bgr, png);
  WriteAtomically(out_png, std::string(png.begin(), png.end()));
  if (!mask_png.empty()) {
    cv::imencode(".png", view.trail_mask, png);
    WriteAtomically(mask_png, std::string(png.begin(), png.end()));
  }
  std::printf("view at s = %.1f m: %ld terrain + %ld mesh triangles -> %s\n", s, renderer.stats().triangles_drawn,
              renderer.stats().mesh_triangles_drawn, out_png.c_str());
  return 0;
}

// Depth or range (m) in false colour (near red, far blue, nothing black).
cv::Mat FalseColour(const cv::Mat& depth, double max_m) {
  cv::Mat scaled;
  depth.convertTo(scaled, CV_8U, -255.0 / max_m, 255.0);
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_JET);
  colour.setTo(cv::Scalar::all(0), depth <= 0);
  return colour;
}

// Every sensor of the scenario's rig at arc length s: what a person looks
// at to judge the sensors, and their calibration files.
int RenderAll(const std::string& scenario_path, double s, double lateral, const std::string& out_dir) {
  using namespace trail::sim;
  const Scenario scenario = scenario_path.empty() ? DefaultScenario() : LoadScenario(scenario_path);
  const trail::worlds::World world = trail::worlds::World::Generate(scenario.world);
  const auto& trail = world.trail();
  if (!(s >= 0 && s <= trail.length()))
    throw InputError("--at = " + std::to_string(s) + " is invalid: must be in [0, " + std::to_string(trail.length()) +
                     "] (the trail's length)");
  const fs::path out = out_dir.empty() ? fs::path("trailbed-out") / scenario.name / "render" : fs::path(out_dir);
  const fs::path tmp = out.string() + ".tmp";
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  auto write_png = [&tmp](const std::string& name, const cv::Mat& img) {
    if (!cv::imwrite((tmp / name).string(), img)) throw InputError((tmp / name).string() + ": cannot write");
  };
  const double heading = trail.HeadingAt(s);
  const Eigen::Vector2d p = trail.PointAt(s) + lateral * Eigen::Vector2d(-std::sin(heading), std::cos(heading));
  Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
  X_WV.translation() = Eigen::Vector3d(p.x(), p.y(), world.SurfaceHeightAt(p.x(), p.y()));
  X_WV.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Renderer renderer(world, scenario.light);
  renderer.SetRobotPose(X_WV);
  renderer.SetHeadlightPose(X_WV);
  nlohmann::json truth;
  // The camera's exposure and white balance settle over the frames before.
  constexpr int kSettleFrames = 30;
  {
    const CameraSpec& cam = scenario.camera;
    CameraEffects fx(cam.effects, trail::worlds::StreamSeed(scenario.seed, "camera"));
    PerspectiveCamera perspective(cam);
    RenderedView v;
    cv::Mat picture;
    for (int n = 0; n < kSettleFrames; ++n) {
      v = perspective.Render(renderer, X_WV * CameraMount(cam), fx.exposure(), true);
      picture = fx.Apply(v.bgr);
    }
    write_png("camera.png", picture);
    write_png("camera_raw.png", v.bgr);
    write_png("camera_mask.png", v.trail_mask);
    write_png("camera_depth.png", FalseColour(v.depth, 30.0));
    CalibrationOf(cam).Save((tmp / "camera.yaml").string());
    truth["camera"] = {{"exposure", fx.exposure()}, {"level", fx.last_level()}};
  }
  {
    const FisheyeRigSpec& rig = scenario.fisheye;
    FisheyeCamera lens(rig.lens, rig.cube_face_px);
    for (const bool left : {true, false}) {
      const std::string name = left ? "fisheye_left" : "fisheye_right";
      CameraEffects fx(rig.effects, trail::worlds::StreamSeed(scenario.seed, "camera/" + name));
      RenderedView v;
      cv::Mat picture;
      for (int n = 0; n < kSettleFrames; ++n) {
        v = lens.Render(renderer, X_WV * rig.Mount(left), rig.near_m, rig.far_m, fx.exposure(), n + 1 == kSettleFrames);
        picture = fx.Apply(v.bgr);
      }
      write_png(name + ".png", picture);
      write_png(name + "_mask.png", v.trail_mask);
      write_png(name + "_range.png", FalseColour(v.depth, 10.0));
      FisheyeLensSpec calibrated = rig.lens;
      if (calibrated.model == LensModel::kScaramuzza && calibrated.pol.empty())
        calibrated.pol = FitScaramuzza(calibrated.focal_px, calibrated.focal_px * 0.5 * calibrated.fov_deg * M_PI / 180.0);
      SaveFisheyeCalibration(calibrated, rig.Mount(left), (tmp / (name + ".yaml")).string());
    }
  }
  {
    // Seed 002's Kinect pair: colour, measured depth (16-bit mm PNG and
    // false colour), exact depth.
    std::vector<KinectSpec> specs = scenario.kinects;
    if (specs.empty()) specs = {KinectLeft(), KinectRight()};
    std::vector<Kinect> kinects;
    for (const KinectSpec& spec : specs) kinects.emplace_back(spec, trail::worlds::StreamSeed(scenario.seed, "kinect/" + spec.name));
    KinectFrame frame;
    for (size_t i = 0; i < kinects.size(); ++i) {
      const Kinect* other = kinects.size() == 2 ? &kinects[1 - i] : nullptr;
      for (int n = 0; n < kSettleFrames; ++n) frame = kinects[i].Capture(renderer, X_WV, other);
      const std::string& name = specs[i].name;
      write_png(name + "_rgb.png", frame.bgr);
      write_png(name + "_depth.png", FalseColour(frame.depth, specs[i].max_range_m));
      write_png(name + "_truth_depth.png", FalseColour(frame.truth_depth, specs[i].max_range_m));
      cv::Mat mm;
      frame.depth.convertTo(mm, CV_16U, 1000.0);
      write_png(name + "_depth_mm.png", mm);
      truth[name] = {{"valid_fraction", frame.valid_fraction}};
    }
  }
  {
    std::vector<LidarSpec> lidars = scenario.lidars;
    if (lidars.empty()) lidars = {SickLms291(), HokuyoUrg04lx()};
    RayScene scene(world);
    for (const LidarSpec& spec : lidars) {
      Lidar lidar(spec, trail::worlds::StreamSeed(scenario.seed, "lidar/" + spec.name));
      const LaserScan scan = lidar.Scan(scene, X_WV, 0.0);
      write_png("lidar_" + spec.name + ".png", PlotScan(scan));
      std::ostringstream csv;
      csv << "angle_rad,range_m,truth_range_m,truth_kind\n";
      for (size_t i = 0; i < scan.ranges.size(); ++i)
        csv << scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad << "," << scan.ranges[i] << ","
            << scan.truth_range[i] << "," << static_cast<int>(scan.truth_kind[i]) << "\n";
      std::ofstream((tmp / ("lidar_" + spec.name + ".csv")).string()) << csv.str();
    }
  }
  // The trail's true state in the robot frame (seed 001's w, kappa, dx, theta).
  const trail::worlds::TrailPoint here = trail.Nearest(p, s - 5, s + 5);
  const double kappa = std::remainder(trail.HeadingAt(std::min(trail.length(), here.s + 0.5)) -
                                          trail.HeadingAt(std::max(0.0, here.s - 0.5)),
                                      2 * M_PI) /
                       (std::min(trail.length(), here.s + 0.5) - std::max(0.0, here.s - 0.5));
  truth["s_m"] = here.s;
  truth["pose"] = {{"x_m", X_WV.translation().x()}, {"y_m", X_WV.translation().y()}, {"z_m", X_WV.translation().z()},
                   {"yaw_rad", heading}};
  truth["trail"] = {{"w_m", here.width},
                    {"kappa_per_m", kappa},
                    {"dx_m", -here.lateral},
                    {"theta_rad", std::remainder(here.heading - heading, 2 * M_PI)},
                    {"note", "dx: trail centreline left of the robot (m); theta: trail direction relative to the "
                             "robot's heading, counter-clockwise (rad); kappa: curvature, + turning left"}};
  std::ofstream((tmp / "truth.json").string()) << truth.dump(2) << "\n";
  fs::remove_all(out);
  fs::rename(tmp, out);
  std::printf("sensors at s = %.1f m -> %s\n", s, out.string().c_str());
  return 0;
}

int FindTrail(const std::vector<std::string>& images, const std::string& json_out, int iterations,
              std::uint64_t seed) {
  trail::tracker::TriangleTrackerOptions options;
  options.single_image_iterations = iterations;
  options.seed = seed;
  TriangleTracker tracker(options);
  nlohmann::json out;
  out["images"] = nlohmann::json::array();
  for (const auto& path : images) {
    const cv::Mat img = ReadImage(path);
    const TriangleEstimate e = tracker.FindInImage(img);
    out["images"].push_back(EstimateJson(path, e));
    std::printf("%s: %s L=%.3f trail=%s\n", path.c_str(), std::string(trail::tracker::CueName(e.cue)).c_str(),
                e.likelihood, e.trail ? "yes" : "no");
  }
  WriteAtomically(json_out, out.dump(2) + "\n");
  std::printf("wrote %s\n", json_out.c_str());
  return 0;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int EvalImages(const std::string& image_dir, const std::string& mask_dir, const std::string& json_out,
               const std::string& overlay_dir, int iterations, std::uint64_t seed) {
  if (!fs::is_directory(image_dir)) throw InputError(image_dir + ": --images is not a directory");
  if (!fs::is_directory(mask_dir)) throw InputError(mask_dir + ": --masks is not a directory");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(image_dir)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".JPG" || ext == ".PNG")
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(image_dir + ": no .jpg/.jpeg/.png images");
  trail::tracker::TriangleTrackerOptions options;
  options.single_image_iterations = iterations;
  options.seed = seed;
  TriangleTracker tracker(options);
  std::vector<double> overlaps, baseline;
  int no_trail_images = 0, no_trail_correct = 0, trail_detected = 0;
  nlohmann::json rows = nlohmann::json::array();
  if (!overlay_dir.empty()) fs::create_directories(overlay_dir);
  for (const auto& file : files) {
    const fs::path mask_path = fs::path(mask_dir) / (file.stem().string() + ".png");
    const cv::Mat img = ReadImage(file.string());
    const cv::Mat mask_bgr = ReadImage(mask_path.string());
    if (mask_bgr.size() != img.size())
      throw InputError(mask_path.string() + ": mask size differs from its image " + file.string());
    cv::Mat mask;
    cv::inRange(mask_bgr, cv::Scalar(170, 170, 170), cv::Scalar(170, 170, 170), mask);
    const TriangleEstimate e = tracker.FindInImage(img);
    const bool has_trail = cv::countNonZero(mask) > 0;
    nlohmann::json row = EstimateJson(file.filename().string(), e);
    if (has_trail) {
      const double ov = trail::tracker::TriangleOverlap(e.triangle, mask);
      // The fixed centre-bottom triangle of seed 000's discussion, for scale.
      const Triangle fixed{0.5 * img.cols, 0.5 * img.rows, 0.25 * img.cols, 0.75 * img.cols};
      const double ov_fixed = trail::tracker::TriangleOverlap(fixed, mask);
      overlaps.push_back(ov);
      baseline.push_back(ov_fixed);
      trail_detected += e.trail ? 1 : 0;
      row["overlap"] = ov;
      std::printf("%-24s overlap %.3f  %-3s L=%.3f trail=%s\n", file.filename().string().c_str(), ov,
                  std::string(trail::tracker::CueName(e.cue)).c_str(), e.likelihood, e.trail ? "yes" : "no");
    } else {
      ++no_trail_images;
      no_trail_correct += e.trail ? 0 : 1;
      row["overlap"] = nullptr;
      std::printf("%-24s (no trail in mask)  %-3s L=%.3f trail=%s\n", file.filename().string().c_str(),
                  std::string(trail::tracker::CueName(e.cue)).c_str(), e.likelihood, e.trail ? "yes" : "no");
    }
    rows.push_back(row);
    if (!overlay_dir.empty()) {
      char caption[128];
      std::snprintf(caption, sizeof caption, "%s L=%.2f", std::string(trail::tracker::CueName(e.cue)).c_str(),
                    e.likelihood);
      cv::imwrite((fs::path(overlay_dir) / (file.stem().string() + ".png")).string(),
                  trail::sim::DrawOverlay(img, mask, e, caption));
    }
  }
  const double median = Median(overlaps);
  std::printf("\nimages with trail: %zu   median overlap: %.3f   (fixed centre-bottom triangle: %.3f)\n",
              overlaps.size(), median, Median(baseline));
  std::printf("trail reported on %d of %zu trail images; 'no trail' on %d of %d images without trail\n",
              trail_detected, overlaps.size(), no_trail_correct, no_trail_images);
  if (!json_out.empty()) {
    nlohmann::json j{{"images", rows},
                     {"median_overlap", median},
                     {"median_overlap_fixed_triangle", Median(baseline)},
                     {"trail_images", overlaps.size()},
                     {"no_trail_images", no_trail_images},
                     {"no_trail_correct", no_trail_correct}};
    WriteAtomically(json_out, j.dump(2) + "\n");
  }
  return 0;
}

int EvalArc(const std::string& scenario_path, const std::string& out_dir, const trail::sim::ArcEvalOptions& options,
            const std::string& which) {
  using namespace trail::sim;
  const Scenario scenario = scenario_path.empty() ? DefaultScenario() : LoadScenario(scenario_path);
  try {
    options.Validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  const fs::path out = out_dir.empty() ? fs::path("trailbed-out") / scenario.name / "eval" : fs::path(out_dir);
  const bool kinect = which == "kinect";
  std::printf("trailbed: evaluating %s on '%s' (frames every %.3g m)\n",
              kinect ? "seed 002's Kinect tracker" : "seed 001's arc tracker", scenario.name.c_str(), options.step_m);
  ArcEvalResult r;
  try {
    r = kinect ? EvaluateKinectTracker(scenario, options) : EvaluateArcTracker(scenario, options);
  } catch (const std::invalid_argument& e) {
    throw InputError((scenario_path.empty() ? std::string("the default scenario") : scenario_path) + ": " + e.what());
  }
  std::printf("%-8s %-22s %7s %8s %10s %8s %8s\n", "section", "cues", "frames", "overlap", "theta deg", "dx m", "w m");
  nlohmann::json rows = nlohmann::json::array();
  for (const ArcEvalRow& row : r.rows) {
    std::printf("%-8s %-22s %7d %8.3f %10.2f %8.3f %8.3f\n", row.section.c_str(), row.cues.c_str(), row.frames,
                row.median_overlap, row.median_theta_error_deg, row.median_dx_error_m, row.median_w_error_m);
    rows.push_back({{"section", row.section},
                    {"cues", row.cues},
                    {"frames", row.frames},
                    {"median_overlap", row.median_overlap},
                    {"median_theta_error_deg", row.median_theta_error_deg},
                    {"median_dx_error_m", row.median_dx_error_m},
                    {"median_w_error_m", row.median_w_error_m}});
  }
  fs::create_directories(out);
  nlohmann::json j = {{"scenario", scenario.name},
                      {"tracker", kinect ? "kinect" : "arc"},
                      {"frames", r.frames},
                      {"evaluated_m", r.evaluated_m},
                      {"step_m", options.step_m},
                      {"table1_setting", options.table1_setting},
                      {"wall_time_s", r.wall_time_s},
                      {"rows", rows}};
  WriteAtomically((out / "eval.json").string(), j.dump(2) + "\n");
  std::printf("%d frames over %.1f m in %.1f s; table: %s\n", r.frames, r.evaluated_m, r.wall_time_s,
              (out / "eval.json").string().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"trailbed: closed-loop test bed for vision-based trail following"};
  app.require_subcommand(1);

  std::string scenario_path, out_dir;
  auto* run = app.add_subcommand("run", "Run a scenario in closed loop (default: the embedded default scenario)");
  run->add_option("scenario", scenario_path, "Scenario YAML file");
  run->add_option("--out", out_dir, "Output directory (default: trailbed-out/<scenario name>)");
  bool record = false;
  run->add_flag("--record", record, "Also write DIR/log: the frames, calibration and odometry trailbed replay reads");

  std::string replay_log, replay_scenario, replay_out;
  auto* replay = app.add_subcommand("replay", "Run the tracker open-loop over a recorded log (images + calibration + odometry)");
  replay->add_option("log", replay_log, "Log folder (as trailbed run --record writes, or a real robot's)")->required();
  replay->add_option("--scenario", replay_scenario, "Scenario whose tracker and planner options to use");
  replay->add_option("--out", replay_out, "Output folder (default: LOG/replay)");

  std::string world_scenario, world_out;
  auto* world = app.add_subcommand("world", "Write an overhead map and statistics of a scenario's world");
  world->add_option("scenario", world_scenario, "Scenario YAML file (default: the embedded default)");
  world->add_option("--out", world_out, "Output directory (default: trailbed-out/<scenario name>/world)");

  std::string view_scenario, view_out, view_mask;
  double view_s = 10, view_lateral = 0;
  auto* view = app.add_subcommand("view", "Render the robot camera's view at a point of a scenario's trail");
  view->add_option("scenario", view_scenario, "Scenario YAML file (default: the embedded default)");
  view->add_option("--s", view_s, "Arc length along the trail (m)")->required();
  view->add_option("--lateral", view_lateral, "Offset left of the centreline (m)");
  view->add_option("--out", view_out, "Output PNG")->required();
  view->add_option("--mask", view_mask, "Also write the ground-truth trail mask PNG");

  std::string render_scenario, render_out;
  double render_s = 10, render_lateral = 0;
  auto* render = app.add_subcommand("render", "Write every sensor's output at a point of a scenario's trail");
  render->add_option("scenario", render_scenario, "Scenario YAML file (default: the embedded default)");
  render->add_option("--at", render_s, "Arc length along the trail (m)")->required();
  render->add_option("--lateral", render_lateral, "Offset left of the centreline (m)");
  render->add_option("--out", render_out, "Output directory (default: trailbed-out/<scenario name>/render)");

  std::vector<std::string> images;
  std::string json_out;
  int iterations = 100;
  std::uint64_t seed = 1;
  auto* find = app.add_subcommand("find-trail", "Find the trail triangle in photographs (single-image mode)");
  find->add_option("images", images, "JPEG/PNG files")->required();
  find->add_option("--json", json_out, "Output JSON file")->required();
  find->add_option("--iterations", iterations, "Particle filter iterations per image")->check(CLI::Range(1, 100000));
  find->add_option("--seed", seed, "Seed of the particle stream");

  std::string image_dir, mask_dir, overlay_dir;
  auto* eval = app.add_subcommand("eval-images", "Median overlap of single-image triangles with trail masks");
  eval->add_option("--images", image_dir, "Directory of photographs")->required();
  eval->add_option("--masks", mask_dir, "Directory of masks <stem>.png, trail = RGB 170,170,170")->required();
  eval->add_option("--json", json_out, "Also write per-image results to this JSON file");
  eval->add_option("--overlays", overlay_dir, "Write overlay PNGs into this directory");
  eval->add_option("--iterations", iterations, "Particle filter iterations per image")->check(CLI::Range(1, 100000));
  eval->add_option("--seed", seed, "Seed of the particle stream");

  std::string arc_scenario, arc_out;
  trail::sim::ArcEvalOptions arc_options;
  bool scenario_ranges = false;
  std::string eval_tracker = "arc";
  auto* arc_eval = app.add_subcommand("eval", "Three cue sets against the truth: seed 001's Table I (arc tracker) or seed 002's Kinect tracker");
  arc_eval->add_option("scenario", arc_scenario, "Scenario YAML file (default: the embedded default)");
  arc_eval->add_option("--out", arc_out, "Output directory (default: trailbed-out/<scenario name>/eval)");
  arc_eval->add_option("--step", arc_options.step_m, "Frame spacing along the trail (m)");
  arc_eval->add_option("--length", arc_options.length_m, "Trail length to evaluate from the start (m; default: all)");
  arc_eval->add_option("--weave", arc_options.weave_m, "The driver's weave about the centreline (m)");
  arc_eval->add_option("--tracker", eval_tracker, "arc: seed 001's Table I (L_appear, L_structure, both); kinect: seed 002's tracker (L_colour, L_structure, weighted)")
      ->check(CLI::IsMember({"arc", "kinect"}));
  arc_eval->add_flag("--scenario-ranges", scenario_ranges,
                     "Use the scenario's tracker.arc range and limits instead of Table I's (d_max 2 m, kappa 0)");

  std::vector<std::string> check_files;
  auto* check = app.add_subcommand("check", "Validate scenario, sweep and tuning files (exit 2 when any is bad)");
  check->add_option("files", check_files, "YAML files")->required();

  // The options of the commands that run many runs (suite, sweep, tune).
  auto runner_options = [](CLI::App* cmd, trail::sim::SuiteOptions& o, const std::string& out_default,
                           std::string* shard) {
    cmd->add_option("-j,--jobs", o.jobs, "Runs at the same time")->check(CLI::Range(1, 256));
    cmd->add_option("--out", o.out_dir, "Output folder (default: " + out_default + ")");
    cmd->add_option("--timeout", o.timeout_s, "Wall time (s) after which a run is killed (an error; scores 0 in tune)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--trailbed", o.trailbed, "The trailbed executable each run is (default: this one)");
    if (!shard) return;
    cmd->add_option("--shard", *shard, "Run only shard K of N (K/N): every N-th run in a fixed order");
    cmd->add_flag("--rerun", o.rerun, "Rerun runs that already have a result in --out");
  };

  trail::sim::SuiteOptions suite_options;
  std::string shard;
  auto* suite = app.add_subcommand("suite", "Run many scenarios, each in its own process; junit.xml + summary");
  suite->add_option("inputs", suite_options.inputs, "Scenario files or folders of *.yaml")->required();
  runner_options(suite, suite_options, "trailbed-out/suite", &shard);

  std::string reference_out;
  auto* reference = app.add_subcommand("scenario-reference",
                                       "Write the scenario keys' reference (docs/scenario-reference.md) from the structs");
  reference->add_option("--out", reference_out, "Output file (default: standard output)");

  std::string sweep_file;
  trail::sim::SuiteOptions sweep_options;
  sweep_options.out_dir.clear();
  std::string sweep_shard;
  auto* sweep = app.add_subcommand("sweep", "Vary scenario keys over a grid or random samples, plot the metric");
  sweep->add_option("file", sweep_file, "Sweep YAML file")->required();
  runner_options(sweep, sweep_options, "trailbed-out/sweep_<name>", &sweep_shard);

  std::string tune_file;
  trail::sim::SuiteOptions tune_options;
  tune_options.out_dir.clear();
  auto* tune = app.add_subcommand("tune", "Maximise a metric over scenarios and seeds by changing keys (NLopt)");
  tune->add_option("file", tune_file, "Tuning YAML file")->required();
  runner_options(tune, tune_options, "trailbed-out/tune_<name>", nullptr);

  std::vector<std::string> merge_dirs;
  std::string merge_out;
  auto* merge = app.add_subcommand("merge", "Combine the output folders of a suite's shards");
  merge->add_option("folders", merge_dirs, "Shard output folders")->required();
  merge->add_option("--out", merge_out, "Merged output folder")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*run) return Run(scenario_path, out_dir, record);
    if (*replay) return Replay(replay_log, replay_scenario, replay_out);
    if (*check) return Check(check_files);
    if (*reference) {
      if (reference_out.empty())
        std::fputs(trail::sim::ScenarioReference().c_str(), stdout);
      else
        WriteAtomically(reference_out, trail::sim::ScenarioReference());
      return 0;
    }
    if (*suite) return Suite(suite_options, shard, "");
    if (*sweep) return Suite(sweep_options, sweep_shard, sweep_file);
    if (*merge) return Merge(merge_dirs, merge_out);
    if (*tune) return Tune(tune_file, tune_options);
    if (*world) return World(world_scenario, world_out);
    if (*view) return View(view_scenario, view_s, view_lateral, view_out, view_mask);
    if (*render) return RenderAll(render_scenario, render_s, render_lateral, render_out);
    if (*find) return FindTrail(images, json_out, iterations, seed);
    if (*eval) return EvalImages(image_dir, mask_dir, json_out, overlay_dir, iterations, seed);
    if (*arc_eval) {
      arc_options.table1_setting = !scenario_ranges;
      return EvalArc(arc_scenario, arc_out, arc_options, eval_tracker);
    }
  } catch (const trail::sim::ScenarioError& e) {
    std::fprintf(stderr, "trailbed: %s\n", e.what());
    return 2;
  } catch (const trail::sim::MeshError& e) {
    std::fprintf(stderr, "trailbed: %s\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "trailbed: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "trailbed: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "trailbed: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
