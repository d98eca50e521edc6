#include "trail/loop/replay.hpp"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "tick.hpp"
#include "trail/common/files.hpp"
#include "trail/common/json_text.hpp"
#include "trail/common/output.hpp"
#include "trail/common/statistics.hpp"
#include "trail/common/text.hpp"
#include "trail/common/validation.hpp"
#include "trail/loop/log.hpp"
#include "trail/loop/robot_software_factory.hpp"

namespace trail::loop {
namespace fs = std::filesystem;
using common::Exact;

specs::TrackerKind LogTracker(const std::string& log_dir) { return LogReader(log_dir).tracker(); }

ReplayResult ReplayLog(const std::string& log_dir, const specs::Scenario& scenario, const std::string& out_dir) {
  const LogReader log(log_dir);
  const std::string manifest = log.CalibrationPath("log.yaml");
  if (log.tracker() != scenario.tracker_kind)
    throw common::InputError(manifest + ": the log is for the " + std::string(specs::Name(log.tracker())) +
                             " tracker, the scenario's tracker.kind is " +
                             std::string(specs::Name(scenario.tracker_kind)));
  // The robot software, calibrated from the log's own files.
  RigCalibration calibration;
  calibration.lidars = log.lidars();
  switch (log.tracker()) {
    case specs::TrackerKind::kTriangle:
      calibration.camera = tracker::PinholeCamera::Load(log.CalibrationPath("camera.yaml"));
      break;
    case specs::TrackerKind::kArc:
      calibration.fisheye_left = tracker::FisheyeModel::Load(log.CalibrationPath("fisheye_left.yaml"));
      if (scenario.arc_tracker.structure_weight > 0)
        calibration.fisheye_right = tracker::FisheyeModel::Load(log.CalibrationPath("fisheye_right.yaml"));
      break;
    case specs::TrackerKind::kKinect:
      for (const std::string& c : log.cameras())
        calibration.kinects.push_back(tracker::PinholeCamera::Load(log.CalibrationPath(c + ".yaml")));
      break;
  }
  const std::unique_ptr<robot::RobotSoftware> software = MakeRobotSoftware(scenario, calibration);
  const std::vector<std::string> columns = software->TraceColumns();

  std::ostringstream csv;
  csv << "t_s,";
  for (const std::string& c : columns) csv << c << ",";
  csv << "cue,likelihood,trail,v_mps,omega_radps,overlap,applied\n";
  ReplayResult result;
  std::vector<double> overlaps, dx_err, theta_err, w_err;
  double wall = 0;
  int segment = 0;
  for (size_t i = 0; i < log.size(); ++i) {
    common::ThrowIfInterrupted();
    const LogFrame frame = log.Frame(i);
    // A new segment (the robot was put back): the software starts afresh.
    if (i > 0 && frame.segment != segment) software->Reset();
    segment = frame.segment;
    if (log.tracker() == specs::TrackerKind::kArc && scenario.arc_tracker.structure_weight > 0 &&
        frame.measurements.fisheye_right.empty())
      throw common::InputError(log.CalibrationPath("frames.csv") + ": frame " + std::to_string(i) +
                               ": the structure cue needs the right image (column image_right)");
    // Each picture is the size its calibration says: a tracker would
    // otherwise project with the wrong intrinsics and score silently.
    auto require_size = [&](const cv::Mat& image, int width, int height, const std::string& what) {
      if (!image.empty() && (image.cols != width || image.rows != height))
        throw common::InputError(log.CalibrationPath("frames.csv") + ": frame " + std::to_string(i) + ": the " + what +
                                 " is " + std::to_string(image.cols) + " x " + std::to_string(image.rows) +
                                 ", its calibration says " + std::to_string(width) + " x " + std::to_string(height));
    };
    const robot::Measurements& seen = frame.measurements;
    if (calibration.camera) require_size(seen.camera, calibration.camera->width, calibration.camera->height, "camera image");
    if (calibration.fisheye_left)
      require_size(seen.fisheye_left, calibration.fisheye_left->width, calibration.fisheye_left->height, "left fisheye image");
    if (calibration.fisheye_right)
      require_size(seen.fisheye_right, calibration.fisheye_right->width, calibration.fisheye_right->height,
                   "right fisheye image");
    for (size_t k = 0; k < seen.kinects.size() && k < calibration.kinects.size(); ++k) {
      require_size(seen.kinects[k].bgr, calibration.kinects[k].width, calibration.kinects[k].height,
                   "Kinect " + log.cameras()[k] + "'s colour image");
      require_size(seen.kinects[k].depth, calibration.kinects[k].width, calibration.kinects[k].height,
                   "Kinect " + log.cameras()[k] + "'s depth image");
    }
    const robot::Truth truth = frame.truth.value_or(robot::Truth{});
    const detail::TickResult tick = detail::Tick(*software, frame.measurements, truth, false);
    wall += tick.wall_s;
    const robot::SoftwareOutput& o = tick.output;
    // Scored where the log has the truth the software's measure needs.
    const bool scored = frame.truth && (log.tracker() != specs::TrackerKind::kTriangle || !truth.camera_mask.empty());
    const double overlap = scored ? tick.overlap : -1;
    if (frame.applied) {
      if (scored) overlaps.push_back(overlap);
      if (scored && o.state) {
        dx_err.push_back(std::abs(o.state->dx - truth.state.dx));
        theta_err.push_back(std::abs(std::remainder(o.state->theta - truth.state.theta, 2 * std::numbers::pi)) * 180.0 /
                            std::numbers::pi);
        w_err.push_back(std::abs(o.state->w - truth.state.w));
      }
      result.reported += o.trail ? 1 : 0;
      ++result.frames;
    }
    csv << Exact(frame.measurements.t_s) << ",";
    for (double v : o.trace) csv << Exact(v) << ",";
    csv << o.cue << "," << Exact(o.likelihood) << "," << (o.trail ? 1 : 0) << "," << Exact(o.command.v_mps) << ","
        << Exact(o.command.omega_radps) << "," << Exact(overlap) << "," << (frame.applied ? 1 : 0) << "\n";
  }
  result.median_overlap = common::Median(overlaps, -1);
  result.median_dx_error_m = common::Median(dx_err, -1);
  result.median_theta_error_deg = common::Median(theta_err, -1);
  result.median_w_error_m = common::Median(w_err, -1);
  result.tracker_s_per_frame = log.size() > 0 ? wall / static_cast<double>(log.size()) : 0;
  const fs::path out(out_dir);
  common::WriteFileAtomically(out / "replay.csv", csv.str());
  const nlohmann::json j = {{"log", log_dir},
                            {"tracker", std::string(specs::Name(log.tracker()))},
                            {"frames", result.frames},
                            {"trail_reported_fraction",
                             result.frames > 0 ? static_cast<double>(result.reported) / result.frames : 0.0},
                            {"median_overlap", result.median_overlap},
                            {"median_dx_error_m", result.median_dx_error_m},
                            {"median_theta_error_deg", result.median_theta_error_deg},
                            {"median_w_error_m", result.median_w_error_m},
                            {"tracker_ms_per_frame", 1000 * result.tracker_s_per_frame}};
  common::WriteFileAtomically(out / "replay.json", common::JsonText(j));
  return result;
}

}  // namespace trail::loop
