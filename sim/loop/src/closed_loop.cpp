#include "trail/loop/closed_loop.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <future>
#include <malloc.h>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>

#include "calibration.hpp"
#include "images.hpp"
#include "names.hpp"
#include "tick.hpp"
#include "trail/common/files.hpp"
#include "trail/common/output.hpp"
#include "trail/common/random.hpp"
#include "trail/common/worker.hpp"
#include "trail/common/statistics.hpp"
#include "trail/common/text.hpp"
#include "trail/loop/log.hpp"
#include "trail/loop/robot_software_factory.hpp"
#include "trail/report/run_json.hpp"
#include "trail/report/run_report.hpp"

namespace trail::loop {
namespace fs = std::filesystem;
using robot::FrameSource;

namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

double WrapAngle(double a) { return std::remainder(a, 2 * std::numbers::pi); }

// Where the robot is relative to the trail, searched near the last arc length
// so that a trail folding back on itself is not mistaken for progress.
worlds::TrailPoint Locate(const worlds::Trail& trail, const Eigen::Vector2d& p, double s_hint) {
  return trail.Nearest(p, s_hint - 6.0, s_hint + 6.0);
}

tracker::PlanarScan Planar(const LaserScan& s) {
  return {s.angle_min_rad, s.angle_increment_rad, s.range_min_m, s.range_max_m, s.ranges};
}

// trace.csv: the bed's columns around the robot software's own.
std::string TraceHeader(const std::vector<std::string>& software) {
  std::string h = "t_s,x_m,y_m,z_m,yaw_rad,s_m,lateral_m,heading_error_rad,width_m,";
  for (const std::string& c : software) h += c + ",";
  return h + "cue,likelihood,trail,v_mps,omega_radps,overlap,odom_x_m,odom_y_m,odom_yaw_rad,gyro_yaw_rate_radps,"
             "exposure,trail_kappa_per_m,trail_dx_m,trail_theta_rad,segment\n";
}

std::string TraceRow(const FrameRecord& f) {
  using common::Exact;
  std::string row;
  for (double v : {f.t_s, f.x_m, f.y_m, f.z_m, f.yaw_rad, f.s_m, f.lateral_m, f.heading_error_rad, f.width_m})
    row += Exact(v) + ",";
  for (double v : f.software) row += Exact(v) + ",";
  row += f.cue + "," + Exact(f.likelihood) + "," + (f.trail ? "1" : "0") + ",";
  for (double v : {f.v_mps, f.omega_radps, f.overlap, f.odom_x_m, f.odom_y_m, f.odom_yaw_rad, f.gyro_yaw_rate_radps,
                   f.exposure, f.trail_kappa_per_m, f.trail_dx_m, f.trail_theta_rad})
    row += Exact(v) + ",";
  return row + std::to_string(f.segment) + "\n";
}

}  // namespace

struct ClosedLoop::Impl {
  Impl(const Scenario& s, const std::string& out_dir, std::unique_ptr<robot::RobotSoftware> given);

  RunResult Run(const std::function<void(const RunProgress&)>& progress);
  ClosedLoop::FrameTap tap;

  // --- the parts of a step, in their order ---
  // The failure of this step, if any (collisions noted in the result).
  FailureReason CheckFailure(double t, const Eigen::Isometry3d& X_WV);
  // Ends the segment; true when the robot is put back and the run goes on.
  bool EndSegment(FailureReason failure, double t, const Eigen::Isometry3d& X_WV);
  void QueueScans(double t, const Eigen::Isometry3d& X_WV);
  void RenderFisheye(long step, double t, const Eigen::Isometry3d& X_WV);
  void CaptureKinects(long step, double t, const Eigen::Isometry3d& X_WV, const worlds::TrailPoint& here);
  void CaptureCamera(long step, double t, const Eigen::Isometry3d& X_WV, const worlds::TrailPoint& here);
  void TickSoftware(long step);
  void ApplyDue(long step);
  void Finish();

  // A captured frame: when its command takes effect, what the robot truly
  // is and what its odometry and gyro say.
  struct Pending;
  void Stamp(Pending& frame, long step, double t, const Eigen::Isometry3d& X_WV, const worlds::TrailPoint& here);
  void DrainPending();

  const Scenario scenario;
  const RunSpec& run;
  const bool writing;
  const fs::path out;
  const Clock::time_point wall_start;
  RunResult result;

  // The world and the simulator side.
  const worlds::World world;
  const worlds::Trail& trail;
  const double s0;
  std::unique_ptr<Physics> physics;
  // The robot's own motion sensing, from the start pose; the gyro has its
  // own random stream.
  Odometry odometry;
  Gyro gyro;
  Renderer renderer;
  // Laser scanners, each with its own stream, over one shared ray scene.
  std::unique_ptr<RayScene> ray_scene;
  std::vector<Lidar> lidars;
  std::vector<long> next_scan;  // index of each lidar's next scan
  std::vector<std::ostringstream> scan_logs;
  struct ScanRequest {
    size_t lidar;
    Eigen::Isometry3d X_WV;
    double t_s;
  };
  std::vector<ScanRequest> scan_queue;
  // Casts the queued scans in order; returns the wall time they took and
  // (when `latest` is given) each lidar's last scan of the batch.
  double CastScans(const std::vector<ScanRequest>& requests, std::vector<std::optional<tracker::PlanarScan>>* latest);
  PerspectiveCamera perspective;
  // The camera's exposure, sensor and processing, with its own noise stream.
  CameraEffects camera_effects;
  const Eigen::Isometry3d X_VC;
  // The fisheye pair, when the scenario has it: each lens its own effects
  // and stream; the robot's own mesh is in their view.
  const FisheyeRigSpec& rig;
  std::unique_ptr<FisheyeCamera> fisheye;
  std::vector<CameraEffects> fisheye_effects;
  long steps_per_fisheye{0};
  // The pair's remaps and camera effects, on the other core: the lenses'
  // pictures.
  std::shared_future<std::array<cv::Mat, 2>> fisheye_job;
  double fisheye_exposure{0};
  // The Kinects, when listed: colour and measured depth, each its own streams.
  std::vector<Kinect> kinects;
  std::vector<long> steps_per_kinect;

  // The robot side: it knows its sensors from their calibration files only.
  RigCalibration calibration;
  std::vector<std::string> calibration_files;  // what the log copies
  std::unique_ptr<robot::RobotSoftware> software;
  FrameSource source{FrameSource::kForwardCamera};

  // What the run writes.
  // trace.csv, written row by row as the run goes (its folder is the run's
  // staging folder, removed whole if the run fails), so that a long run
  // does not hold it in memory.
  std::ofstream trace;
  std::unique_ptr<report::OverlayVideo> video;
  std::unique_ptr<LogWriter> log;
  double next_overlay_t{0}, next_fisheye_overlay_t{0}, next_kinect_overlay_t{0};

  // The state of the run.
  double s_now, s_best;
  double s_end;
  int segment{0};
  double segment_s, segment_t{0};
  double drift_error_m{0}, drift_distance_m{0};
  std::string last_collision_with;
  double progress_mark_s, progress_mark_t{0};
  double lost_since{-1};
  // The robot stands still with its software running until this time (the
  // segment's settle, run.settle_s).
  double settle_until{0};
  std::vector<double> overlaps;
  int reported{0};
  std::array<Eigen::Vector2d, 4> corners;
  long steps_per_frame{0}, steps_per_tracker{0}, latency_steps{0};

  // What the software returns for a frame, worked out on the other core.
  struct TickOutput {
    detail::TickResult tick;
    robot::Measurements measurements;  // with the scans and pictures it got
    double lidar_wall_s{0};
    long scans{0};
  };
  struct Pending {
    long apply_step{0};
    FrameRecord record;
    robot::Measurements measurements;
    robot::Truth truth;
    // The fisheye pair's pictures of this frame, still being made.
    std::shared_future<std::array<cv::Mat, 2>> pictures;
    std::future<TickOutput> result;
  };
  // Frames taken whose command has not yet taken effect, in order.
  std::deque<Pending> pending;
  // The newest frame the software has not taken yet.
  std::optional<Pending> captured;
  // The odometry at the last tick's frame (none after a start or restart).
  std::optional<robot::OdometryPose> last_odometry;
  // The second core's threads, one job at a time each: the software's
  // ticks, and the fisheye pair's remap. Last, so destroyed first: each
  // finishes its queued job while everything that job uses still exists.
  common::Worker tracker_worker, fisheye_worker;
};

ClosedLoop::Impl::Impl(const Scenario& s, const std::string& out_dir, std::unique_ptr<robot::RobotSoftware> given)
    : scenario((s.Validate(), s)),
      run(scenario.run),
      writing(!out_dir.empty()),
      out(out_dir),
      wall_start(Clock::now()),
      world(worlds::World::Generate(scenario.world)),
      trail(world.trail()),
      s0(run.start_s_m),
      physics(std::make_unique<Physics>(world, scenario.robot, trail.PointAt(s0), trail.HeadingAt(s0),
                                        run.physics_rate_hz)),
      odometry(scenario.robot, scenario.proprioception, Pose2{trail.PointAt(s0).x(), trail.PointAt(s0).y(), trail.HeadingAt(s0)}),
      gyro(scenario.proprioception, common::StreamSeed(scenario.seed, "gyro")),
      renderer(world, scenario.light),
      perspective(scenario.camera),
      camera_effects(scenario.camera.effects, common::StreamSeed(scenario.seed, "camera")),
      X_VC(specs::CameraMount(scenario.camera)),
      rig(scenario.fisheye) {
  if (writing) {
    fs::create_directories(out);
    if (run.overlay_every_s > 0) fs::create_directories(out / "overlays");
  }
  result.world_hash = world.Hash();
  // The lidars.
  next_scan.assign(scenario.lidars.size(), 0);
  scan_logs.resize(scenario.lidars.size());
  if (!scenario.lidars.empty()) ray_scene = std::make_unique<RayScene>(world);
  for (const LidarSpec& spec : scenario.lidars) {
    lidars.emplace_back(spec, common::StreamSeed(scenario.seed, "lidar/" + spec.name));
    // The robot tells its scanners apart by how they are mounted: a sweep
    // rolled upright profiles the ground ahead.
    calibration.lidars.push_back({spec.name, lidars.back().mount(), std::abs(spec.roll_deg) > 45});
  }
  // The fisheye pair, its calibrations written where the run writes.
  const bool arc = scenario.tracker_kind == TrackerKind::kArc;
  if (rig.enabled) {
    fisheye = std::make_unique<FisheyeCamera>(rig.lens, rig.cube_face_px);
    fisheye_effects.emplace_back(rig.effects, common::StreamSeed(scenario.seed, "camera/fisheye_left"));
    fisheye_effects.emplace_back(rig.effects, common::StreamSeed(scenario.seed, "camera/fisheye_right"));
    if (writing)
      for (const bool left : {true, false})
        detail::WriteFisheyeCalibration(rig, left, out / (left ? "fisheye_left.yaml" : "fisheye_right.yaml"));
    if (arc) {
      // The arc tracker knows the left lens from its calibration file only,
      // and the right one too when it weighs stereo structure.
      const fs::path left = writing ? out / "fisheye_left.yaml" : detail::ScratchFile("fisheye_left");
      calibration.fisheye_left = detail::FisheyeCalibration(rig, true, left, !writing, writing);
      if (scenario.arc_tracker.structure_weight > 0) {
        const fs::path right = writing ? out / "fisheye_right.yaml" : detail::ScratchFile("fisheye_right");
        calibration.fisheye_right = detail::FisheyeCalibration(rig, false, right, !writing, writing);
      }
      calibration_files = {(out / "fisheye_left.yaml").string(), (out / "fisheye_right.yaml").string()};
    }
    steps_per_fisheye = std::lround(run.physics_rate_hz / rig.rate_hz);
  }
  // The Kinects, each one's calibration in <name>.yaml.
  std::vector<std::string> kinect_files;
  for (const KinectSpec& spec : scenario.kinects) {
    kinects.emplace_back(spec, common::StreamSeed(scenario.seed, "kinect/" + spec.name));
    steps_per_kinect.push_back(std::lround(run.physics_rate_hz / spec.rate_hz));
    const fs::path file = writing ? out / (spec.name + ".yaml") : detail::ScratchFile(spec.name);
    calibration.kinects.push_back(detail::KinectCalibration(spec, file, writing));
    kinect_files.push_back(file.string());
  }
  if (scenario.tracker_kind == TrackerKind::kKinect) calibration_files = kinect_files;
  result.stages.world_s = Seconds(wall_start, Clock::now());
  // The forward camera's calibration, as camera.yaml gives it.
  calibration.camera = sensors::CalibrationOf(scenario.camera);
  if (writing) {
    calibration.camera->Save((out / "camera.yaml").string());
    calibration.camera = tracker::PinholeCamera::Load((out / "camera.yaml").string());
  }
  if (scenario.tracker_kind == TrackerKind::kTriangle) calibration_files = {(out / "camera.yaml").string()};
  software = given ? std::move(given) : MakeRobotSoftware(scenario, calibration);
  source = software->Frames();
  result.software_columns = software->TraceColumns();

  // The cameras have been running before the robot sets off: their exposure
  // and white balance settle on the start pose first.
  {
    constexpr int kSettleFrames = 20;
    const Eigen::Isometry3d X_WV0 = physics->VehiclePose();
    renderer.SetHeadlightPose(X_WV0);
    // Every camera sees the robot where its view reaches it, and its shadow.
    renderer.SetRobotPose(X_WV0);
    for (int n = 0; source == FrameSource::kForwardCamera && n < kSettleFrames; ++n)
      camera_effects.Apply(perspective.Render(renderer, X_WV0 * X_VC, camera_effects.exposure()).bgr);
    for (int n = 0; fisheye && n < kSettleFrames; ++n)
      for (int side = 0; side < 2; ++side) {
        CameraEffects& fx = fisheye_effects[static_cast<size_t>(side)];
        fx.Apply(fisheye->Render(renderer, X_WV0 * rig.Mount(side == 0), rig.near_m, rig.far_m, fx.exposure()).bgr);
      }
    for (int n = 0; n < kSettleFrames; ++n)
      for (size_t i = 0; i < kinects.size(); ++i)
        kinects[i].Capture(renderer, X_WV0, kinects.size() == 2 ? &kinects[1 - i] : nullptr);
  }

  if (writing) {
    trace.open(out / "trace.csv", std::ios::binary);
    if (!trace) throw std::runtime_error((out / "trace.csv").string() + ": cannot write");
    trace << TraceHeader(result.software_columns);
  }
  steps_per_frame = std::lround(run.physics_rate_hz / scenario.camera.rate_hz);
  steps_per_tracker = std::lround(run.physics_rate_hz / scenario.tracker_rate_hz);
  latency_steps = std::lround(run.command_latency_s * run.physics_rate_hz);
  s_end = run.distance_m > 0 ? s0 + run.distance_m : trail.length() - run.end_margin_m;
  s_now = s_best = segment_s = progress_mark_s = s0;
  settle_until = run.settle_s;
  const Eigen::Vector2d half = 0.5 * scenario.robot.footprint_m;
  corners = {Eigen::Vector2d(half.x(), half.y()), Eigen::Vector2d(half.x(), -half.y()),
             Eigen::Vector2d(-half.x(), half.y()), Eigen::Vector2d(-half.x(), -half.y())};
  if (writing && run.record)
    log = std::make_unique<LogWriter>((out / "log").string(), scenario.tracker_kind, calibration_files,
                                      calibration.lidars);
  if (writing && run.video)
    video = std::make_unique<report::OverlayVideo>(
        (out / "video.mp4").string(), source == FrameSource::kFisheyePair ? rig.rate_hz
                                      : source == FrameSource::kKinects   ? scenario.kinects[0].rate_hz
                                                                          : scenario.camera.rate_hz);
}

double ClosedLoop::Impl::CastScans(const std::vector<ScanRequest>& requests,
                                   std::vector<std::optional<tracker::PlanarScan>>* latest) {
  const auto a = Clock::now();
  if (latest) latest->assign(lidars.size(), std::nullopt);
  for (const ScanRequest& q : requests) {
    const LaserScan scan = lidars[q.lidar].Scan(*ray_scene, q.X_WV, q.t_s);
    if (latest) (*latest)[q.lidar] = Planar(scan);
    if (!writing || !run.record_scans) continue;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", q.t_s);
    std::ostringstream& scan_log = scan_logs[q.lidar];
    scan_log << buf;
    for (float r : scan.ranges) {
      std::snprintf(buf, sizeof buf, ",%.4f", static_cast<double>(r));
      scan_log << buf;
    }
    scan_log << "\n";
  }
  return Seconds(a, Clock::now());
}

void ClosedLoop::Impl::DrainPending() {
  // The software's work in flight when the robot is put back: its commands
  // never take effect, but it saw those frames (the log keeps them).
  for (Pending& frame : pending) {
    const TickOutput output = frame.result.get();
    result.stages.lidar_s += output.lidar_wall_s;
    result.scans += output.scans;
    if (log) log->Add(output.measurements, frame.truth, frame.record.segment, false);
  }
  pending.clear();
}

FailureReason ClosedLoop::Impl::CheckFailure(double t, const Eigen::Isometry3d& X_WV) {
  // Tipped over, a footprint corner off the trail, the body against a solid,
  // the end of the route, no progress, the software lost, out of time.
  const Eigen::Vector3d up = X_WV.linear().col(2);
  if (std::acos(std::clamp(up.z(), -1.0, 1.0)) > run.tip_over_deg * std::numbers::pi / 180.0)
    return FailureReason::kTippedOver;
  for (const Eigen::Vector2d& c : corners) {
    const Eigen::Vector2d pc = (X_WV * Eigen::Vector3d(c.x(), c.y(), 0)).head<2>();
    const worlds::TrailPoint tp = Locate(trail, pc, s_now);
    if (std::abs(tp.lateral) - 0.5 * tp.width > run.off_trail_margin_m) return FailureReason::kOffTrail;
  }
  if (const auto hit = physics->ChassisContact()) {
    const worlds::Solid& solid = world.solids()[*hit];
    const auto& names = world.asset_names();
    const std::string with = solid.instance >= 0 ? names[world.instances()[solid.instance].asset] : "solid";
    if (result.collision_with.empty()) {  // the first collision of the run
      result.collision_at_m = X_WV.translation();
      result.collision_speed_mps = physics->Velocity().norm();
      result.collision_with = with;
    }
    last_collision_with = with;
    return FailureReason::kCollision;
  }
  if (s_now >= s_end) return FailureReason::kEndOfTrail;
  if (t < settle_until) {
    // Standing while its software finds the trail: nothing to fail yet.
    progress_mark_t = t;
    lost_since = -1;
    return FailureReason::kNone;
  }
  if (s_best - progress_mark_s >= run.no_progress_distance_m) {
    progress_mark_s = s_best;
    progress_mark_t = t;
  }
  if (t - progress_mark_t > run.no_progress_time_s) return FailureReason::kNoProgress;
  if (lost_since >= 0 && t - lost_since > run.lost_time_s) return FailureReason::kTrackerLost;
  if (t >= run.max_time_s) return FailureReason::kTimeLimit;
  return FailureReason::kNone;
}

bool ClosedLoop::Impl::EndSegment(FailureReason failure, double t, const Eigen::Isometry3d& X_WV) {
  const Eigen::Vector2d err = X_WV.translation().head<2>() - Eigen::Vector2d(odometry.pose().x, odometry.pose().y);
  if (odometry.distance_m() > 1.0) {
    drift_error_m += err.norm();
    drift_distance_m += odometry.distance_m();
  }
  result.segments.push_back(
      {segment_s, s_best, segment_t, t, failure, failure == FailureReason::kCollision ? last_collision_with : std::string()});
  const double s_restart = s_best + run.restart_advance_m;
  const bool restartable = run.mode != specs::RunMode::kUntilFailure && failure != FailureReason::kEndOfTrail &&
                           failure != FailureReason::kTimeLimit;
  if (restartable && result.interventions >= run.max_interventions) failure = FailureReason::kInterventionLimit;
  else if (restartable && s_restart >= s_end) failure = FailureReason::kEndOfTrail;
  if (!restartable || failure != result.segments.back().reason) {
    result.failure_reason = failure;
    result.sim_time_s = t;
    return false;
  }
  // A person puts the robot back on the centreline, past where it got to,
  // facing along the trail; the software starts afresh there.
  DrainPending();
  const Eigen::Vector2d p = trail.PointAt(s_restart);
  const double heading = trail.HeadingAt(s_restart);
  // The old world of physics goes before the new one is built: each holds
  // the whole terrain (hundreds of MB for a 10 km trail), and two at once
  // would raise the run's memory at every restart.
  physics.reset();
  physics = std::make_unique<Physics>(world, scenario.robot, p, heading, run.physics_rate_hz);
  odometry = Odometry(scenario.robot, scenario.proprioception, Pose2{p.x(), p.y(), heading});
  last_odometry.reset();
  captured.reset();
  software->Reset();
  ++result.interventions;
  ++segment;
#if defined(__GLIBC__)
  // The renderer raises glibc's trim threshold (llvmpipe's frame buffers),
  // so what the old segment freed stays with the process; without giving
  // it back here a 3 km soak's memory crept up 10 % while its live heap did
  // not (heaptrack). Between segments is the one moment it costs nothing.
  malloc_trim(0);
#endif
  s_now = s_best = progress_mark_s = segment_s = s_restart;
  progress_mark_t = segment_t = t;
  lost_since = -1;
  settle_until = t + run.settle_s;
  return true;
}

void ClosedLoop::Impl::QueueScans(double t, const Eigen::Isometry3d& X_WV) {
  // Scan k of a lidar is taken at the first physics step at or after
  // k / rate, at the true pose then; the scans themselves are cast on the
  // robot's side with the next frame's work (the second core), in order.
  for (size_t l = 0; l < lidars.size(); ++l) {
    if (static_cast<double>(next_scan[l]) / lidars[l].spec().rate_hz > t + 1e-9) continue;
    ++next_scan[l];
    scan_queue.push_back({l, X_WV, t});
  }
}

void ClosedLoop::Impl::RenderFisheye(long step, double t, const Eigen::Isometry3d& X_WV) {
  if (!fisheye || step % steps_per_fisheye != 0) return;
  // The cube faces are drawn here; the remap to the lenses and their camera
  // effects run on the other core while the loop goes on (the exposure they
  // set is needed only by the pair's next frame, which waits for them).
  const auto t0 = Clock::now();
  if (fisheye_job.valid()) fisheye_job.wait();
  // The exposure the pair's frame is taken at (its effects, on the other
  // core, set the next).
  fisheye_exposure = fisheye_effects[0].exposure();
  const std::vector<RenderedView> atlas =
      fisheye->RenderFaces(renderer, {X_WV * rig.Mount(true), X_WV * rig.Mount(false)}, rig.near_m, rig.far_m,
                           {fisheye_effects[0].exposure(), fisheye_effects[1].exposure()});
  const bool overlay = writing && run.overlay_every_s > 0 && t >= next_fisheye_overlay_t;
  if (t >= next_fisheye_overlay_t) next_fisheye_overlay_t += run.overlay_every_s > 0 ? run.overlay_every_s : 1e30;
  fisheye_job = fisheye_worker.Submit([this, atlas, overlay, t] {
                  std::array<cv::Mat, 2> pictures;
                  for (int side = 0; side < 2; ++side) {
                    const cv::Mat raw = fisheye->Remap(atlas[static_cast<size_t>(side)]).bgr;
                    const cv::Mat picture = fisheye_effects[static_cast<size_t>(side)].Apply(raw);
                    pictures[static_cast<size_t>(side)] = picture;
                    if (!overlay) continue;
                    char name[64];
                    std::snprintf(name, sizeof name, "fisheye_%s_%07.1fs.png", side == 0 ? "left" : "right", t);
                    WriteImage(out / "overlays" / name, picture);
                  }
                  return pictures;
                }).share();
  ++result.fisheye_frames;
  result.stages.fisheye_s += Seconds(t0, Clock::now());
}

void ClosedLoop::Impl::Stamp(Pending& frame, long step, double t, const Eigen::Isometry3d& X_WV,
                             const worlds::TrailPoint& here) {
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
  const worlds::Trail::LocalState truth = trail.StateSeenFrom(here, f.yaw_rad);
  f.trail_kappa_per_m = truth.kappa_per_m;
  f.trail_dx_m = truth.dx_m;
  f.trail_theta_rad = truth.theta_rad;
  f.odom_x_m = odometry.pose().x;
  f.odom_y_m = odometry.pose().y;
  f.odom_yaw_rad = odometry.pose().yaw;
  f.gyro_yaw_rate_radps = gyro.Read(physics->YawRate());
  frame.measurements.t_s = t;
  frame.measurements.odometry = {f.odom_x_m, f.odom_y_m, f.odom_yaw_rad};
  frame.truth.state = {f.width_m, f.trail_kappa_per_m, f.trail_dx_m, f.trail_theta_rad};
}

void ClosedLoop::Impl::CaptureKinects(long step, double t, const Eigen::Isometry3d& X_WV,
                                      const worlds::TrailPoint& here) {
  if (kinects.empty()) return;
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
  if (due.empty()) return;
  const std::vector<KinectFrame> frames = Kinect::CaptureTogether(renderer, X_WV, capturing, partners);
  if (source == FrameSource::kKinects && due.size() == kinects.size()) {
    // The software's frame: every Kinect's picture and depth, the depth in
    // whole millimetres as the Kinect's driver delivers it (libfreenect's
    // FREENECT_DEPTH_MM), so a log holds it exactly.
    Pending frame;
    frame.record.exposure = kinects[0].exposure();
    for (const KinectFrame& k : frames) {
      cv::Mat mm, depth;
      k.depth.convertTo(mm, CV_16U, 1000.0);
      mm.convertTo(depth, CV_32F, 0.001);
      frame.measurements.kinects.push_back({k.bgr, depth});
    }
    Stamp(frame, step, t, X_WV, here);
    captured = std::move(frame);
  }
  for (size_t n = 0; n < due.size(); ++n) {
    const size_t i = due[n];
    const KinectFrame& frame = frames[n];
    result.kinect_valid_sum += frame.valid_fraction;
    ++result.kinect_frames;
    if (writing && run.overlay_every_s > 0 && t >= next_kinect_overlay_t) {
      char name[96];
      std::snprintf(name, sizeof name, "%s_%07.1fs", kinects[i].spec().name.c_str(), t);
      WriteImage(out / "overlays" / (std::string(name) + "_rgb.png"), frame.bgr);
      cv::Mat mm;
      frame.depth.convertTo(mm, CV_16U, 1000.0);
      WriteImage(out / "overlays" / (std::string(name) + "_depth_mm.png"), mm);
    }
  }
  if (t >= next_kinect_overlay_t) next_kinect_overlay_t += run.overlay_every_s > 0 ? run.overlay_every_s : 1e30;
  result.stages.kinect_s += Seconds(t0, Clock::now());
}

void ClosedLoop::Impl::CaptureCamera(long step, double t, const Eigen::Isometry3d& X_WV,
                                     const worlds::TrailPoint& here) {
  // A frame of the forward camera (or of the fisheye pair, rendered above,
  // its remap and effects still running): taken at the true pose now; the
  // robot's software then works on it while the simulation goes on, and
  // its command takes effect command_latency_s later (in simulated time, so
  // the result does not depend on how fast either side ran).
  const bool pair = source == FrameSource::kFisheyePair;
  if (source == FrameSource::kKinects || step % (pair ? steps_per_fisheye : steps_per_frame) != 0) return;
  const auto t0 = Clock::now();
  Pending frame;
  frame.record.exposure = pair ? fisheye_exposure : camera_effects.exposure();
  if (!pair) {
    const Eigen::Isometry3d X_WC = X_WV * X_VC;
    RenderedView view;
    if (scenario.camera.effects.motion_blur) {
      // Where the camera is when the shutter closes, from the vehicle's
      // velocity and yaw rate now.
      const double shutter = scenario.camera.effects.ShutterSeconds(frame.record.exposure);
      Eigen::Isometry3d X_WV1 = X_WV;
      X_WV1.translation() += physics->Velocity() * shutter;
      X_WV1.linear() = Eigen::AngleAxisd(physics->YawRate() * shutter, Eigen::Vector3d::UnitZ()) * X_WV.linear();
      const Eigen::Isometry3d X_C0_C1 = X_WC.inverse() * X_WV1 * X_VC;
      view = perspective.Render(renderer, X_WC, frame.record.exposure, false, &X_C0_C1);
    } else {
      view = perspective.Render(renderer, X_WC, frame.record.exposure);
    }
    frame.measurements.camera = camera_effects.Apply(view.bgr);
    frame.truth.camera_mask = view.trail_mask;
  }
  result.stages.render_s += Seconds(t0, Clock::now());
  Stamp(frame, step, t, X_WV, here);
  // The newest frame, until the software takes it (a frame it has not taken
  // when the next arrives is dropped, as on a robot whose tracker runs
  // slower than its camera).
  if (pair) frame.pictures = fisheye_job;
  captured = std::move(frame);
}

void ClosedLoop::Impl::TickSoftware(long step) {
  if (!captured || step % steps_per_tracker != 0) return;
  // The software's tick: it takes the newest frame.
  Pending frame = std::move(*captured);
  captured.reset();
  frame.apply_step = std::max(frame.apply_step, step);
  // One software, frames in order: the previous frame's work must be done.
  const auto w0 = Clock::now();
  if (!pending.empty()) pending.back().result.wait();
  result.stages.waiting_for_tracker_s += Seconds(w0, Clock::now());
  // The odometry's motion between the ticks' frames.
  robot::Measurements& m = frame.measurements;
  if (last_odometry) m.motion = robot::MotionBetween(*last_odometry, m.odometry);
  last_odometry = m.odometry;
  const bool overlay = video || (writing && run.overlay_every_s > 0 && frame.record.t_s >= next_overlay_t);
  frame.result = tracker_worker.Submit([this, m, truth = frame.truth, pictures = frame.pictures, overlay,
                                        record = frame.record, scans = std::move(scan_queue)]() mutable {
    const double s = record.s_m;
    TickOutput output;
    // The lidars' scans since the last tick, each lidar's newest for the
    // software.
    output.lidar_wall_s = CastScans(scans, &m.scans);
    output.scans = static_cast<long>(scans.size());
    if (pictures.valid()) {
      const std::array<cv::Mat, 2>& pair = pictures.get();
      m.fisheye_left = pair[0];
      m.fisheye_right = pair[1];
    }
    if (tap) tap(record, truth);
    output.tick = detail::Tick(*software, m, truth, overlay, s);
    output.measurements = std::move(m);
    return output;
  });
  scan_queue.clear();
  pending.push_back(std::move(frame));
}

void ClosedLoop::Impl::ApplyDue(long step) {
  // Every command whose time has come (waiting for the software if it is
  // still working), and its frame recorded.
  while (!pending.empty() && pending.front().apply_step <= step) {
    Pending frame = std::move(pending.front());
    pending.pop_front();
    const auto w1 = Clock::now();
    const TickOutput output = frame.result.get();
    result.stages.waiting_for_tracker_s += Seconds(w1, Clock::now());
    result.stages.tracker_s += output.tick.wall_s;
    result.stages.lidar_s += output.lidar_wall_s;
    result.scans += output.scans;
    const robot::SoftwareOutput& o = output.tick.output;
    // Held while the robot settles (the command still goes in the trace).
    if (static_cast<double>(step) / run.physics_rate_hz < settle_until)
      physics->SetCommand(0.0, 0.0);
    else
      physics->SetCommand(o.command.v_mps, o.command.omega_radps);
    FrameRecord& f = frame.record;
    f.cue = o.cue;
    f.likelihood = o.likelihood;
    f.trail = o.trail;
    if (o.state) f.estimate = report::TrailStateValues{o.state->w, o.state->kappa, o.state->dx, o.state->theta};
    f.software = o.trace;
    f.overlap = output.tick.overlap;
    f.v_mps = o.command.v_mps;
    f.omega_radps = o.command.omega_radps;
    overlaps.push_back(f.overlap);
    reported += f.trail ? 1 : 0;
    if (writing) trace << TraceRow(f);
    result.frames.push_back(f);
    if (f.trail || f.t_s < settle_until)
      lost_since = -1;
    else if (lost_since < 0)
      lost_since = f.t_s;
    if (log) log->Add(output.measurements, frame.truth, f.segment);
    const cv::Mat& overlay = output.tick.overlay;
    if (video && !overlay.empty()) video->Add(overlay);
    if (writing && run.overlay_every_s > 0 && f.t_s >= next_overlay_t && !overlay.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "frame_%07.1fs.png", f.t_s);
      WriteImage(out / "overlays" / name, overlay);
      next_overlay_t += run.overlay_every_s;
    }
  }
}

RunResult ClosedLoop::Impl::Run(const std::function<void(const RunProgress&)>& progress) {
  for (long step = 0;; ++step) {
    common::ThrowIfInterrupted();
    const double t = static_cast<double>(step) / run.physics_rate_hz;
    const Eigen::Isometry3d X_WV = physics->VehiclePose();
    const worlds::TrailPoint here = Locate(trail, X_WV.translation().head<2>(), s_now);
    s_now = here.s;
    s_best = std::max(s_best, s_now);
    // Failures are checked on every physics step, on the true pose.
    if (const FailureReason failure = CheckFailure(t, X_WV); failure != FailureReason::kNone) {
      if (EndSegment(failure, t, X_WV)) continue;
      break;
    }
    if (progress && step % std::lround(run.physics_rate_hz) == 0)
      progress(RunProgress{t, run.max_time_s, s_best - s0, s_end - s0});
    renderer.SetHeadlightPose(X_WV);
    renderer.SetRobotPose(X_WV);
    QueueScans(t, X_WV);
    RenderFisheye(step, t, X_WV);
    CaptureKinects(step, t, X_WV, here);
    CaptureCamera(step, t, X_WV, here);
    TickSoftware(step);
    ApplyDue(step);
    const auto p0 = Clock::now();
    physics->Step();
    odometry.Update(physics->WheelAngles());
    result.stages.physics_s += Seconds(p0, Clock::now());
  }
  Finish();
  return result;
}

void ClosedLoop::Impl::Finish() {
  if (fisheye_job.valid()) fisheye_job.wait();
  // Work still in flight when the run ended: its scans belong to the log.
  DrainPending();
  result.stages.lidar_s += CastScans(scan_queue, nullptr);
  result.scans += static_cast<long>(scan_queue.size());

  result.autonomous_distance_m = result.segments.front().distance_m();
  for (const Segment& seg : result.segments) {
    result.total_autonomous_distance_m += seg.distance_m();
    result.longest_segment_m = std::max(result.longest_segment_m, seg.distance_m());
  }
  result.interventions_per_km = 1000.0 * result.interventions / std::max(1.0, result.total_autonomous_distance_m);
  result.odometry_drift_per_m = drift_distance_m > 0 ? drift_error_m / drift_distance_m : 0.0;
  result.median_overlap = common::Median(overlaps);
  result.trail_reported_fraction =
      overlaps.empty() ? 0 : static_cast<double>(reported) / static_cast<double>(overlaps.size());
  result.wall_time_s = Seconds(wall_start, Clock::now());
  result.real_time_factor = result.wall_time_s > 0 ? result.sim_time_s / result.wall_time_s : 0;
  result.expectations = report::CheckExpectations(scenario.expect, result);
  if (!writing) return;

  trace.close();
  if (!trace) throw std::runtime_error((out / "trace.csv").string() + ": cannot write (is the disk full?)");
  if (run.record_scans)
    for (size_t l = 0; l < lidars.size(); ++l) {
      const LidarSpec& spec = lidars[l].spec();
      std::ostringstream head;
      head << "# " << spec.name << ": " << spec.beams() << " beams from " << -0.5 * spec.fov_deg << " deg in steps of "
           << spec.step_deg << " deg; ranges in m, " << spec.max_range_m << " = no return, 0 = too near\nt_s";
      for (int i = 0; i < spec.beams(); ++i) head << ",r" << i;
      head << "\n";
      common::WriteFileAtomically(out / ("lidar_" + spec.name + ".csv"), head.str() + scan_logs[l].str());
    }
  if (log) log->Close();
  const std::string codec = video ? video->Close() : std::string();
  // The map shades by the trail field the renderer holds, when it is the
  // map's (not computed again: a 10 km world's is hundreds of MB).
  const report::MapFields fields{renderer.trail_field(), renderer.arc_length()};
  report::WriteRunReport(world, scenario, result, out.string(), codec,
                         renderer.trail_field_radius_m() == report::kMapFieldRadius ? &fields : nullptr);
  common::WriteFileAtomically(out / "report.json",
                              report::RunJson(result, scenario, {renderer.GlVersion(), trail.length()}));
}

ClosedLoop::ClosedLoop(const specs::Scenario& scenario, const std::string& out_dir,
                       std::unique_ptr<robot::RobotSoftware> software)
    : impl_(std::make_unique<Impl>(scenario, out_dir, std::move(software))) {}

ClosedLoop::~ClosedLoop() = default;

RunResult ClosedLoop::Run(const std::function<void(const RunProgress&)>& progress) { return impl_->Run(progress); }

void ClosedLoop::SetFrameTap(FrameTap tap) { impl_->tap = std::move(tap); }

RunResult RunScenario(const specs::Scenario& scenario, const std::string& out_dir,
                      const std::function<void(const RunProgress&)>& progress) {
  return ClosedLoop(scenario, out_dir).Run(progress);
}

}  // namespace trail::loop
