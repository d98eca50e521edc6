#include "trail/loop/log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "images.hpp"
#include "trail/common/files.hpp"
#include "trail/common/text.hpp"
#include "trail/common/validation.hpp"
#include "trail/scenario/strict_yaml.hpp"

namespace trail::loop {
namespace fs = std::filesystem;
using common::Exact;
using common::InputError;

namespace {

// A float as text that reads back as the same float.
std::string ExactFloat(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
  return buf;
}

// A CSV file with a header: rows of named columns, errors naming the file
// and the line.
struct Csv {
  std::string file;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;  // each row's line in the file

  static Csv Read(const fs::path& path, const std::vector<std::string>& required) {
    Csv csv;
    csv.file = path.string();
    std::ifstream in(path);
    if (!in) throw InputError(csv.file + ": not found (a log needs it)");
    std::string line;
    auto split = [](const std::string& l) {
      std::vector<std::string> cells;
      std::stringstream ss(l);
      for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
      if (!l.empty() && l.back() == ',') cells.emplace_back();
      return cells;
    };
    if (!std::getline(in, line)) throw InputError(csv.file + ":1: empty file (needs a header line)");
    csv.header = split(line);
    for (const std::string& r : required)
      if (std::find(csv.header.begin(), csv.header.end(), r) == csv.header.end())
        throw InputError(csv.file + ":1: no column '" + r + "' (header: " + line + ")");
    for (int n = 2; std::getline(in, line); ++n) {
      if (line.empty()) continue;
      auto cells = split(line);
      if (cells.size() != csv.header.size())
        throw InputError(csv.file + ":" + std::to_string(n) + ": " + std::to_string(cells.size()) +
                         " values, the header has " + std::to_string(csv.header.size()));
      csv.rows.push_back(cells);
      csv.lines.push_back(n);
    }
    return csv;
  }
  bool Has(const std::string& column) const {
    return std::find(header.begin(), header.end(), column) != header.end();
  }
  std::string Where(size_t row) const { return file + ":" + std::to_string(lines[row]); }
  const std::string& Cell(size_t row, const std::string& column) const {
    const size_t c = static_cast<size_t>(std::find(header.begin(), header.end(), column) - header.begin());
    return rows[row][c];
  }
  double Number(size_t row, const std::string& column) const { return Number(row, Cell(row, column), column); }
  double Number(size_t row, const std::string& text, const std::string& column) const {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v))
      throw InputError(Where(row) + ": column '" + column + "': '" + text + "' is not a number");
    return v;
  }
};

cv::Mat ReadImage(const fs::path& path, int flags, const std::string& where) { return ReadImageFile(path, flags, where); }

// Depth (m, CV_32F) as the Kinect's driver gives it: whole millimetres,
// 16 bits, 0 = no return.
cv::Mat Millimetres(const cv::Mat& depth) {
  cv::Mat mm;
  depth.convertTo(mm, CV_16U, 1000.0);
  return mm;
}

// A number of log.yaml, exactly as written.
double Real(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n || !n.IsScalar()) throw InputError(scenario::strict::Where(file, n) + ": key '" + key + "' must be a number");
  char* end = nullptr;
  const double v = std::strtod(n.Scalar().c_str(), &end);
  if (*end != '\0' || !std::isfinite(v))
    throw InputError(scenario::strict::Where(file, n) + ": key '" + key + "': '" + n.Scalar() + "' is not a number");
  return v;
}

}  // namespace

// --- writing ---------------------------------------------------------------

struct LogWriter::Impl {
  fs::path dir;
  specs::TrackerKind kind;
  std::vector<std::string> cameras;  // the Kinects' names
  std::vector<robot::LidarMount> lidars;
  // Each lidar's scan geometry, from its first scan.
  std::vector<std::optional<tracker::PlanarScan>> geometry;
  std::ostringstream frames, odometry, truth;
  std::vector<std::ostringstream> scans;
  std::vector<bool> scan_header;  // the range columns written
  int n{0};
  bool closed{false};
};

LogWriter::LogWriter(const std::string& dir, specs::TrackerKind tracker,
                     const std::vector<std::string>& calibration_files, const std::vector<robot::LidarMount>& lidars)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.dir = dir;
  m.kind = tracker;
  m.lidars = lidars;
  m.geometry.resize(lidars.size());
  m.scans.resize(lidars.size());
  m.scan_header.assign(lidars.size(), false);
  fs::create_directories(m.dir / "images");
  for (const std::string& f : calibration_files)
    fs::copy_file(f, m.dir / fs::path(f).filename(), fs::copy_options::overwrite_existing);
  if (tracker == specs::TrackerKind::kKinect) {
    m.frames << "t_s";
    for (size_t i = 0; i < calibration_files.size(); ++i) {
      m.cameras.push_back(fs::path(calibration_files[i]).stem().string());
      m.frames << ",image_" << i << ",depth_" << i;
    }
    m.frames << ",segment,applied\n";
  } else {
    m.frames << (tracker == specs::TrackerKind::kArc ? "t_s,image,image_right,segment,applied\n"
                                                     : "t_s,image,mask,segment,applied\n");
  }
  m.odometry << "t_s,x_m,y_m,yaw_rad\n";
  m.truth << "t_s,w_m,kappa_per_m,dx_m,theta_rad\n";
  for (size_t l = 0; l < lidars.size(); ++l) m.scans[l] << "frame,t_s";
}

LogWriter::~LogWriter() = default;

void LogWriter::Add(const robot::Measurements& x, const robot::Truth& truth, int segment, bool applied) {
  Impl& m = *impl_;
  const int n = m.n++;
  char stem[48];
  std::snprintf(stem, sizeof stem, "images/%06d", n);
  m.frames << Exact(x.t_s);
  if (m.kind == specs::TrackerKind::kKinect) {
    for (size_t i = 0; i < x.kinects.size(); ++i) {
      const std::string image = std::string(stem) + "_" + std::to_string(i) + ".png";
      const std::string depth = std::string(stem) + "_" + std::to_string(i) + "_depth_mm.png";
      WriteImage(m.dir / image, x.kinects[i].bgr);
      WriteImage(m.dir / depth, Millimetres(x.kinects[i].depth));
      m.frames << "," << image << "," << depth;
    }
  } else {
    const bool arc = m.kind == specs::TrackerKind::kArc;
    const std::string image = std::string(stem) + ".png";
    WriteImage(m.dir / image, arc ? x.fisheye_left : x.camera);
    std::string second;
    const cv::Mat& other = arc ? x.fisheye_right : truth.camera_mask;
    if (!other.empty()) {
      second = std::string(stem) + (arc ? "_right.png" : "_mask.png");
      WriteImage(m.dir / second, other);
    }
    m.frames << "," << image << "," << second;
  }
  m.frames << "," << segment << "," << (applied ? 1 : 0) << "\n";
  m.odometry << Exact(x.t_s) << "," << Exact(x.odometry.x_m) << "," << Exact(x.odometry.y_m) << ","
             << Exact(x.odometry.yaw_rad) << "\n";
  m.truth << Exact(x.t_s) << "," << Exact(truth.state.w) << "," << Exact(truth.state.kappa) << ","
          << Exact(truth.state.dx) << "," << Exact(truth.state.theta) << "\n";
  for (size_t l = 0; l < m.lidars.size() && l < x.scans.size(); ++l) {
    const std::optional<tracker::PlanarScan>& scan = x.scans[l];
    if (!scan) continue;
    if (!m.geometry[l]) {
      m.geometry[l] = *scan;
      m.geometry[l]->ranges.clear();
    }
    if (!m.scan_header[l])
      for (size_t i = 0; i < scan->ranges.size(); ++i) m.scans[l] << ",r" << i;
    m.scan_header[l] = true;
    std::ostringstream row;
    row << "\n" << n << "," << Exact(x.t_s);
    for (float r : scan->ranges) row << "," << ExactFloat(r);
    m.scans[l] << row.str();
  }
}

void LogWriter::Close() {
  Impl& m = *impl_;
  if (m.closed) return;
  m.closed = true;
  common::WriteFileAtomically(m.dir / "frames.csv", m.frames.str());
  common::WriteFileAtomically(m.dir / "odometry.csv", m.odometry.str());
  common::WriteFileAtomically(m.dir / "truth.csv", m.truth.str());
  std::ostringstream yaml;
  yaml << "# A trailbed log (docs/log-format.md): `trailbed replay` runs the robot software over it.\n"
       << "format: trailbed-log 1\ntracker: " << specs::Name(m.kind) << "\n";
  if (m.kind == specs::TrackerKind::kKinect) yaml << "cameras: [" << common::Join(m.cameras) << "]\n";
  if (!m.lidars.empty()) yaml << "lidars:\n";
  for (size_t l = 0; l < m.lidars.size(); ++l) {
    const robot::LidarMount& lidar = m.lidars[l];
    common::WriteFileAtomically(m.dir / ("scans_" + lidar.name + ".csv"), m.scans[l].str() + "\n");
    const Eigen::Matrix4d X = lidar.X_VS.matrix();
    yaml << "  - name: " << lidar.name << "\n    sagittal: " << (lidar.sagittal ? "true" : "false") << "\n    X_VS: [";
    for (int r = 0; r < 4; ++r) {
      yaml << (r ? ", " : "") << "[";
      for (int c = 0; c < 4; ++c) yaml << (c ? ", " : "") << Exact(X(r, c));
      yaml << "]";
    }
    yaml << "]\n";
    if (const auto& g = m.geometry[l])
      yaml << "    angle_min_rad: " << Exact(g->angle_min_rad) << "\n    angle_increment_rad: "
           << Exact(g->angle_increment_rad) << "\n    range_min_m: " << ExactFloat(g->range_min_m)
           << "\n    range_max_m: " << ExactFloat(g->range_max_m) << "\n";
  }
  common::WriteFileAtomically(m.dir / "log.yaml", yaml.str());
}

// --- reading ---------------------------------------------------------------

struct LogReader::Impl {
  fs::path dir;
  specs::TrackerKind kind{specs::TrackerKind::kTriangle};
  std::vector<std::string> cameras;
  std::vector<robot::LidarMount> lidars;
  std::vector<tracker::PlanarScan> geometry;
  Csv frames, odometry, truth;
  bool has_truth{false};
  // Per lidar: frame -> its scan's row in scans_<name>.csv.
  std::vector<Csv> scans;
  std::vector<std::map<size_t, size_t>> scan_rows;
};

LogReader::LogReader(const std::string& dir) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.dir = dir;
  const std::string where = (m.dir / "log.yaml").string();
  if (!fs::is_directory(m.dir)) throw InputError(dir + ": no such log folder");
  const YAML::Node manifest = scenario::strict::LoadMap(where, "log");
  scenario::strict::CheckKeys(manifest, where, "", {"format", "tracker", "cameras", "lidars"});
  if (!manifest["format"] || !manifest["format"].IsScalar() || manifest["format"].Scalar() != "trailbed-log 1")
    throw InputError(where + ": key 'format' must be 'trailbed-log 1'");
  const std::string kind =
      manifest["tracker"] ? scenario::strict::Scalar<std::string>(manifest["tracker"], where, "tracker", "a tracker name") : "";
  const std::optional<specs::TrackerKind> parsed = specs::Parse<specs::TrackerKind>(kind);
  if (!parsed)
    throw InputError(where + ": key 'tracker': '" + kind +
                     "' is not one of: " + common::Join(specs::Names<specs::TrackerKind>()));
  m.kind = *parsed;
  if (m.kind == specs::TrackerKind::kKinect) {
    if (!manifest["cameras"] || !manifest["cameras"].IsSequence() || manifest["cameras"].size() == 0)
      throw InputError(where + ": key 'cameras' must list the Kinects' names (their calibrations are <name>.yaml)");
    for (const YAML::Node& c : manifest["cameras"]) {
      const std::string name = scenario::strict::Scalar<std::string>(c, where, "cameras", "a camera name");
      if (!common::IsSafeName(name))
        throw InputError(scenario::strict::Where(where, c) + ": key 'cameras': '" + name + "' is invalid: " +
                         common::kSafeNameRule);
      m.cameras.push_back(name);
    }
  }
  if (const YAML::Node lidars = manifest["lidars"]) {
    if (!lidars.IsSequence()) throw InputError(scenario::strict::Where(where, lidars) + ": key 'lidars' must be a list");
    for (size_t l = 0; l < lidars.size(); ++l) {
      const YAML::Node& n = lidars[l];
      const std::string key = "lidars[" + std::to_string(l) + "]";
      if (!n.IsMap()) throw InputError(scenario::strict::Where(where, n) + ": key '" + key + "' must be a map");
      scenario::strict::CheckKeys(n, where, key + ".",
                                  {"name", "sagittal", "X_VS", "angle_min_rad", "angle_increment_rad", "range_min_m",
                                   "range_max_m"});
      robot::LidarMount mount;
      mount.name = scenario::strict::Scalar<std::string>(n["name"], where, key + ".name", "a name");
      mount.sagittal = scenario::strict::Scalar<bool>(n["sagittal"], where, key + ".sagittal", "true or false");
      const YAML::Node X = n["X_VS"];
      if (!X || !X.IsSequence() || X.size() != 4)
        throw InputError(scenario::strict::Where(where, n) + ": key '" + key + ".X_VS' must be a 4x4 matrix");
      Eigen::Matrix4d T;
      for (int r = 0; r < 4; ++r) {
        if (!X[r].IsSequence() || X[r].size() != 4)
          throw InputError(scenario::strict::Where(where, X) + ": key '" + key + ".X_VS' must be a 4x4 matrix");
        for (int c = 0; c < 4; ++c) T(r, c) = Real(X[r][c], where, key + ".X_VS");
      }
      mount.X_VS.matrix() = T;
      tracker::PlanarScan g;
      if (n["angle_min_rad"]) {
        g.angle_min_rad = Real(n["angle_min_rad"], where, key + ".angle_min_rad");
        g.angle_increment_rad = Real(n["angle_increment_rad"], where, key + ".angle_increment_rad");
        g.range_min_m = static_cast<float>(Real(n["range_min_m"], where, key + ".range_min_m"));
        g.range_max_m = static_cast<float>(Real(n["range_max_m"], where, key + ".range_max_m"));
      }
      m.lidars.push_back(mount);
      m.geometry.push_back(g);
    }
  }

  std::vector<std::string> frame_columns{"t_s"};
  if (m.kind == specs::TrackerKind::kKinect)
    for (size_t i = 0; i < m.cameras.size(); ++i) {
      frame_columns.push_back("image_" + std::to_string(i));
      frame_columns.push_back("depth_" + std::to_string(i));
    }
  else
    frame_columns.push_back("image");
  m.frames = Csv::Read(m.dir / "frames.csv", frame_columns);
  m.odometry = Csv::Read(m.dir / "odometry.csv", {"t_s", "x_m", "y_m", "yaw_rad"});
  if (m.odometry.rows.size() != m.frames.rows.size())
    throw InputError(m.odometry.file + ": " + std::to_string(m.odometry.rows.size()) + " rows, frames.csv has " +
                     std::to_string(m.frames.rows.size()) + " (one odometry pose a frame)");
  m.has_truth = fs::is_regular_file(m.dir / "truth.csv");
  if (m.has_truth) {
    m.truth = Csv::Read(m.dir / "truth.csv", {"w_m", "kappa_per_m", "dx_m", "theta_rad"});
    if (m.truth.rows.size() != m.frames.rows.size())
      throw InputError(m.truth.file + ": " + std::to_string(m.truth.rows.size()) + " rows, frames.csv has " +
                       std::to_string(m.frames.rows.size()));
  }
  // Every number is checked before anything runs.
  for (size_t i = 0; i < m.frames.rows.size(); ++i) {
    m.frames.Number(i, "t_s");
    if (m.frames.Has("segment")) m.frames.Number(i, "segment");
    if (m.frames.Has("applied")) m.frames.Number(i, "applied");
    for (const char* c : {"t_s", "x_m", "y_m", "yaw_rad"}) m.odometry.Number(i, c);
    for (const char* c : {"w_m", "kappa_per_m", "dx_m", "theta_rad"})
      if (m.has_truth) m.truth.Number(i, c);
  }
  for (size_t l = 0; l < m.lidars.size(); ++l) {
    const fs::path file = m.dir / ("scans_" + m.lidars[l].name + ".csv");
    m.scans.push_back(Csv::Read(file, {"frame", "t_s"}));
    const Csv& csv = m.scans.back();
    std::map<size_t, size_t> rows;
    for (size_t r = 0; r < csv.rows.size(); ++r) {
      const double frame = csv.Number(r, "frame");
      if (frame < 0 || frame >= static_cast<double>(m.frames.rows.size()) || frame != std::floor(frame))
        throw InputError(csv.Where(r) + ": column 'frame': " + csv.Cell(r, "frame") + " is not a row of frames.csv");
      for (size_t c = 2; c < csv.header.size(); ++c) csv.Number(r, csv.rows[r][c], csv.header[c]);
      rows[static_cast<size_t>(frame)] = r;
    }
    m.scan_rows.push_back(rows);
  }
}

LogReader::~LogReader() = default;

specs::TrackerKind LogReader::tracker() const { return impl_->kind; }
std::string LogReader::CalibrationPath(const std::string& name) const { return (impl_->dir / name).string(); }
const std::vector<std::string>& LogReader::cameras() const { return impl_->cameras; }
const std::vector<robot::LidarMount>& LogReader::lidars() const { return impl_->lidars; }
size_t LogReader::size() const { return impl_->frames.rows.size(); }

LogFrame LogReader::Frame(size_t i) const {
  const Impl& m = *impl_;
  const Csv& frames = m.frames;
  const std::string at = frames.Where(i);
  LogFrame out;
  robot::Measurements& x = out.measurements;
  x.t_s = frames.Number(i, "t_s");
  out.segment = frames.Has("segment") ? static_cast<int>(frames.Number(i, "segment")) : 0;
  out.applied = !frames.Has("applied") || frames.Number(i, "applied") != 0;
  auto pose = [&m](size_t row) {
    return robot::OdometryPose{m.odometry.Number(row, "x_m"), m.odometry.Number(row, "y_m"),
                               m.odometry.Number(row, "yaw_rad")};
  };
  x.odometry = pose(i);
  // The motion since the frame before, within the segment.
  if (i > 0 && (!frames.Has("segment") || frames.Number(i - 1, "segment") == out.segment))
    x.motion = robot::MotionBetween(pose(i - 1), x.odometry);
  robot::Truth truth;
  if (m.kind == specs::TrackerKind::kKinect) {
    for (size_t c = 0; c < m.cameras.size(); ++c) {
      const std::string n = std::to_string(c);
      tracker::KinectImage k;
      k.bgr = ReadImage(m.dir / frames.Cell(i, "image_" + n), cv::IMREAD_COLOR, at);
      const cv::Mat mm = ReadImage(m.dir / frames.Cell(i, "depth_" + n), cv::IMREAD_ANYDEPTH, at);
      if (mm.type() != CV_16U)
        throw InputError(at + ": depth image '" + frames.Cell(i, "depth_" + n) +
                         "' must be 16-bit (millimetres, 0 = no return)");
      mm.convertTo(k.depth, CV_32F, 0.001);
      x.kinects.push_back(k);
    }
  } else if (m.kind == specs::TrackerKind::kArc) {
    x.fisheye_left = ReadImage(m.dir / frames.Cell(i, "image"), cv::IMREAD_COLOR, at);
    if (frames.Has("image_right") && !frames.Cell(i, "image_right").empty())
      x.fisheye_right = ReadImage(m.dir / frames.Cell(i, "image_right"), cv::IMREAD_COLOR, at);
  } else {
    x.camera = ReadImage(m.dir / frames.Cell(i, "image"), cv::IMREAD_COLOR, at);
    if (frames.Has("mask") && !frames.Cell(i, "mask").empty()) {
      truth.camera_mask = ReadImage(m.dir / frames.Cell(i, "mask"), cv::IMREAD_GRAYSCALE, at);
      if (truth.camera_mask.size() != x.camera.size())
        throw InputError(at + ": mask '" + frames.Cell(i, "mask") + "' is not the size of its image");
    }
  }
  x.scans.resize(m.lidars.size());
  for (size_t l = 0; l < m.lidars.size(); ++l) {
    const auto it = m.scan_rows[l].find(i);
    if (it == m.scan_rows[l].end()) continue;
    const Csv& csv = m.scans[l];
    tracker::PlanarScan scan = m.geometry[l];
    for (size_t c = 2; c < csv.header.size(); ++c)
      scan.ranges.push_back(std::strtof(csv.rows[it->second][c].c_str(), nullptr));
    x.scans[l] = scan;
  }
  if (m.has_truth) {
    truth.state = {m.truth.Number(i, "w_m"), m.truth.Number(i, "kappa_per_m"), m.truth.Number(i, "dx_m"),
                   m.truth.Number(i, "theta_rad")};
    out.truth = truth;
  } else if (!truth.camera_mask.empty()) {
    out.truth = truth;
  }
  return out;
}

}  // namespace trail::loop
