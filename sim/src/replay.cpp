#include "trail/sim/replay.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "strict_yaml.hpp"
#include "trail/tracker/arc_tracker.hpp"
#include "trail/tracker/fisheye_model.hpp"
#include "trail/tracker/pinhole_camera.hpp"
#include "trail/tracker/triangle_planner.hpp"
#include "trail/tracker/triangle_tracker.hpp"

namespace trail::sim {
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

std::string G(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

double Median(std::vector<double> v) {
  if (v.empty()) return -1;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(m), v.end());
  return v[m];
}

// A CSV file with a header: rows of named columns, errors naming file and line.
struct Csv {
  std::string file;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  static Csv Read(const fs::path& path, const std::vector<std::string>& required) {
    Csv csv;
    csv.file = path.string();
    std::ifstream in(path);
    if (!in) throw ScenarioError(csv.file + ": not found (a log needs it)");
    std::string line;
    auto split = [](const std::string& l) {
      std::vector<std::string> cells;
      std::stringstream ss(l);
      for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
      return cells;
    };
    if (!std::getline(in, line)) throw ScenarioError(csv.file + ":1: empty file (needs a header line)");
    csv.header = split(line);
    for (const std::string& r : required)
      if (std::find(csv.header.begin(), csv.header.end(), r) == csv.header.end())
        throw ScenarioError(csv.file + ":1: no column '" + r + "' (header: " + line + ")");
    for (int n = 2; std::getline(in, line); ++n) {
      if (line.empty()) continue;
      auto cells = split(line);
      if (cells.size() != csv.header.size())
        throw ScenarioError(csv.file + ":" + std::to_string(n) + ": " + std::to_string(cells.size()) +
                            " values, the header has " + std::to_string(csv.header.size()));
      csv.rows.push_back(cells);
    }
    return csv;
  }
  bool Has(const std::string& column) const {
    return std::find(header.begin(), header.end(), column) != header.end();
  }
  const std::string& Cell(size_t row, const std::string& column) const {
    const size_t c = static_cast<size_t>(std::find(header.begin(), header.end(), column) - header.begin());
    return rows[row][c];
  }
  double Number(size_t row, const std::string& column) const {
    const std::string& text = Cell(row, column);
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v))
      throw ScenarioError(file + ":" + std::to_string(row + 2) + ": column '" + column + "': '" + text +
                          "' is not a number");
    return v;
  }
};

cv::Mat ReadImage(const fs::path& path, int flags, const std::string& where) {
  if (!fs::is_regular_file(path)) throw ScenarioError(where + ": image '" + path.string() + "' not found");
  cv::Mat img = cv::imread(path.string(), flags);
  if (img.empty()) throw ScenarioError(where + ": cannot decode image '" + path.string() + "'");
  return img;
}

}  // namespace

struct LogWriter::Impl {
  fs::path dir;
  std::string kind;
  std::vector<std::string> cameras;  // the Kinects' names (kinect)
  std::ostringstream frames, odometry, truth;
  int n{0};
  bool closed{false};
};

LogWriter::LogWriter(const std::string& dir, const std::string& tracker_kind,
                     const std::vector<std::string>& calibration_files)
    : impl_(std::make_unique<Impl>()) {
  impl_->dir = dir;
  impl_->kind = tracker_kind;
  fs::create_directories(impl_->dir / "images");
  for (const std::string& f : calibration_files)
    fs::copy_file(f, impl_->dir / fs::path(f).filename(), fs::copy_options::overwrite_existing);
  if (tracker_kind == "kinect") {
    impl_->frames << "t_s";
    for (size_t i = 0; i < calibration_files.size(); ++i) {
      impl_->cameras.push_back(fs::path(calibration_files[i]).stem().string());
      impl_->frames << ",image_" << i << ",depth_" << i;
    }
    impl_->frames << ",segment\n";
  } else {
    impl_->frames << (tracker_kind == "arc" ? "t_s,image,image_right,segment\n" : "t_s,image,mask,segment\n");
  }
  impl_->odometry << "t_s,x_m,y_m,yaw_rad\n";
  impl_->truth << "t_s,w_m,kappa_per_m,dx_m,theta_rad\n";
}

LogWriter::~LogWriter() = default;

void LogWriter::Add(double t_s, const cv::Mat& image, const cv::Mat& image_right, const cv::Mat& mask, double odom_x_m,
                    double odom_y_m, double odom_yaw_rad, const tracker::TrailState& truth, int segment) {
  Impl& m = *impl_;
  char stem[32];
  std::snprintf(stem, sizeof stem, "images/%06d", m.n++);
  const std::string image_file = std::string(stem) + ".png";
  cv::imwrite((m.dir / image_file).string(), image);
  std::string second;
  if (m.kind == "arc") {
    second = std::string(stem) + "_right.png";
    if (!image_right.empty()) cv::imwrite((m.dir / second).string(), image_right);
    else second.clear();
  } else if (!mask.empty()) {
    second = std::string(stem) + "_mask.png";
    cv::imwrite((m.dir / second).string(), mask);
  }
  m.frames << G(t_s) << "," << image_file << "," << second << "," << segment << "\n";
  m.odometry << G(t_s) << "," << G(odom_x_m) << "," << G(odom_y_m) << "," << G(odom_yaw_rad) << "\n";
  m.truth << G(t_s) << "," << G(truth.w) << "," << G(truth.kappa) << "," << G(truth.dx) << "," << G(truth.theta) << "\n";
}

void LogWriter::AddKinect(double t_s, const std::vector<tracker::KinectImage>& frames, double odom_x_m,
                          double odom_y_m, double odom_yaw_rad, const tracker::TrailState& truth, int segment) {
  Impl& m = *impl_;
  const int n = m.n++;
  m.frames << G(t_s);
  for (size_t i = 0; i < frames.size(); ++i) {
    char stem[48];
    std::snprintf(stem, sizeof stem, "images/%06d_%zu", n, i);
    const std::string image = std::string(stem) + ".png", depth = std::string(stem) + "_depth_mm.png";
    cv::imwrite((m.dir / image).string(), frames[i].bgr);
    // Whole millimetres, 16 bits, as the Kinect's driver delivers them.
    cv::Mat mm;
    frames[i].depth.convertTo(mm, CV_16U, 1000.0);
    cv::imwrite((m.dir / depth).string(), mm);
    m.frames << "," << image << "," << depth;
  }
  m.frames << "," << segment << "\n";
  m.odometry << G(t_s) << "," << G(odom_x_m) << "," << G(odom_y_m) << "," << G(odom_yaw_rad) << "\n";
  m.truth << G(t_s) << "," << G(truth.w) << "," << G(truth.kappa) << "," << G(truth.dx) << "," << G(truth.theta) << "\n";
}

void LogWriter::Close() {
  Impl& m = *impl_;
  if (m.closed) return;
  m.closed = true;
  strict::WriteFile(m.dir / "frames.csv", m.frames.str());
  strict::WriteFile(m.dir / "odometry.csv", m.odometry.str());
  strict::WriteFile(m.dir / "truth.csv", m.truth.str());
  std::string cameras;
  for (const std::string& c : m.cameras) cameras += (cameras.empty() ? "" : ", ") + c;
  strict::WriteFile(m.dir / "log.yaml",
                    "# A trailbed log (see README, Logs and replay): `trailbed replay` runs the tracker over it.\n"
                    "format: trailbed-log 1\ntracker: " + m.kind + "\n" +
                        (m.kind == "kinect" ? "cameras: [" + cameras + "]\n" : std::string()));
}

ReplayResult ReplayLog(const std::string& log_dir, const Scenario& scenario, const std::string& out_dir) {
  const fs::path dir(log_dir);
  const YAML::Node manifest = strict::LoadMap((dir / "log.yaml").string(), "log");
  strict::CheckKeys(manifest, (dir / "log.yaml").string(), "", {"format", "tracker", "cameras"});
  const std::string where = (dir / "log.yaml").string();
  if (!manifest["format"] || manifest["format"].as<std::string>() != "trailbed-log 1")
    throw ScenarioError(where + ": key 'format' must be 'trailbed-log 1'");
  const std::string kind = manifest["tracker"] ? manifest["tracker"].as<std::string>() : "";
  if (kind != "triangle" && kind != "arc" && kind != "kinect")
    throw ScenarioError(where + ": key 'tracker': '" + kind + "' is not one of: triangle, arc, kinect");
  std::vector<std::string> cameras;
  if (kind == "kinect") {
    if (!manifest["cameras"] || !manifest["cameras"].IsSequence() || manifest["cameras"].size() == 0)
      throw ScenarioError(where + ": key 'cameras' must list the Kinects' names (their calibrations are <name>.yaml)");
    for (const YAML::Node& c : manifest["cameras"]) cameras.push_back(c.as<std::string>());
  }
  if (kind != scenario.tracker_kind)
    throw ScenarioError(where + ": the log is for the " + kind + " tracker, the scenario's tracker.kind is " +
                        scenario.tracker_kind);
  std::vector<std::string> frame_columns{"t_s"};
  if (kind == "kinect")
    for (size_t i = 0; i < cameras.size(); ++i) {
      frame_columns.push_back("image_" + std::to_string(i));
      frame_columns.push_back("depth_" + std::to_string(i));
    }
  else
    frame_columns.push_back("image");
  const Csv frames = Csv::Read(dir / "frames.csv", frame_columns);
  const Csv odometry = Csv::Read(dir / "odometry.csv", {"t_s", "x_m", "y_m", "yaw_rad"});
  if (odometry.rows.size() != frames.rows.size())
    throw ScenarioError(odometry.file + ": " + std::to_string(odometry.rows.size()) + " rows, frames.csv has " +
                        std::to_string(frames.rows.size()) + " (one odometry pose a frame)");
  const bool has_truth = fs::is_regular_file(dir / "truth.csv");
  const Csv truth = has_truth ? Csv::Read(dir / "truth.csv", {"w_m", "kappa_per_m", "dx_m", "theta_rad"}) : Csv{};
  if (has_truth && truth.rows.size() != frames.rows.size())
    throw ScenarioError(truth.file + ": " + std::to_string(truth.rows.size()) + " rows, frames.csv has " +
                        std::to_string(frames.rows.size()));

  // Every number is checked before anything runs.
  for (size_t i = 0; i < frames.rows.size(); ++i) {
    frames.Number(i, "t_s");
    for (const char* c : {"t_s", "x_m", "y_m", "yaw_rad"}) odometry.Number(i, c);
    for (const char* c : {"w_m", "kappa_per_m", "dx_m", "theta_rad"})
      if (has_truth) truth.Number(i, c);
  }

  // The robot's software, calibrated from the log's own files.
  const bool arc = kind == "arc", kinect = kind == "kinect";
  std::unique_ptr<tracker::ArcTracker> arc_tracker;
  std::unique_ptr<tracker::KinectTracker> kinect_tracker;
  std::unique_ptr<tracker::TriangleTracker> triangle;
  tracker::PinholeCamera camera;
  const bool structure = arc && scenario.arc_tracker.structure_weight > 0;
  if (arc) {
    const tracker::FisheyeModel left = tracker::FisheyeModel::Load((dir / "fisheye_left.yaml").string());
    if (structure)
      arc_tracker = std::make_unique<tracker::ArcTracker>(
          left, tracker::FisheyeModel::Load((dir / "fisheye_right.yaml").string()), scenario.arc_tracker);
    else
      arc_tracker = std::make_unique<tracker::ArcTracker>(left, scenario.arc_tracker);
  } else if (kinect) {
    std::vector<tracker::PinholeCamera> calibrations;
    for (const std::string& c : cameras) calibrations.push_back(tracker::PinholeCamera::Load((dir / (c + ".yaml")).string()));
    kinect_tracker = std::make_unique<tracker::KinectTracker>(calibrations, scenario.kinect_tracker);
  } else {
    camera = tracker::PinholeCamera::Load((dir / "camera.yaml").string());
    triangle = std::make_unique<tracker::TriangleTracker>(scenario.tracker);
  }
  const tracker::TrianglePlanner planner(scenario.planner, scenario.tracker.confidence_threshold);

  std::ostringstream csv;
  csv << "t_s,x_top,y_top,x_left,x_right,est_w_m,est_kappa_per_m,est_dx_m,est_theta_rad,cue,likelihood,trail,v_mps,"
         "omega_radps,overlap\n";
  ReplayResult result;
  std::vector<double> overlaps, dx_err, theta_err, w_err;
  double wall = 0;
  int segment = 0;
  double last_x = 0, last_y = 0, last_yaw = 0;
  for (size_t i = 0; i < frames.rows.size(); ++i) {
    const std::string at = frames.file + ":" + std::to_string(i + 2);
    cv::Mat image;
    std::vector<tracker::KinectImage> kinect_frames;
    if (kinect) {
      for (size_t c = 0; c < cameras.size(); ++c) {
        const std::string n = std::to_string(c);
        tracker::KinectImage k;
        k.bgr = ReadImage(dir / frames.Cell(i, "image_" + n), cv::IMREAD_COLOR, at);
        const cv::Mat mm = ReadImage(dir / frames.Cell(i, "depth_" + n), cv::IMREAD_ANYDEPTH, at);
        if (mm.type() != CV_16U)
          throw ScenarioError(at + ": depth image '" + frames.Cell(i, "depth_" + n) +
                              "' must be 16-bit (millimetres, 0 = no return)");
        mm.convertTo(k.depth, CV_32F, 0.001);
        kinect_frames.push_back(k);
      }
    } else {
      image = ReadImage(dir / frames.Cell(i, "image"), cv::IMREAD_COLOR, at);
    }
    const double x = odometry.Number(i, "x_m"), y = odometry.Number(i, "y_m"), yaw = odometry.Number(i, "yaw_rad");
    const int seg = frames.Has("segment") ? static_cast<int>(frames.Number(i, "segment")) : 0;
    if (i == 0 || seg != segment) {
      // A new segment (the robot was put back): the software starts afresh.
      if (i > 0) {
        if (arc) arc_tracker->Reset();
        else if (kinect) kinect_tracker->Reset();
        else triangle->Reset();
      }
      segment = seg;
      last_x = x, last_y = y, last_yaw = yaw;
    }
    // The odometry's motion since the last frame, in the last frame's
    // vehicle frame (the bed's own prediction input).
    const double c = std::cos(last_yaw), s = std::sin(last_yaw);
    const tracker::PlanarMotion motion{c * (x - last_x) + s * (y - last_y), -s * (x - last_x) + c * (y - last_y),
                                       std::remainder(yaw - last_yaw, 2 * std::numbers::pi)};
    last_x = x, last_y = y, last_yaw = yaw;
    const auto t0 = std::chrono::steady_clock::now();
    tracker::Command command;
    tracker::TriangleEstimate tri;
    tracker::ArcEstimate est;
    if (arc) {
      cv::Mat right;
      if (structure) {
        if (!frames.Has("image_right") || frames.Cell(i, "image_right").empty())
          throw ScenarioError(at + ": the structure cue needs the right image (column image_right)");
        right = ReadImage(dir / frames.Cell(i, "image_right"), cv::IMREAD_COLOR, at);
      }
      est = arc_tracker->Update(image, right, motion);
      command = tracker::PlanAlongArc(est, scenario.planner, scenario.arc_tracker.confidence_threshold, {});
    } else if (kinect) {
      est = kinect_tracker->Update(kinect_frames, motion).arc;
      command = tracker::PlanAlongArc(est, scenario.planner, scenario.kinect_tracker.confidence_threshold, {});
    } else {
      tri = triangle->Track(image);
      command = planner.Plan(tri, camera);
    }
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double overlap = -1;
    if ((arc || kinect) && has_truth) {
      const tracker::TrailState t{truth.Number(i, "w_m"), truth.Number(i, "kappa_per_m"), truth.Number(i, "dx_m"),
                                  truth.Number(i, "theta_rad")};
      overlap = arc ? tracker::RegionOverlap(arc_tracker->ground(), est.state, t, scenario.arc_tracker.d_min,
                                             scenario.arc_tracker.d_max)
                    : tracker::RegionOverlap(kinect_tracker->ground_cells(), est.state, t,
                                             scenario.kinect_tracker.d_min, scenario.kinect_tracker.d_max);
      dx_err.push_back(std::abs(est.state.dx - t.dx));
      theta_err.push_back(std::abs(std::remainder(est.state.theta - t.theta, 2 * std::numbers::pi)) * kDeg);
      w_err.push_back(std::abs(est.state.w - t.w));
    } else if (!arc && !kinect && frames.Has("mask") && !frames.Cell(i, "mask").empty()) {
      overlap = tracker::TriangleOverlap(tri.triangle, ReadImage(dir / frames.Cell(i, "mask"), cv::IMREAD_GRAYSCALE, at));
    }
    if (overlap >= 0) overlaps.push_back(overlap);
    const bool reported = arc || kinect ? est.trail : tri.trail;
    result.reported += reported ? 1 : 0;
    csv << frames.Cell(i, "t_s") << "," << G(tri.triangle.x_top) << "," << G(tri.triangle.y_top) << ","
        << G(tri.triangle.x_left) << "," << G(tri.triangle.x_right) << "," << G(est.state.w) << ","
        << G(est.state.kappa) << "," << G(est.state.dx) << "," << G(est.state.theta) << ","
        << tracker::CueName(arc || kinect ? est.cue : tri.cue) << "," << G(arc || kinect ? est.likelihood : tri.likelihood) << ","
        << (reported ? 1 : 0) << "," << G(command.v_mps) << "," << G(command.omega_radps) << "," << G(overlap) << "\n";
    ++result.frames;
  }
  result.median_overlap = Median(overlaps);
  result.median_dx_error_m = Median(dx_err);
  result.median_theta_error_deg = Median(theta_err);
  result.median_w_error_m = Median(w_err);
  result.tracker_s_per_frame = result.frames > 0 ? wall / result.frames : 0;
  const fs::path out(out_dir);
  strict::WriteFile(out / "replay.csv", csv.str());
  const nlohmann::json j = {{"log", log_dir},
                            {"tracker", kind},
                            {"frames", result.frames},
                            {"trail_reported_fraction",
                             result.frames > 0 ? static_cast<double>(result.reported) / result.frames : 0.0},
                            {"median_overlap", result.median_overlap},
                            {"median_dx_error_m", result.median_dx_error_m},
                            {"median_theta_error_deg", result.median_theta_error_deg},
                            {"median_w_error_m", result.median_w_error_m},
                            {"tracker_ms_per_frame", 1000 * result.tracker_s_per_frame}};
  strict::WriteFile(out / "replay.json", j.dump(2) + "\n");
  return result;
}

}  // namespace trail::sim
