#include "trail/report/run_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "trail/report/markup.hpp"
#include "trail/common/files.hpp"
#include "trail/common/statistics.hpp"
#include "trail/report/plot.hpp"
#include "trail/report/world_map.hpp"

namespace trail::report {
namespace fs = std::filesystem;

namespace {

constexpr int kMapSide = 1600;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

using common::Median;

std::string Html(const std::string& text) { return markup::Escape(text); }

std::string Fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// Segment colours on the map (BGR), the first one's green.
cv::Scalar SegmentColour(int segment) {
  static const cv::Scalar colours[] = {{0, 170, 0}, {255, 120, 0}, {200, 0, 200}, {0, 200, 255}, {255, 0, 120}};
  return colours[segment % 5];
}

cv::Mat TrajectoryMap(const worlds::World& world, const RunResult& r, const MapFields* fields) {
  cv::Mat map = DrawWorldMap(world, kMapSide, fields);
  auto px = [&world](double x, double y) { return WorldMapPixel(world, kMapSide, {x, y}); };
  for (size_t i = 1; i < r.frames.size(); ++i) {
    const FrameRecord &a = r.frames[i - 1], &b = r.frames[i];
    if (a.segment != b.segment) continue;
    cv::line(map, px(a.x_m, a.y_m), px(b.x_m, b.y_m), SegmentColour(b.segment), 2, cv::LINE_AA);
  }
  // Where each segment ended (a red cross and its reason) and began again.
  const worlds::Trail& trail = world.trail();
  for (size_t k = 0; k < r.segments.size(); ++k) {
    const Segment& s = r.segments[k];
    const cv::Point end = px(trail.PointAt(s.end_s_m).x(), trail.PointAt(s.end_s_m).y());
    if (k > 0) {
      const cv::Point begin = px(trail.PointAt(s.start_s_m).x(), trail.PointAt(s.start_s_m).y());
      cv::circle(map, begin, 6, cv::Scalar(255, 80, 0), 2, cv::LINE_AA);
    }
    if (s.reason == specs::FailureReason::kEndOfTrail) continue;
    cv::line(map, end + cv::Point(-7, -7), end + cv::Point(7, 7), cv::Scalar(0, 0, 230), 3, cv::LINE_AA);
    cv::line(map, end + cv::Point(-7, 7), end + cv::Point(7, -7), cv::Scalar(0, 0, 230), 3, cv::LINE_AA);
    // Reasons are written where they stay legible (the segments table has them all).
    if (r.segments.size() <= 12)
      cv::putText(map, std::string(specs::Name(s.reason)), end + cv::Point(9, 4), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 160), 1,
                  cv::LINE_AA);
  }
  return map;
}

Plot DistancePlot(const specs::Scenario& scenario, const RunResult& r) {
  Plot plot;
  plot.title = "progress along the trail";
  plot.x_label = "simulated time (s)";
  plot.y_label = "arc length (m)";
  std::map<int, PlotSeries> by_segment;
  for (const FrameRecord& f : r.frames) {
    PlotSeries& s = by_segment[f.segment];
    s.x.push_back(f.t_s);
    s.y.push_back(f.s_m);
  }
  for (auto& [k, s] : by_segment) {
    s.label = r.segments.size() > 1 ? "segment " + std::to_string(k + 1) : scenario.name;
    plot.series.push_back(s);
  }
  return plot;
}

// Up to `n` frames of overlays/, evenly spread, each file as its name.
std::vector<std::string> SampleFrames(const fs::path& dir, size_t n) {
  std::vector<std::string> all;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("frame_", 0) == 0 && e.path().extension() == ".png") all.push_back(name);
    }
  std::sort(all.begin(), all.end());
  if (all.size() <= n) return all;
  std::vector<std::string> picked;
  for (size_t i = 0; i < n; ++i) picked.push_back(all[i * (all.size() - 1) / (n - 1)]);
  return picked;
}

}  // namespace

struct OverlayVideo::Writer {
  cv::VideoWriter writer;
  cv::Size size;
};

OverlayVideo::OverlayVideo(std::string path, double fps) : path_(std::move(path)), fps_(fps) {}
OverlayVideo::~OverlayVideo() { Close(); }

void OverlayVideo::Add(const cv::Mat& bgr) {
  if (!writer_) {
    writer_ = std::make_unique<Writer>();
    writer_->size = bgr.size();
    // H.264 plays in every browser; MPEG-4 part 2 where FFmpeg lacks an
    // H.264 encoder.
    for (const auto& [fourcc, name] : {std::pair{cv::VideoWriter::fourcc('a', 'v', 'c', '1'), "h264"},
                                       std::pair{cv::VideoWriter::fourcc('m', 'p', '4', 'v'), "mpeg4"}}) {
      if (writer_->writer.open(path_, cv::CAP_FFMPEG, fourcc, fps_, bgr.size())) {
        codec_ = name;
        break;
      }
    }
  }
  if (!writer_->writer.isOpened() || bgr.size() != writer_->size) return;
  writer_->writer.write(bgr);
}

std::string OverlayVideo::Close() {
  if (writer_ && writer_->writer.isOpened()) writer_->writer.release();
  writer_.reset();
  return codec_;
}

std::vector<SectionAccuracy> AccuracyBySection(const worlds::World& world, const RunResult& r) {
  // The state's errors where the robot software estimates the state.
  const bool arc = std::any_of(r.frames.begin(), r.frames.end(), [](const FrameRecord& f) { return f.estimate.has_value(); });
  struct Acc {
    std::vector<double> overlap, lateral, heading, dx, theta, w;
  };
  std::map<std::string, Acc> by;
  std::vector<std::string> order;
  for (const FrameRecord& f : r.frames) {
    const std::string name(worlds::Name(world.SectionAt(f.s_m).type));
    if (!by.count(name)) order.push_back(name);
    Acc& a = by[name];
    a.overlap.push_back(f.overlap);
    a.lateral.push_back(std::abs(f.lateral_m));
    a.heading.push_back(std::abs(f.heading_error_rad) * kDegPerRad);
    if (arc) {
      const TrailStateValues e = f.estimate.value_or(TrailStateValues{});
      a.dx.push_back(std::abs(e.dx_m - f.trail_dx_m));
      a.theta.push_back(std::abs(std::remainder(e.theta_rad - f.trail_theta_rad, 2 * std::numbers::pi)) * kDegPerRad);
      a.w.push_back(std::abs(e.w_m - f.width_m));
    }
  }
  std::vector<SectionAccuracy> rows;
  for (const std::string& name : order) {
    const Acc& a = by[name];
    SectionAccuracy s;
    s.section = name;
    s.frames = static_cast<int>(a.overlap.size());
    s.median_overlap = Median(a.overlap);
    s.median_abs_lateral_m = Median(a.lateral);
    s.median_abs_heading_deg = Median(a.heading);
    s.arc = arc;
    if (arc) {
      s.median_dx_error_m = Median(a.dx);
      s.median_theta_error_deg = Median(a.theta);
      s.median_w_error_m = Median(a.w);
    }
    rows.push_back(s);
  }
  return rows;
}

void WriteRunReport(const worlds::World& world, const specs::Scenario& scenario, const RunResult& r, const std::string& out_dir,
                    const std::string& video_codec, const MapFields* fields) {
  const fs::path out(out_dir);
  if (!cv::imwrite((out / "map.png").string(), TrajectoryMap(world, r, fields)))
    throw std::runtime_error((out / "map.png").string() + ": cannot write");
  const Plot distance = DistancePlot(scenario, r);
  if (!cv::imwrite((out / "distance.png").string(), PlotPng(distance)))
    throw std::runtime_error((out / "distance.png").string() + ": cannot write");
  common::WriteFileAtomically(out / "distance.svg", PlotSvg(distance));

  const std::vector<SectionAccuracy> sections = AccuracyBySection(world, r);
  const bool arc = !sections.empty() && sections.front().arc;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>trailbed run " << Html(scenario.name)
    << "</title>\n<style>body{font-family:sans-serif;margin:2em;max-width:1400px}table{border-collapse:collapse;"
       "margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;text-align:left}img.map{max-width:100%}"
       ".frames img{width:320px;margin:4px}.ok{color:#070}.bad{color:#b00}</style>\n</head>\n<body>\n";
  h << "<h1>" << Html(scenario.name) << "</h1>\n<p>" << Fixed(r.autonomous_distance_m, 1)
    << " m on its own before the first failure; the run ended by <b>" << Html(std::string(specs::Name(r.failure_reason))) << "</b> after "
    << Fixed(r.sim_time_s, 1) << " s simulated (" << Fixed(r.wall_time_s, 1) << " s wall, "
    << Fixed(r.real_time_factor, 1) << "x real time).";
  if (scenario.run.mode != specs::RunMode::kUntilFailure)
    h << " With restarts: " << Fixed(r.total_autonomous_distance_m, 1) << " m on its own in " << r.segments.size()
      << " segments, the longest " << Fixed(r.longest_segment_m, 1) << " m, " << r.interventions << " interventions ("
      << Fixed(r.interventions_per_km, 1) << " per km).";
  h << " Median overlap " << Fixed(r.median_overlap, 3) << ", the trail reported on "
    << Fixed(100 * r.trail_reported_fraction, 0) << " % of the frames.</p>\n";
  if (!r.expectations.empty()) {
    h << "<ul>\n";
    for (const ExpectationOutcome& e : r.expectations)
      h << "<li class=\"" << (e.passed ? "ok" : "bad") << "\">" << (e.passed ? "met: " : "NOT MET: ") << Html(e.message)
        << "</li>\n";
    h << "</ul>\n";
  }
  h << "<p><a href=\"report.json\">report.json</a> · <a href=\"trace.csv\">trace.csv</a></p>\n";
  h << "<h2>Map</h2>\n<p>The trajectory coloured by segment; red crosses where a segment failed, blue rings where "
       "the robot was put back.</p>\n<img class=\"map\" src=\"map.png\" alt=\"overhead map with the trajectory\">\n";
  h << "<h2>Distance over time</h2>\n<img src=\"distance.png\" alt=\"arc length over time\"> <a "
       "href=\"distance.svg\">SVG</a>\n";
  h << "<h2>Accuracy per section</h2>\n<table>\n<tr><th>section</th><th>frames</th><th>median overlap</th>"
       "<th>median |lateral| (m)</th><th>median |heading| (deg)</th>";
  if (arc) h << "<th>median |dx error| (m)</th><th>median |theta error| (deg)</th><th>median |w error| (m)</th>";
  h << "</tr>\n";
  for (const SectionAccuracy& s : sections) {
    h << "<tr><td>" << s.section << "</td><td>" << s.frames << "</td><td>" << Fixed(s.median_overlap, 3) << "</td><td>"
      << Fixed(s.median_abs_lateral_m, 3) << "</td><td>" << Fixed(s.median_abs_heading_deg, 2) << "</td>";
    if (arc)
      h << "<td>" << Fixed(s.median_dx_error_m, 3) << "</td><td>" << Fixed(s.median_theta_error_deg, 2) << "</td><td>"
        << Fixed(s.median_w_error_m, 3) << "</td>";
    h << "</tr>\n";
  }
  h << "</table>\n<h2>Segments</h2>\n<table>\n<tr><th>#</th><th>from (m)</th><th>to (m)</th><th>distance (m)</th>"
       "<th>from (s)</th><th>to (s)</th><th>ended by</th></tr>\n";
  for (size_t k = 0; k < r.segments.size(); ++k) {
    const Segment& s = r.segments[k];
    h << "<tr><td>" << k + 1 << "</td><td>" << Fixed(s.start_s_m, 1) << "</td><td>" << Fixed(s.end_s_m, 1) << "</td><td>"
      << Fixed(s.distance_m(), 1) << "</td><td>" << Fixed(s.start_t_s, 1) << "</td><td>" << Fixed(s.end_t_s, 1)
      << "</td><td>" << Html(std::string(specs::Name(s.reason)) + (s.collision_with.empty() ? "" : " (" + s.collision_with + ")")) << "</td></tr>\n";
  }
  h << "</table>\n";
  const std::vector<std::string> frames = SampleFrames(out / "overlays", 12);
  if (!frames.empty()) {
    h << "<h2>Frames</h2>\n<p>The estimate in its cue's colour (red LAB, green AB, blue L), the true trail in "
         "yellow.</p>\n<div class=\"frames\">\n";
    for (const std::string& f : frames) h << "<img src=\"overlays/" << f << "\" alt=\"" << f << "\">\n";
    h << "</div>\n";
  }
  if (!video_codec.empty())
    h << "<h2>Video</h2>\n<video controls width=\"640\" src=\"video.mp4\"></video>\n<p><a href=\"video.mp4\">video.mp4</a> ("
      << video_codec << ")</p>\n";
  h << "</body>\n</html>\n";
  common::WriteFileAtomically(out / "report.html", h.str());
}

}  // namespace trail::report
