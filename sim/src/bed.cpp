#include "trail/sim/bed.hpp"
#include "trail/sim/replay.hpp"
#include "trail/sim/run_report.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <deque>
#include <future>
#include <memory>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <tuple>
#include <unistd.h>

#include "trail/sim/camera_effects.hpp"
#include "trail/sim/fisheye.hpp"
#include "trail/sim/kinect.hpp"
#include "trail/sim/lidar.hpp"
#include "trail/sim/ray_scene.hpp"
#include "trail/sim/renderer.hpp"
#include "trail/sim/robot.hpp"
#include "trail/tracker/lidar_obstacles.hpp"

namespace trail::sim {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// A number as a person reads it in a message: up to 4 significant digits.
std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

double WrapAngle(double a) { return std::remainder(a, 2 * std::numbers::pi); }

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(mid), v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + static_cast<long>(mid)));
  return m;
}

void WriteAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error(path.string() + ": cannot write");
  }
  fs::rename(tmp, path);
}

// Where the robot is relative to the trail, searched near the last arc length
// so that a trail folding back on itself is not mistaken for progress.
worlds::TrailPoint Locate(const worlds::Trail& trail, const Eigen::Vector2d& p, double s_hint) {
  return trail.Nearest(p, s_hint - 6.0, s_hint + 6.0);
}

tracker::PlanarScan Planar(const LaserScan& s) {
  return {s.angle_min_rad, s.angle_increment_rad, s.range_min_m, s.range_max_m, s.ranges};
}

std::string TraceHeader() {
  return "t_s,x_m,y_m,z_m,yaw_rad,s_m,lateral_m,heading_error_rad,width_m,"
         "x_top,y_top,x_left,x_right,cue,likelihood,trail,v_mps,omega_radps,overlap,"
         "odom_x_m,odom_y_m,odom_yaw_rad,gyro_yaw_rate_radps,exposure,trail_kappa_per_m,trail_dx_m,trail_theta_rad,"
         "est_w_m,est_kappa_per_m,est_dx_m,est_theta_rad,segment\n";
}

std::string TraceRow(const FrameRecord& f) {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                "%s,%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                "%.17g,%.17g,%.17g,%.17g,%d\n",
                f.t_s, f.x_m, f.y_m, f.z_m, f.yaw_rad, f.s_m, f.lateral_m, f.heading_error_rad,
                f.width_m, f.triangle.x_top, f.triangle.y_top, f.triangle.x_left, f.triangle.x_right,
                std::string(tracker::CueName(f.cue)).c_str(), f.likelihood, f.trail ? 1 : 0, f.v_mps,
                f.omega_radps, f.overlap, f.odom_x_m, f.odom_y_m, f.odom_yaw_rad, f.gyro_yaw_rate_radps,
                f.exposure, f.trail_kappa_per_m, f.trail_dx_m, f.trail_theta_rad, f.arc.w, f.arc.kappa, f.arc.dx,
                f.arc.theta, f.segment);
  return buf;
}

}  // namespace

cv::Mat DrawOverlay(const cv::Mat& bgr, const cv::Mat& trail_mask,
                    const tracker::TriangleEstimate& estimate, const std::string& caption) {
  cv::Mat out = bgr.clone();
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(trail_mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(out, contours, -1, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  static const cv::Scalar kCueColour[] = {cv::Scalar(0, 0, 255), cv::Scalar(0, 200, 0),
                                          cv::Scalar(255, 0, 0)};
  const auto v = estimate.triangle.Vertices(estimate.image_size.height);
  std::vector<cv::Point> poly;
  for (const auto& p : v) poly.emplace_back(cvRound(p.x), cvRound(p.y));
  const cv::Scalar colour = kCueColour[static_cast<int>(estimate.cue)];
  cv::polylines(out, poly, true, colour, estimate.trail ? 2 : 1, cv::LINE_AA);
  cv::putText(out, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(out, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return out;
}

cv::Mat DrawArcOverlay(const cv::Mat& bgr, const tracker::FisheyeModel& camera, const tracker::TrailState& truth,
                       const tracker::ArcEstimate& estimate, double d_min, double d_max, const std::string& caption) {
  cv::Mat out = bgr.clone();
  // A region's outline on the ground, through the lens.
  auto outline = [&camera, d_min, d_max](const tracker::TrailState& x) {
    std::vector<cv::Point> poly;
    for (const Eigen::Vector2d& g : tracker::Outlines(x, d_min, d_max, x.w, 24).trail) {
      const auto uv = camera.Project(camera.X_VC.inverse() * Eigen::Vector3d(g.x(), g.y(), 0.0));
      if (uv) poly.emplace_back(cvRound(uv->x()), cvRound(uv->y()));
    }
    return poly;
  };
  static const cv::Scalar kCueColour[] = {cv::Scalar(0, 0, 255), cv::Scalar(0, 200, 0), cv::Scalar(255, 0, 0)};
  cv::polylines(out, outline(truth), true, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  cv::polylines(out, outline(estimate.state), true, kCueColour[static_cast<int>(estimate.cue)], estimate.trail ? 2 : 1,
                cv::LINE_AA);
  cv::putText(out, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(out, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return out;
}

cv::Mat DrawKinectOverlay(const std::vector<cv::Mat>& pictures, const tracker::KinectTracker& tracker,
                          const tracker::KinectMaps& m, const tracker::TrailState& truth,
                          const tracker::KinectEstimate& estimate, const std::string& caption) {
  const tracker::KinectTrackerOptions& o = tracker.options();
  const cv::Scalar kTruth(0, 255, 255), kEstimate(0, 0, 255);
  const int thick = estimate.arc.trail ? 2 : 1;
  // The pictures, each with both regions through its calibration (the
  // outline's points behind a camera left out).
  std::vector<cv::Mat> row;
  for (size_t c = 0; c < pictures.size() && c < tracker.cameras().size(); ++c) {
    const tracker::PinholeCamera& cam = tracker.cameras()[c];
    cv::Mat picture = pictures[c].clone();
    auto outline = [&](const tracker::TrailState& x) {
      std::vector<cv::Point> poly;
      for (const Eigen::Vector2d& g : tracker::Outlines(x, o.d_min, o.d_max, x.w, 24).trail)
        if (const auto uv = cam.Project(cam.X_VC.inverse() * Eigen::Vector3d(g.x(), g.y(), 0.0)))
          poly.emplace_back(cvRound(uv->x() * picture.cols / cam.width), cvRound(uv->y() * picture.rows / cam.height));
      return poly;
    };
    cv::polylines(picture, outline(truth), true, kTruth, 1, cv::LINE_AA);
    cv::polylines(picture, outline(estimate.arc.state), true, kEstimate, thick, cv::LINE_AA);
    row.push_back(picture);
  }
  cv::Mat top;
  cv::hconcat(row, top);
  // The maps, 4 px a cell, x forward up the page and y to the left.
  constexpr int kPx = 4;
  const cv::Size map_size(m.cols * kPx, m.rows * kPx);
  auto to_px = [&](double x, double y) {
    return cv::Point(cvRound((m.cols - (y - m.y_min_m) / m.cell_m) * kPx), cvRound((m.rows - (x - m.x_min_m) / m.cell_m) * kPx));
  };
  auto cell_rect = [&](int cell) {
    const int r = cell / m.cols, c = cell % m.cols;
    return cv::Rect((m.cols - 1 - c) * kPx, (m.rows - 1 - r) * kPx, kPx, kPx);
  };
  auto draw_regions = [&](cv::Mat& map) {
    for (const auto& [x, colour, width] :
         {std::tuple{truth, kTruth, 1}, std::tuple{estimate.arc.state, kEstimate, thick}}) {
      std::vector<cv::Point> poly;
      for (const Eigen::Vector2d& g : tracker::Outlines(x, o.d_min, o.d_max, x.w, 24).trail) poly.push_back(to_px(g.x(), g.y()));
      cv::polylines(map, poly, true, colour, width, cv::LINE_AA);
    }
    // The robot's origin.
    cv::circle(map, to_px(0, 0), 3, cv::Scalar(255, 255, 255), -1);
  };
  std::vector<cv::Mat> maps;
  {
    // Mode labels in a fixed palette (seed 002 Fig. 4b).
    cv::Mat map(map_size, CV_8UC3, cv::Scalar(40, 40, 40));
    for (size_t i = 0; i < m.colour_cells.size(); ++i) {
      const int label = m.labels[i];
      cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((label * 180 / std::max(1, m.label_count)) % 180, 200, 230)), bgr;
      cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
      map(cell_rect(m.colour_cells[i].pixel)).setTo(bgr.at<cv::Vec3b>(0, 0));
    }
    draw_regions(map);
    maps.push_back(map);
  }
  for (int which = 0; which < 2; ++which) {
    // Badness in false colour, 0 to twice the likelihood's scale.
    cv::Mat grey(map_size, CV_8UC1, cv::Scalar(0)), mask(map_size, CV_8UC1, cv::Scalar(0));
    const std::vector<float>& v = which == 0 ? m.height_mad : m.normal_mad;
    const double full = 2 * (which == 0 ? o.height_scale_m : o.normal_scale);
    for (size_t i = 0; i < m.structure_cells.size(); ++i) {
      const cv::Rect r = cell_rect(m.structure_cells[i].pixel);
      grey(r).setTo(cv::saturate_cast<uchar>(255.0 * v[i] / full));
      mask(r).setTo(255);
    }
    cv::Mat map;
    cv::applyColorMap(grey, map, cv::COLORMAP_INFERNO);
    map.setTo(cv::Scalar(40, 40, 40), mask == 0);
    draw_regions(map);
    maps.push_back(map);
  }
  cv::Mat bottom;
  cv::hconcat(maps, bottom);
  const int width = std::max(top.cols, bottom.cols);
  cv::Mat out(top.rows + bottom.rows + 24, width, CV_8UC3, cv::Scalar(0, 0, 0));
  top.copyTo(out(cv::Rect(0, 0, top.cols, top.rows)));
  bottom.copyTo(out(cv::Rect(0, top.rows + 24, bottom.cols, bottom.rows)));
  char legend[160];
  std::snprintf(legend, sizeof legend, "labels | height MAD | normal MAD   weights: colour %.2f structure %.2f",
                estimate.weights.appearance, estimate.weights.structure);
  cv::putText(out, legend, {8, top.rows + 17}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::putText(out, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(out, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return out;
}

bool RunResult::passed() const {
  return std::all_of(expectations.begin(), expectations.end(), [](const ExpectationOutcome& e) { return e.passed; });
}

std::optional<double> MetricValue(const RunResult& r, const std::string& metric) {
  if (metric == "autonomous_distance_m") return r.autonomous_distance_m;
  if (metric == "total_autonomous_distance_m") return r.total_autonomous_distance_m;
  if (metric == "longest_segment_m") return r.longest_segment_m;
  if (metric == "interventions") return r.interventions;
  if (metric == "interventions_per_km") return r.interventions_per_km;
  if (metric == "median_overlap") return r.median_overlap;
  if (metric == "trail_reported_fraction") return r.trail_reported_fraction;
  if (metric == "odometry_drift_per_m") return r.odometry_drift_per_m;
  if (metric == "sim_time_s") return r.sim_time_s;
  if (metric == "frames") return static_cast<double>(r.frames.size());
  if (metric == "kinect_structure_weight_mean")
    return r.kinect_tracked_frames > 0
               ? std::optional<double>(r.kinect_structure_weight_sum / static_cast<double>(r.kinect_tracked_frames))
               : std::nullopt;
  if (metric == "kinect_valid_depth_fraction")
    return r.kinect_frames > 0 ? std::optional<double>(r.kinect_valid_sum / static_cast<double>(r.kinect_frames))
                               : std::nullopt;
  // A bug: ExpectableMetrics() names a metric this function does not know.
  std::fprintf(stderr, "trailbed: bug: no value for metric '%s'\n", metric.c_str());
  std::abort();
}

std::vector<ExpectationOutcome> CheckExpectations(const Expectations& expect, const RunResult& result) {
  std::vector<ExpectationOutcome> out;
  char buf[256];
  for (const MetricBound& b : expect.bounds) {
    const std::optional<double> value = MetricValue(result, b.metric);
    ExpectationOutcome o{b.metric, false, ""};
    std::string wanted;
    if (b.min) wanted += ">= " + Number(*b.min);
    if (b.max) wanted += std::string(wanted.empty() ? "" : " and ") + "<= " + Number(*b.max);
    if (!value) {
      o.message = b.metric + ": the run has no such value, expected " + wanted;
    } else {
      o.passed = (!b.min || *value >= *b.min) && (!b.max || *value <= *b.max);
      std::snprintf(buf, sizeof buf, "%s = %s, expected %s", b.metric.c_str(), Number(*value).c_str(), wanted.c_str());
      o.message = buf;
      if (b.min && *value < *b.min) o.message += " (" + Number(*b.min - *value) + " short)";
      if (b.max && *value > *b.max) o.message += " (" + Number(*value - *b.max) + " over)";
    }
    out.push_back(o);
  }
  if (!expect.failure_reasons.empty()) {
    const auto& r = expect.failure_reasons;
    ExpectationOutcome o{"failure_reason", std::find(r.begin(), r.end(), result.failure_reason) != r.end(), ""};
    std::string allowed;
    for (const auto& name : r) allowed += (allowed.empty() ? "" : ", ") + name;
    o.message = "failure_reason = " + result.failure_reason + ", expected one of: " + allowed;
    out.push_back(o);
  }
  return out;
}

RunResult RunScenario(const Scenario& scenario, const std::string& out_dir,
                      const std::function<void(const RunProgress&)>& progress) {
  scenario.Validate();
  const auto wall_start = Clock::now();
  RunResult result;
  const bool writing = !out_dir.empty();
  const fs::path out(out_dir);
  if (writing) {
    fs::create_directories(out);
    if (scenario.run.overlay_every_s > 0) fs::create_directories(out / "overlays");
  }

  // The world and the simulator side.
  const worlds::World world = worlds::World::Generate(scenario.world);
  result.world_hash = world.Hash();
  const worlds::Trail& trail = world.trail();
  const double s0 = scenario.run.start_s_m;
  // The robot's physics; a restart builds it anew where the person puts it.
  auto physics = std::make_unique<Physics>(world, scenario.robot, trail.PointAt(s0), trail.HeadingAt(s0),
                                           scenario.run.physics_rate_hz);
  // The robot's own motion sensing, from the start pose; the gyro has its
  // own random stream.
  Odometry odometry(scenario.robot, scenario.proprioception,
                    Pose2{trail.PointAt(s0).x(), trail.PointAt(s0).y(), trail.HeadingAt(s0)});
  Gyro gyro(scenario.proprioception, worlds::StreamSeed(scenario.seed, "gyro"));
  Renderer renderer(world, scenario.light);
  // Laser scanners, each with its own stream, over one shared ray scene.
  std::unique_ptr<RayScene> ray_scene;
  std::vector<Lidar> lidars;
  std::vector<long> next_scan(scenario.lidars.size(), 0);  // index of each lidar's next scan
  std::vector<std::ostringstream> scan_logs(scenario.lidars.size());
  struct ScanRequest {
    size_t lidar;
    Eigen::Isometry3d X_WV;
    double t_s;
  };
  std::vector<ScanRequest> scan_queue;
  // Casts the queued scans in order; returns the wall time they took.
  // Casts the queued scans in order; returns the wall time they took, and
  // (when `latest` is given) each lidar's last scan of the batch.
  auto run_scans = [&lidars, &ray_scene, &scan_logs, writing, record = scenario.run.record_scans](
                       const std::vector<ScanRequest>& requests, std::vector<std::optional<LaserScan>>* latest = nullptr) {
    const auto a = Clock::now();
    if (latest) latest->assign(lidars.size(), std::nullopt);
    for (const ScanRequest& q : requests) {
      const LaserScan scan = lidars[q.lidar].Scan(*ray_scene, q.X_WV, q.t_s);
      if (latest) (*latest)[q.lidar] = scan;
      if (!writing || !record) continue;
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.17g", q.t_s);
      std::ostringstream& log = scan_logs[q.lidar];
      log << buf;
      for (float r : scan.ranges) {
        std::snprintf(buf, sizeof buf, ",%.4f", static_cast<double>(r));
        log << buf;
      }
      log << "\n";
    }
    return Seconds(a, Clock::now());
  };
  if (!scenario.lidars.empty()) ray_scene = std::make_unique<RayScene>(world);
  for (const LidarSpec& spec : scenario.lidars)
    lidars.emplace_back(spec, worlds::StreamSeed(scenario.seed, "lidar/" + spec.name));
  PerspectiveCamera perspective(scenario.camera);
  // The camera's exposure, sensor and processing, with its own noise stream.
  CameraEffects camera_effects(scenario.camera.effects, worlds::StreamSeed(scenario.seed, "camera"));
  // Seed 001's fisheye pair, when the scenario has it: each lens its own
  // effects and stream; the robot's own mesh is in their view.
  const FisheyeRigSpec& rig = scenario.fisheye;
  std::unique_ptr<FisheyeCamera> fisheye;
  std::vector<CameraEffects> fisheye_effects;
  // Seed 001's tracker steers instead of seed 000's when the scenario says.
  const bool arc_mode = scenario.tracker_kind == "arc";
  tracker::FisheyeModel left_model;
  std::unique_ptr<tracker::ArcTracker> arc;
  if (rig.enabled) {
    fisheye = std::make_unique<FisheyeCamera>(rig.lens, rig.cube_face_px);
    fisheye_effects.emplace_back(rig.effects, worlds::StreamSeed(scenario.seed, "camera/fisheye_left"));
    fisheye_effects.emplace_back(rig.effects, worlds::StreamSeed(scenario.seed, "camera/fisheye_right"));
    FisheyeLensSpec calibrated = rig.lens;
    if (calibrated.model == LensModel::kScaramuzza && calibrated.pol.empty())
      calibrated.pol = FitScaramuzza(calibrated.focal_px, calibrated.focal_px * 0.5 * calibrated.fov_deg * std::numbers::pi / 180.0);
    if (writing) {
      SaveFisheyeCalibration(calibrated, rig.Mount(true), (out / "fisheye_left.yaml").string());
      SaveFisheyeCalibration(calibrated, rig.Mount(false), (out / "fisheye_right.yaml").string());
    }
    if (arc_mode) {
      // The arc tracker knows the left lens from its calibration file only.
      const fs::path file = writing ? out / "fisheye_left.yaml"
                                    : fs::temp_directory_path() / ("trailbed_fisheye_left_" + std::to_string(getpid()) + ".yaml");
      if (!writing) SaveFisheyeCalibration(calibrated, rig.Mount(true), file.string());
      left_model = tracker::FisheyeModel::Load(file.string());
      if (!writing) fs::remove(file);
      if (scenario.arc_tracker.structure_weight > 0) {
        // The structure cue needs the right lens too, from its own file.
        const fs::path right_file = writing ? out / "fisheye_right.yaml"
                                            : fs::temp_directory_path() /
                                                  ("trailbed_fisheye_right_" + std::to_string(getpid()) + ".yaml");
        if (!writing) SaveFisheyeCalibration(calibrated, rig.Mount(false), right_file.string());
        const tracker::FisheyeModel right_model = tracker::FisheyeModel::Load(right_file.string());
        if (!writing) fs::remove(right_file);
        arc = std::make_unique<tracker::ArcTracker>(left_model, right_model, scenario.arc_tracker);
      } else {
        arc = std::make_unique<tracker::ArcTracker>(left_model, scenario.arc_tracker);
      }
    }
  }
  const long steps_per_fisheye = rig.enabled ? std::lround(scenario.run.physics_rate_hz / rig.rate_hz) : 0;
  // Seed 002's Kinects, when listed: colour and measured depth, each its own
  // streams. Each one's calibration is written to <name>.yaml; with
  // tracker.kind kinect, seed 002's tracker knows them from those files
  // only and steers on their frames.
  const bool kinect_mode = scenario.tracker_kind == "kinect";
  std::vector<Kinect> kinects;
  std::vector<long> steps_per_kinect;
  std::vector<tracker::PinholeCamera> kinect_calibrations;
  std::vector<std::string> kinect_calibration_files;
  for (const KinectSpec& spec : scenario.kinects) {
    kinects.emplace_back(spec, worlds::StreamSeed(scenario.seed, "kinect/" + spec.name));
    steps_per_kinect.push_back(std::lround(scenario.run.physics_rate_hz / spec.rate_hz));
    const fs::path file = writing ? out / (spec.name + ".yaml")
                                  : fs::temp_directory_path() / ("trailbed_" + spec.name + "_" + std::to_string(getpid()) + ".yaml");
    CalibrationOf(spec).Save(file.string());
    kinect_calibrations.push_back(tracker::PinholeCamera::Load(file.string()));
    if (writing) kinect_calibration_files.push_back(file.string());
    else fs::remove(file);
  }
  std::unique_ptr<tracker::KinectTracker> kinect_tracker;
  if (kinect_mode) kinect_tracker = std::make_unique<tracker::KinectTracker>(kinect_calibrations, scenario.kinect_tracker);
  double next_kinect_overlay_t = 0;
  double next_fisheye_overlay_t = 0;
  // The pair's remaps and camera effects, on the other core; its result is
  // the left lens' picture (what the arc tracker works on).
  std::shared_future<std::array<cv::Mat, 2>> fisheye_job;
  const Eigen::Isometry3d X_VC = CameraMount(scenario.camera);
  const auto after_world = Clock::now();
  result.stages.world_s = Seconds(wall_start, after_world);

  // The robot side knows only its calibration file, as on a real robot.
  const tracker::PinholeCamera calibration = CalibrationOf(scenario.camera);
  tracker::PinholeCamera camera = calibration;
  if (writing) {
    calibration.Save((out / "camera.yaml").string());
    camera = tracker::PinholeCamera::Load((out / "camera.yaml").string());
  }
  tracker::TriangleTracker tracker(scenario.tracker);
  const tracker::TrianglePlanner planner(scenario.planner, scenario.tracker.confidence_threshold);

  // The cameras have been running before the robot sets off: their exposure
  // and white balance settle on the start pose first.
  {
    constexpr int kSettleFrames = 20;
    const Eigen::Isometry3d X_WV0 = physics->VehiclePose();
    renderer.SetHeadlightPose(X_WV0);
    // Every camera sees the robot where its view reaches it, and its shadow.
    renderer.SetRobotPose(X_WV0);
    for (int n = 0; scenario.tracker_kind == "triangle" && n < kSettleFrames; ++n)
      camera_effects.Apply(perspective.Render(renderer, X_WV0 * X_VC, camera_effects.exposure()).bgr);
    for (int n = 0; fisheye && n < kSettleFrames; ++n)
      for (int side = 0; side < 2; ++side) {
        CameraEffects& fx = fisheye_effects[static_cast<size_t>(side)];
        fx.Apply(fisheye->Render(renderer, X_WV0 * rig.Mount(side == 0), rig.near_m, rig.far_m, fx.exposure()).bgr);
      }
    for (int n = 0; n < kSettleFrames; ++n)
      for (size_t i = 0; i < kinects.size(); ++i) kinects[i].Capture(renderer, X_WV0, kinects.size() == 2 ? &kinects[1 - i] : nullptr);
  }

  std::ostringstream trace;
  trace << TraceHeader();
  const RunSpec& run = scenario.run;
  const int steps_per_frame = static_cast<int>(std::lround(run.physics_rate_hz / scenario.camera.rate_hz));
  const double s_end = run.distance_m > 0 ? s0 + run.distance_m : trail.length() - run.end_margin_m;
  const bool restarts = run.mode != "until_failure";
  double s_now = s0, s_best = s0;
  // The current segment (from the start or the last restart).
  int segment = 0;
  double segment_s = s0, segment_t = 0;
  double drift_error_m = 0, drift_distance_m = 0;
  std::string last_collision_with;
  double progress_mark_s = s0, progress_mark_t = 0;
  double lost_since = -1;
  double next_overlay_t = 0;
  std::vector<double> overlaps;
  int reported = 0;
  const Eigen::Vector2d half = 0.5 * scenario.robot.footprint_m;
  const Eigen::Vector2d corners[4] = {{half.x(), half.y()}, {half.x(), -half.y()},
                                      {-half.x(), half.y()}, {-half.x(), -half.y()}};

  // Frames rendered whose tracker output has not yet taken effect.
  struct RobotOutput {
    tracker::TriangleEstimate estimate;
    tracker::ArcEstimate arc;
    tracker::KinectEstimate kinect;
    // The Kinect tracker's maps of this frame, when its overlay is drawn.
    std::shared_ptr<const tracker::KinectMaps> kinect_maps;
    cv::Mat picture;        // the fisheye picture the arc tracker saw
    cv::Mat picture_right;  // and the right one (the log keeps it)
    tracker::Command command;
    double wall_s{0};
    double lidar_wall_s{0};
    long scans{0};
  };
  struct Pending {
    long apply_step{0};
    FrameRecord record;
    RenderedView view;
    std::vector<tracker::KinectImage> kinect;  // the Kinects' frames (seed 002's tracker)
    std::future<RobotOutput> result;
  };
  std::deque<Pending> pending;
  // The camera's frames with their overlays, when the run writes a video.
  std::unique_ptr<OverlayVideo> video;
  // The log `trailbed replay` reads, when the run records one.
  std::unique_ptr<LogWriter> log;
  if (writing && run.record)
    log = std::make_unique<LogWriter>(
        (out / "log").string(), scenario.tracker_kind,
        arc_mode      ? std::vector<std::string>{(out / "fisheye_left.yaml").string(), (out / "fisheye_right.yaml").string()}
        : kinect_mode ? kinect_calibration_files
                      : std::vector<std::string>{(out / "camera.yaml").string()});
  if (writing && run.video)
    video = std::make_unique<OverlayVideo>((out / "video.mp4").string(),
                                           arc_mode      ? rig.rate_hz
                                           : kinect_mode ? scenario.kinects[0].rate_hz
                                                         : scenario.camera.rate_hz);
  // Waits for the robot's work in flight; its commands are dropped, its
  // scans counted.
  auto drain_pending = [&] {
    for (Pending& frame : pending) {
      const RobotOutput output = frame.result.get();
      result.stages.lidar_s += output.lidar_wall_s;
      result.scans += output.scans;
    }
    pending.clear();
  };
  Pose2 last_odometry = odometry.pose();
  // The newest camera frame the tracker has not taken yet (and, with the
  // arc tracker, the pair's pictures of it).
  std::optional<Pending> captured;
  std::shared_future<std::array<cv::Mat, 2>> captured_pictures;
  const long steps_per_tracker = std::lround(run.physics_rate_hz / scenario.tracker_rate_hz);
  const long latency_steps = std::lround(run.command_latency_s * run.physics_rate_hz);

  for (long step = 0;; ++step) {
    const double t = static_cast<double>(step) / run.physics_rate_hz;
    const Eigen::Isometry3d X_WV = physics->VehiclePose();
    const Eigen::Vector2d p = X_WV.translation().head<2>();
    const worlds::TrailPoint here = Locate(trail, p, s_now);
    s_now = here.s;
    s_best = std::max(s_best, s_now);

    // Failures are checked on every physics step, on the true pose.
    std::string failure;
    const Eigen::Vector3d up = X_WV.linear().col(2);
    if (std::acos(std::clamp(up.z(), -1.0, 1.0)) > run.tip_over_deg * std::numbers::pi / 180.0)
      failure = "tipped_over";
    for (const auto& c : corners) {
      if (!failure.empty()) break;
      const Eigen::Vector2d pc = (X_WV * Eigen::Vector3d(c.x(), c.y(), 0)).head<2>();
      const worlds::TrailPoint tp = Locate(trail, pc, s_now);
      if (std::abs(tp.lateral) - 0.5 * tp.width > run.off_trail_margin_m) failure = "off_trail";
    }
    if (failure.empty()) {
      // Running into a trunk, rock, log or railing with the body.
      if (const auto hit = physics->ChassisContact()) {
        failure = "collision";
        const worlds::Solid& solid = world.solids()[*hit];
        const auto& names = world.asset_names();
        const std::string with = solid.instance >= 0 ? names[world.instances()[solid.instance].asset] : "solid";
        if (result.collision_with.empty()) {  // the first collision of the run
          result.collision_at_m = X_WV.translation();
          result.collision_speed_mps = physics->Velocity().norm();
        }
        result.collision_with = result.collision_with.empty() ? with : result.collision_with;
        last_collision_with = with;
      }
    }
    if (failure.empty() && s_now >= s_end) failure = "end_of_trail";
    if (failure.empty() && s_best - progress_mark_s >= run.no_progress_distance_m) {
      progress_mark_s = s_best;
      progress_mark_t = t;
    }
    if (failure.empty() && t - progress_mark_t > run.no_progress_time_s) failure = "no_progress";
    if (failure.empty() && lost_since >= 0 && t - lost_since > run.lost_time_s) failure = "tracker_lost";
    if (failure.empty() && t >= run.max_time_s) failure = "time_limit";
    if (!failure.empty()) {
      const Eigen::Vector2d err = X_WV.translation().head<2>() - Eigen::Vector2d(odometry.pose().x, odometry.pose().y);
      if (odometry.distance_m() > 1.0) {
        drift_error_m += err.norm();
        drift_distance_m += odometry.distance_m();
      }
      result.segments.push_back({segment_s, s_best, segment_t, t, failure,
                                 failure == "collision" ? last_collision_with : std::string()});
      const double s_restart = s_best + run.restart_advance_m;
      const bool restartable = restarts && failure != "end_of_trail" && failure != "time_limit";
      if (restartable && result.interventions >= run.max_interventions) failure = "intervention_limit";
      else if (restartable && s_restart >= s_end) failure = "end_of_trail";
      if (restartable && failure == result.segments.back().reason) {
        // A person puts the robot back on the centreline, past where it got
        // to, facing along the trail; the software starts afresh there.
        drain_pending();
        physics = std::make_unique<Physics>(world, scenario.robot, trail.PointAt(s_restart), trail.HeadingAt(s_restart),
                                            run.physics_rate_hz);
        odometry = Odometry(scenario.robot, scenario.proprioception,
                            Pose2{trail.PointAt(s_restart).x(), trail.PointAt(s_restart).y(), trail.HeadingAt(s_restart)});
        last_odometry = odometry.pose();
        captured.reset();
        tracker.Reset();
        if (arc) arc->Reset();
        if (kinect_tracker) kinect_tracker->Reset();
        ++result.interventions;
        ++segment;
        s_now = s_best = progress_mark_s = segment_s = s_restart;
        progress_mark_t = segment_t = t;
        lost_since = -1;
        continue;
      }
      result.failure_reason = failure;
      result.sim_time_s = t;
      break;
    }

    if (progress && step % static_cast<long>(std::lround(run.physics_rate_hz)) == 0)
      progress(RunProgress{t, run.max_time_s, s_best - s0, s_end - s0});

    renderer.SetHeadlightPose(X_WV);
    renderer.SetRobotPose(X_WV);
    // Scan k of a lidar is taken at the first physics step at or after
    // k / rate, at the true pose then; the scans themselves are cast on the
    // robot's side with the next frame's work (the second core), in order.
    for (size_t l = 0; l < lidars.size(); ++l) {
      if (static_cast<double>(next_scan[l]) / lidars[l].spec().rate_hz > t + 1e-9) continue;
      ++next_scan[l];
      scan_queue.push_back({l, X_WV, t});
    }

    if (fisheye && step % steps_per_fisheye == 0) {
      // The fisheye pair (seed 001's stereo rig). Its tracker is not in the
      // loop yet: the views are rendered here, and their camera effects run
      // on the other core while the loop goes on (the exposure they set is
      // needed only by the pair's next frame, which waits for them).
      const auto t0 = Clock::now();
      if (fisheye_job.valid()) fisheye_job.wait();
      // Here only the cube faces; the remap to the lens runs with the effects.
      const std::vector<RenderedView> atlas =
          fisheye->RenderFaces(renderer, {X_WV * rig.Mount(true), X_WV * rig.Mount(false)}, rig.near_m, rig.far_m,
                               {fisheye_effects[0].exposure(), fisheye_effects[1].exposure()});
      const bool overlay = writing && run.overlay_every_s > 0 && t >= next_fisheye_overlay_t;
      if (t >= next_fisheye_overlay_t) next_fisheye_overlay_t += run.overlay_every_s > 0 ? run.overlay_every_s : 1e30;
      fisheye_job = std::async(std::launch::async, [&fisheye_effects, &fisheye, atlas, overlay, t, &out] {
        std::array<cv::Mat, 2> pictures;
        for (int side = 0; side < 2; ++side) {
          const cv::Mat raw = fisheye->Remap(atlas[static_cast<size_t>(side)]).bgr;
          const cv::Mat picture = fisheye_effects[static_cast<size_t>(side)].Apply(raw);
          pictures[static_cast<size_t>(side)] = picture;
          if (!overlay) continue;
          char name[64];
          std::snprintf(name, sizeof name, "fisheye_%s_%07.1fs.png", side == 0 ? "left" : "right", t);
          cv::imwrite((out / "overlays" / name).string(), picture);
        }
        return pictures;
      }).share();
      ++result.fisheye_frames;
      result.stages.fisheye_s += Seconds(t0, Clock::now());
    }

    // A frame's record: when its command takes effect, where the robot
    // truly is and how the trail lies, what its odometry and gyro say.
    auto stamp = [&](Pending& frame) {
      frame.apply_step = step + latency_steps;
      FrameRecord& f = frame.record;
      f.t_s = t;
      f.segment = segment;
      f.x_m = X_WV.translation().x();
      f.y_m = X_WV.translation().y();
      f.z_m = X_WV.translation().z();
      const Eigen::Vector3d fwd = X_WV.linear().col(0);
      f.yaw_rad = std::atan2(fwd.y(), fwd.x());
      f.s_m = here.s;
      f.lateral_m = here.lateral;
      f.heading_error_rad = WrapAngle(f.yaw_rad - here.heading);
      f.width_m = here.width;
      // The trail's state in the robot frame (seed 001's w, kappa, dx, theta).
      {
        const double a = std::max(0.0, here.s - 0.5), b = std::min(trail.length(), here.s + 0.5);
        f.trail_kappa_per_m = b > a ? WrapAngle(trail.HeadingAt(b) - trail.HeadingAt(a)) / (b - a) : 0.0;
        f.trail_dx_m = -here.lateral;
        f.trail_theta_rad = -f.heading_error_rad;
      }
      f.odom_x_m = odometry.pose().x;
      f.odom_y_m = odometry.pose().y;
      f.odom_yaw_rad = odometry.pose().yaw;
      f.gyro_yaw_rate_radps = gyro.Read(physics->YawRate());
    };

    if (!kinects.empty()) {
      const auto t0 = Clock::now();
      // The Kinects due now, their views drawn together.
      std::vector<size_t> due;
      std::vector<Kinect*> capturing;
      std::vector<const Kinect*> partners;
      for (size_t i = 0; i < kinects.size(); ++i) {
        if (step % steps_per_kinect[i] != 0) continue;
        due.push_back(i);
        capturing.push_back(&kinects[i]);
        partners.push_back(kinects.size() == 2 ? &kinects[1 - i] : nullptr);
      }
      const std::vector<KinectFrame> frames =
          due.empty() ? std::vector<KinectFrame>{} : Kinect::CaptureTogether(renderer, X_WV, capturing, partners);
      const bool any = !due.empty();
      if (kinect_mode && due.size() == kinects.size()) {
        // Seed 002's tracker's frame: every Kinect's picture and depth, the
        // depth in whole millimetres as the Kinect's driver delivers it
        // (libfreenect's FREENECT_DEPTH_MM), so a log holds it exactly.
        Pending frame;
        frame.record.exposure = kinects[0].exposure();
        for (const KinectFrame& k : frames) {
          cv::Mat mm, depth;
          k.depth.convertTo(mm, CV_16U, 1000.0);
          mm.convertTo(depth, CV_32F, 0.001);
          frame.kinect.push_back({k.bgr, depth});
        }
        stamp(frame);
        captured = std::move(frame);
        captured_pictures = {};
      }
      for (size_t n = 0; n < due.size(); ++n) {
        const size_t i = due[n];
        const KinectFrame& frame = frames[n];
        result.kinect_valid_sum += frame.valid_fraction;
        ++result.kinect_frames;
        if (writing && run.overlay_every_s > 0 && t >= next_kinect_overlay_t) {
          char name[96];
          std::snprintf(name, sizeof name, "%s_%07.1fs", kinects[i].spec().name.c_str(), t);
          cv::imwrite((out / "overlays" / (std::string(name) + "_rgb.png")).string(), frame.bgr);
          cv::Mat mm;
          frame.depth.convertTo(mm, CV_16U, 1000.0);
          cv::imwrite((out / "overlays" / (std::string(name) + "_depth_mm.png")).string(), mm);
        }
      }
      if (any) {
        if (t >= next_kinect_overlay_t) next_kinect_overlay_t += run.overlay_every_s > 0 ? run.overlay_every_s : 1e30;
        result.stages.kinect_s += Seconds(t0, Clock::now());
      }
    }

    if (!kinect_mode && (arc_mode ? step % steps_per_fisheye == 0 : step % steps_per_frame == 0)) {
      // Camera frame: render at the true pose now; the robot's software then
      // works on it while the simulation goes on, and its command takes
      // effect command_latency_s later (in simulated time, so the result
      // does not depend on how fast either side ran). The arc tracker's
      // frame is the left fisheye's picture of this step (rendered above;
      // its remap and effects are still running).
      const auto t0 = Clock::now();
      const Eigen::Isometry3d X_WC = X_WV * X_VC;
      Pending frame;
      frame.record.exposure = arc_mode ? fisheye_effects[0].exposure() : camera_effects.exposure();
      if (arc_mode) {
        // (no forward camera)
      } else if (scenario.camera.effects.motion_blur) {
        // Where the camera is when the shutter closes, from the vehicle's
        // velocity and yaw rate now.
        const double shutter = scenario.camera.effects.ShutterSeconds(frame.record.exposure);
        Eigen::Isometry3d X_WV1 = X_WV;
        X_WV1.translation() += physics->Velocity() * shutter;
        X_WV1.linear() = Eigen::AngleAxisd(physics->YawRate() * shutter, Eigen::Vector3d::UnitZ()) * X_WV.linear();
        const Eigen::Isometry3d X_C0_C1 = X_WC.inverse() * X_WV1 * X_VC;
        frame.view = perspective.Render(renderer, X_WC, frame.record.exposure, false, &X_C0_C1);
      } else {
        frame.view = perspective.Render(renderer, X_WC, frame.record.exposure);
      }
      if (!arc_mode) frame.view.bgr = camera_effects.Apply(frame.view.bgr);
      result.stages.render_s += Seconds(t0, Clock::now());
      stamp(frame);
      // The newest frame, until the tracker takes it (a frame it has not
      // taken when the next arrives is dropped, as on a robot whose
      // tracker runs slower than its camera).
      captured = std::move(frame);
      captured_pictures = arc_mode ? fisheye_job : std::shared_future<std::array<cv::Mat, 2>>{};
    }

    if (captured && step % steps_per_tracker == 0) {
      // The tracker's tick: it takes the newest frame.
      Pending frame = std::move(*captured);
      captured.reset();
      frame.apply_step = std::max(frame.apply_step, static_cast<long>(step));
      // One tracker, frames in order: the previous frame's work must be done.
      const auto w0 = Clock::now();
      if (!pending.empty()) pending.back().result.wait();
      result.stages.waiting_for_tracker_s += Seconds(w0, Clock::now());
      // The odometry's motion between the frames' captures, in the last
      // frame's vehicle frame (the arc tracker's prediction).
      const Pose2 now{frame.record.odom_x_m, frame.record.odom_y_m, frame.record.odom_yaw_rad};
      const double c = std::cos(last_odometry.yaw), sn = std::sin(last_odometry.yaw);
      const double ox = now.x - last_odometry.x, oy = now.y - last_odometry.y;
      const tracker::PlanarMotion motion{c * ox + sn * oy, -sn * ox + c * oy, WrapAngle(now.yaw - last_odometry.yaw)};
      last_odometry = now;
      frame.result = std::async(std::launch::async, [&tracker, &planner, &camera, &run_scans, &arc, &kinect_tracker,
                                                     &scenario, &lidars, motion, pictures = captured_pictures,
                                                     bgr = frame.view.bgr, kinect_frames = frame.kinect,
                                                     keep_maps = video || (writing && run.overlay_every_s > 0 &&
                                                                           frame.record.t_s >= next_overlay_t),
                                                     scans = std::move(scan_queue)] {
        RobotOutput output;
        std::vector<std::optional<LaserScan>> latest;
        // The latest scans feed only the arc trackers (seed 001's and 002's).
        output.lidar_wall_s = run_scans(scans, arc || kinect_tracker ? &latest : nullptr);
        output.scans = static_cast<long>(scans.size());
        if (arc || kinect_tracker) {
          // The robot's lidar processing (seed 000 III) on each lidar's
          // latest scan: the sagittal one's ground profile gives the
          // groundstrike distance, the horizontal ones' hits nearer than it
          // are obstacles (in the vehicle frame of their scans, at most one
          // scan period old).
          const tracker::GroundstrikeOptions strike_options;
          std::optional<tracker::GroundLine> ground;
          for (size_t l = 0; l < lidars.size(); ++l)
            if (latest[l] && std::abs(lidars[l].spec().roll_deg) > 45)
              ground = tracker::FitGroundProfile(Planar(*latest[l]), lidars[l].mount(), strike_options);
          std::vector<Eigen::Vector2d> obstacles;
          for (size_t l = 0; l < lidars.size(); ++l) {
            if (!latest[l] || std::abs(lidars[l].spec().roll_deg) > 45) continue;
            const Eigen::Isometry3d& X_VS = lidars[l].mount();
            const std::optional<double> strike =
                ground ? tracker::GroundstrikeDistance(*ground, X_VS.translation().z(), strike_options.min_slope)
                       : std::nullopt;
            for (const Eigen::Vector2d& o : tracker::SickObstacles(Planar(*latest[l]), X_VS, strike, strike_options.margin_m))
              obstacles.push_back(o);
          }
          if (arc) arc->SetObstacles(obstacles);
          if (!scenario.planner.avoid_lidar_obstacles) obstacles.clear();  // for the planner
          if (kinect_tracker) {
            const auto a = Clock::now();
            output.kinect = kinect_tracker->Update(kinect_frames, motion);
            output.arc = output.kinect.arc;
            if (keep_maps) output.kinect_maps = std::make_shared<const tracker::KinectMaps>(kinect_tracker->maps());
            output.command = tracker::PlanAlongArc(output.arc, scenario.planner,
                                                   scenario.kinect_tracker.confidence_threshold, obstacles);
            output.wall_s = Seconds(a, Clock::now());
            return output;
          }
          const std::array<cv::Mat, 2>& pair = pictures.get();
          output.picture = pair[0];
          output.picture_right = pair[1];
          const auto a = Clock::now();
          output.arc = arc->Update(pair[0], scenario.arc_tracker.structure_weight > 0 ? pair[1] : cv::Mat(), motion);
          output.command =
              tracker::PlanAlongArc(output.arc, scenario.planner, scenario.arc_tracker.confidence_threshold, obstacles);
          output.wall_s = Seconds(a, Clock::now());
          return output;
        }
        const auto a = Clock::now();
        output.estimate = tracker.Track(bgr);
        output.command = planner.Plan(output.estimate, camera);
        output.wall_s = Seconds(a, Clock::now());
        return output;
      });
      scan_queue.clear();
      pending.push_back(std::move(frame));
    }

    // Apply every command whose time has come (waiting for the tracker if it
    // is still working), and record its frame.
    while (!pending.empty() && pending.front().apply_step <= step) {
      Pending frame = std::move(pending.front());
      pending.pop_front();
      const auto w1 = Clock::now();
      const RobotOutput output = frame.result.get();
      result.stages.waiting_for_tracker_s += Seconds(w1, Clock::now());
      result.stages.tracker_s += output.wall_s;
      result.stages.lidar_s += output.lidar_wall_s;
      result.scans += output.scans;
      physics->SetCommand(output.command.v_mps, output.command.omega_radps);
      const tracker::TriangleEstimate& estimate = output.estimate;
      FrameRecord& f = frame.record;
      const RenderedView& view = frame.view;
      const tracker::TrailState truth{f.width_m, f.trail_kappa_per_m, f.trail_dx_m, f.trail_theta_rad};
      if (arc || kinect_tracker) {
        f.cue = output.arc.cue;
        f.likelihood = output.arc.likelihood;
        f.trail = output.arc.trail;
        f.arc = output.arc.state;
        // Seed 001's overlap: the estimate's region against the true
        // state's, over the same arc range, as the left lens sees them (or
        // as the Kinects see the ground: the map cells in their view).
        f.overlap = arc ? tracker::RegionOverlap(arc->ground(), output.arc.state, truth, scenario.arc_tracker.d_min,
                                                 scenario.arc_tracker.d_max)
                        : tracker::RegionOverlap(kinect_tracker->ground_cells(), output.arc.state, truth,
                                                 scenario.kinect_tracker.d_min, scenario.kinect_tracker.d_max);
        if (kinect_tracker) {
          result.kinect_structure_weight_sum += output.kinect.weights.structure;
          ++result.kinect_tracked_frames;
        }
      } else {
        f.triangle = estimate.triangle;
        f.cue = estimate.cue;
        f.likelihood = estimate.likelihood;
        f.trail = estimate.trail;
        f.overlap = tracker::TriangleOverlap(estimate.triangle, view.trail_mask);
      }
      f.v_mps = output.command.v_mps;
      f.omega_radps = output.command.omega_radps;
      overlaps.push_back(f.overlap);
      reported += f.trail ? 1 : 0;
      trace << TraceRow(f);
      result.frames.push_back(f);
      if (f.trail)
        lost_since = -1;
      else if (lost_since < 0)
        lost_since = f.t_s;

      if (log && kinect_tracker)
        log->AddKinect(f.t_s, frame.kinect, f.odom_x_m, f.odom_y_m, f.odom_yaw_rad, truth, f.segment);
      else if (log)
        log->Add(f.t_s, arc ? output.picture : view.bgr, arc ? output.picture_right : cv::Mat(),
                 arc ? cv::Mat() : view.trail_mask, f.odom_x_m, f.odom_y_m, f.odom_yaw_rad, truth, f.segment);
      const bool png_due = writing && run.overlay_every_s > 0 && f.t_s >= next_overlay_t;
      if (png_due || video) {
        char name[64], caption[160];
        std::snprintf(name, sizeof name, "frame_%07.1fs.png", f.t_s);
        std::snprintf(caption, sizeof caption, "t=%.1fs s=%.1fm %s L=%.2f overlap=%.2f", f.t_s, f.s_m,
                      std::string(tracker::CueName(f.cue)).c_str(), f.likelihood, f.overlap);
        cv::Mat overlay;
        if (arc) {
          overlay = DrawArcOverlay(output.picture, left_model, truth, output.arc, scenario.arc_tracker.d_min,
                                   scenario.arc_tracker.d_max, caption);
        } else if (kinect_tracker && output.kinect_maps) {
          std::vector<cv::Mat> pictures;
          for (const tracker::KinectImage& k : frame.kinect) pictures.push_back(k.bgr);
          overlay = DrawKinectOverlay(pictures, *kinect_tracker, *output.kinect_maps, truth, output.kinect, caption);
        } else if (!kinect_tracker) {
          overlay = DrawOverlay(view.bgr, view.trail_mask, estimate, caption);
        }
        if (video && !overlay.empty()) video->Add(overlay);
        if (png_due && !overlay.empty()) {
          cv::imwrite((out / "overlays" / name).string(), overlay);
          next_overlay_t += run.overlay_every_s;
        }
      }
    }
    const auto p0 = Clock::now();
    physics->Step();
    odometry.Update(physics->WheelAngles());
    result.stages.physics_s += Seconds(p0, Clock::now());
  }

  if (fisheye_job.valid()) fisheye_job.wait();
  // Work still in flight when the run ended: its scans belong to the log.
  drain_pending();
  result.stages.lidar_s += run_scans(scan_queue);
  result.scans += static_cast<long>(scan_queue.size());

  result.autonomous_distance_m = result.segments.front().distance_m();
  for (const Segment& seg : result.segments) {
    result.total_autonomous_distance_m += seg.distance_m();
    result.longest_segment_m = std::max(result.longest_segment_m, seg.distance_m());
  }
  result.interventions_per_km =
      1000.0 * result.interventions / std::max(1.0, result.total_autonomous_distance_m);
  result.odometry_drift_per_m = drift_distance_m > 0 ? drift_error_m / drift_distance_m : 0.0;
  result.median_overlap = Median(overlaps);
  result.trail_reported_fraction = overlaps.empty() ? 0 : static_cast<double>(reported) / static_cast<double>(overlaps.size());
  result.wall_time_s = Seconds(wall_start, Clock::now());
  result.real_time_factor = result.wall_time_s > 0 ? result.sim_time_s / result.wall_time_s : 0;
  result.expectations = CheckExpectations(scenario.expect, result);

  if (writing) {
    WriteAtomically(out / "trace.csv", trace.str());
    if (run.record_scans)
      for (size_t l = 0; l < lidars.size(); ++l) {
        const LidarSpec& spec = lidars[l].spec();
        std::ostringstream head;
        head << "# " << spec.name << ": " << spec.beams() << " beams from " << -0.5 * spec.fov_deg << " deg in steps of "
             << spec.step_deg << " deg; ranges in m, " << spec.max_range_m << " = no return, 0 = too near\nt_s";
        for (int i = 0; i < spec.beams(); ++i) head << ",r" << i;
        head << "\n";
        WriteAtomically(out / ("lidar_" + spec.name + ".csv"), head.str() + scan_logs[l].str());
      }
    if (log) log->Close();
    const std::string codec = video ? video->Close() : std::string();
    WriteRunReport(world, scenario, result, out.string(), codec);
    nlohmann::json j;
    j["scenario"] = scenario.name;
    j["seed"] = scenario.seed;
    j["world_hash"] = result.world_hash;
    j["autonomous_distance_m"] = result.autonomous_distance_m;
    j["failure_reason"] = result.failure_reason;
    if (!result.collision_with.empty()) {
      j["collision_with"] = result.collision_with;
      j["collision_at_m"] = {result.collision_at_m.x(), result.collision_at_m.y(), result.collision_at_m.z()};
      j["collision_speed_mps"] = result.collision_speed_mps;
    }
    j["mode"] = run.mode;
    j["total_autonomous_distance_m"] = result.total_autonomous_distance_m;
    j["longest_segment_m"] = result.longest_segment_m;
    j["interventions"] = result.interventions;
    j["interventions_per_km"] = result.interventions_per_km;
    nlohmann::json segments = nlohmann::json::array();
    for (const Segment& seg : result.segments) {
      nlohmann::json js = {{"start_s_m", seg.start_s_m}, {"end_s_m", seg.end_s_m}, {"distance_m", seg.distance_m()},
                           {"start_t_s", seg.start_t_s}, {"end_t_s", seg.end_t_s}, {"reason", seg.reason}};
      if (!seg.collision_with.empty()) js["collision_with"] = seg.collision_with;
      segments.push_back(js);
    }
    j["segments"] = segments;
    j["odometry_drift_per_m"] = result.odometry_drift_per_m;
    j["sim_time_s"] = result.sim_time_s;
    j["wall_time_s"] = result.wall_time_s;
    j["real_time_factor"] = result.real_time_factor;
    j["median_overlap"] = result.median_overlap;
    j["trail_reported_fraction"] = result.trail_reported_fraction;
    j["frames"] = result.frames.size();
    j["lidar_scans"] = result.scans;
    j["fisheye_frames"] = result.fisheye_frames;
    j["kinect_frames"] = result.kinect_frames;
    if (result.kinect_frames > 0)
      j["kinect_valid_depth_fraction"] = result.kinect_valid_sum / static_cast<double>(result.kinect_frames);
    if (result.kinect_tracked_frames > 0)
      j["kinect_structure_weight_mean"] =
          result.kinect_structure_weight_sum / static_cast<double>(result.kinect_tracked_frames);
    j["trail_length_m"] = trail.length();
    j["stage_wall_time_s"] = {{"world", result.stages.world_s},
                              {"render", result.stages.render_s},
                              {"tracker", result.stages.tracker_s},
                              {"physics", result.stages.physics_s},
                              {"lidar", result.stages.lidar_s},
                              {"fisheye", result.stages.fisheye_s},
                              {"kinect", result.stages.kinect_s},
                              {"waiting_for_tracker", result.stages.waiting_for_tracker_s}};
    j["renderer"] = renderer.GlVersion();
    j["scenario_files"] = scenario.files;
    j["passed"] = result.passed();
    nlohmann::json expectations = nlohmann::json::array();
    for (const ExpectationOutcome& e : result.expectations)
      expectations.push_back({{"metric", e.metric}, {"passed", e.passed}, {"message", e.message}});
    j["expectations"] = expectations;
    WriteAtomically(out / "report.json", j.dump(2) + "\n");
  }
  return result;
}

}  // namespace trail::sim
