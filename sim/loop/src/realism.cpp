#include "trail/loop/realism.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "images.hpp"
#include "trail/common/files.hpp"
#include "trail/common/json_text.hpp"
#include "trail/common/output.hpp"
#include "trail/common/random.hpp"
#include "trail/common/statistics.hpp"
#include "trail/common/validation.hpp"
#include "trail/render/renderer.hpp"
#include "trail/report/markup.hpp"
#include "trail/report/plot.hpp"
#include "trail/scenario/load.hpp"
#include "trail/sensors/snapshot.hpp"
#include "trail/tracker/appearance.hpp"
#include "trail/tracker/triangle.hpp"
#include "trail/worlds/world.hpp"

namespace trail::loop {
namespace fs = std::filesystem;
using common::InputError;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The sizes below are stated for an image 640 pixels across (where the
// photographs' texture was first measured) and scaled to the working width.
int Px(double at_640, int width) { return std::max(1, static_cast<int>(std::lround(at_640 * width / 640.0))); }

cv::Mat Disc(int radius) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1)); }

// The border: a band beside the tread as wide as the tracker's side regions
// are near the robot (a sixteenth of the image across), not the sky.
cv::Mat BorderOf(const LabelledImage& im) {
  cv::Mat grown, border;
  cv::dilate(im.trail, grown, Disc(Px(40, im.trail.cols)));
  border = grown & ~im.trail;
  if (!im.sky.empty()) border &= ~im.sky;
  return border;
}

// Chi-squared distance of two regions' label histograms (labels CV_8UC1;
// the masks at the labels' size).
double LabelChi2(const cv::Mat& labels, const cv::Mat& a, const cv::Mat& b, int bins) {
  std::vector<int> ha(static_cast<size_t>(bins), 0), hb(static_cast<size_t>(bins), 0);
  int na = 0, nb = 0;
  for (int y = 0; y < labels.rows; ++y) {
    const auto* l = labels.ptr<std::uint8_t>(y);
    const auto* ma = a.ptr<std::uint8_t>(y);
    const auto* mb = b.ptr<std::uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (l[x] >= bins) continue;
      if (ma[x]) ++ha[l[x]], ++na;
      if (mb[x]) ++hb[l[x]], ++nb;
    }
  }
  if (na < 5 || nb < 5) return kNaN;
  return tracker::ChiSquared(ha.data(), hb.data(), bins);
}

}  // namespace

std::array<double, 2> TextureShares(const cv::Mat& bgr, const cv::Mat& region) {
  cv::Mat grey, mask;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  grey.convertTo(grey, CV_32F);
  cv::erode(region, mask, cv::Mat::ones(2 * Px(3, grey.cols) + 1, 2 * Px(3, grey.cols) + 1, CV_8U));
  mask.rowRange(0, mask.rows / 2).setTo(0);
  if (cv::countNonZero(mask) < std::max(30, static_cast<int>(mask.total() / 600))) return {kNaN, kNaN};
  cv::Mat blur2, blur8;
  cv::GaussianBlur(grey, blur2, cv::Size(0, 0), 2.0 * grey.cols / 640.0);
  cv::GaussianBlur(grey, blur8, cv::Size(0, 0), 8.0 * grey.cols / 640.0);
  cv::Scalar mean, sd_fine, sd_middle, unused;
  cv::meanStdDev(grey, mean, unused, mask);
  if (mean[0] <= 0) return {kNaN, kNaN};
  cv::meanStdDev(grey - blur2, unused, sd_fine, mask);
  cv::meanStdDev(blur2 - blur8, unused, sd_middle, mask);
  return {100 * sd_fine[0] / mean[0], 100 * sd_middle[0] / mean[0]};
}

const std::vector<MeasureInfo>& RealismMeasures() {
  static const std::vector<MeasureInfo> measures{
      {"tracker_overlap", "", "the triangle tracker's single-image overlap with the trail mask"},
      {"tracker_likelihood", "", "its best triangle's L_appear"},
      {"chi2_lab", "", "chi-squared distance of tread and border label histograms, LAB cue (the tracker's labels)"},
      {"chi2_ab", "", "the same, AB cue"},
      {"chi2_l", "", "the same, L cue"},
      {"lab_difference", "CIE76", "distance of the tread's and the border's mean Lab colours"},
      {"tread_texture_fine", "%", "the near tread's grey-level texture below 2 px (at 640 across), share of its mean"},
      {"tread_texture_middle", "%", "the same, 2-8 px"},
      {"border_texture_fine", "%", "the near border's texture below 2 px"},
      {"border_texture_middle", "%", "the same, 2-8 px"},
      {"luminance_mean", "8-bit", "mean luma (BT.601)"},
      {"luminance_sd", "8-bit", "standard deviation of the luma"},
      {"dynamic_range", "8-bit", "1st to 99th percentile of the luma"},
      {"clipped_white", "fraction", "pixels whose brightest channel is 250 or more"},
      {"clipped_black", "fraction", "pixels whose brightest channel is 5 or less"},
      {"saturation", "", "mean HSV saturation"},
      {"sky_fraction", "fraction", "pixels labelled sky"},
      {"border_raggedness", "", "edge pixels within 6 px (at 640) of the trail's edge per pixel of that edge"},
      {"border_clutter", "fraction", "pixels within 10 px (at 640) of the trail's edge, inside and outside, whose "
                                     "colour is nearer the other side's"},
  };
  return measures;
}

std::vector<double> MeasureImage(const LabelledImage& im, tracker::TriangleTracker& tracker) {
  std::vector<double> m(RealismMeasures().size(), kNaN);
  const int width = im.bgr.cols;
  const bool has_trail = cv::countNonZero(im.trail) > 0;
  const cv::Mat border = has_trail ? BorderOf(im) : cv::Mat();
  // The tracker, and the contrast as it sees it.
  const tracker::TriangleEstimate e = tracker.FindInImage(im.bgr);
  m[1] = e.likelihood;
  if (has_trail) {
    m[0] = tracker::TriangleOverlap(e.triangle, im.trail);
    const cv::Mat& l0 = tracker.labels(tracker::Cue::kLab);
    cv::Mat tread_small, border_small;
    cv::resize(im.trail, tread_small, l0.size(), 0, 0, cv::INTER_NEAREST);
    cv::resize(border, border_small, l0.size(), 0, 0, cv::INTER_NEAREST);
    const int bins = tracker.options().textons.k + 2;
    for (int c = 0; c < tracker::kCueCount; ++c)
      m[2 + static_cast<size_t>(c)] =
          LabelChi2(tracker.labels(static_cast<tracker::Cue>(c)), tread_small, border_small, bins);
  }
  cv::Mat lab;
  im.bgr.convertTo(lab, CV_32F, 1.0 / 255.0);
  cv::cvtColor(lab, lab, cv::COLOR_BGR2Lab);
  cv::Mat grey;
  cv::cvtColor(im.bgr, grey, cv::COLOR_BGR2GRAY);
  cv::Mat grey_f;
  grey.convertTo(grey_f, CV_32F);
  if (has_trail && cv::countNonZero(border) > 0) {
    const cv::Scalar a = cv::mean(lab, im.trail), b = cv::mean(lab, border);
    m[5] = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
    const auto t = TextureShares(im.bgr, im.trail);
    const auto r = TextureShares(im.bgr, border);
    m[6] = t[0], m[7] = t[1], m[8] = r[0], m[9] = r[1];
  }
  // Light: the luma's level, spread and range, and what the camera clipped.
  {
    cv::Scalar mean, sd;
    cv::meanStdDev(grey_f, mean, sd);
    m[10] = mean[0];
    m[11] = sd[0];
    int histogram[256] = {0};
    for (int y = 0; y < grey.rows; ++y)
      for (const std::uint8_t* p = grey.ptr<std::uint8_t>(y); p != grey.ptr<std::uint8_t>(y) + grey.cols; ++p)
        ++histogram[*p];
    auto level_at = [&](double q) {
      const double target = q * static_cast<double>(grey.total());
      double seen = 0;
      for (int v = 0; v < 256; ++v)
        if ((seen += histogram[v]) >= target) return v;
      return 255;
    };
    m[12] = level_at(0.99) - level_at(0.01);
    cv::Mat brightest;
    std::vector<cv::Mat> channels;
    cv::split(im.bgr, channels);
    brightest = cv::max(cv::max(channels[0], channels[1]), channels[2]);
    m[13] = cv::countNonZero(brightest >= 250) / static_cast<double>(brightest.total());
    m[14] = cv::countNonZero(brightest <= 5) / static_cast<double>(brightest.total());
    cv::Mat hsv;
    cv::cvtColor(im.bgr, hsv, cv::COLOR_BGR2HSV);
    m[15] = cv::mean(hsv)[1] / 255.0;
  }
  if (!im.sky.empty()) m[16] = cv::countNonZero(im.sky) / static_cast<double>(im.sky.total());
  // The trail's edge: how ragged it looks and how much crosses it.
  if (has_trail) {
    cv::Mat inner;
    cv::erode(im.trail, inner, cv::Mat::ones(3, 3, CV_8U), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    cv::Mat edge = im.trail & ~inner;
    // Not the picture's own frame.
    edge.row(0).setTo(0), edge.row(edge.rows - 1).setTo(0), edge.col(0).setTo(0), edge.col(edge.cols - 1).setTo(0);
    if (!im.sky.empty()) {
      cv::Mat near_sky;
      cv::dilate(im.sky, near_sky, Disc(2));
      edge &= ~near_sky;
    }
    const int edge_px = cv::countNonZero(edge);
    if (edge_px >= Px(40, width)) {
      cv::Mat blurred, edges;
      cv::GaussianBlur(grey, blurred, cv::Size(0, 0), std::max(0.5, width / 640.0));
      cv::Canny(blurred, edges, 40, 100);
      cv::Mat band;
      cv::dilate(edge, band, Disc(Px(6, width)));
      m[17] = cv::countNonZero(edges & band) / static_cast<double>(edge_px);
      cv::Mat near;
      cv::dilate(edge, near, Disc(Px(10, width)));
      cv::Mat core, far_border;
      cv::erode(im.trail, core, Disc(Px(10, width)));
      far_border = border & ~near;
      const cv::Mat in_band = near & im.trail, out_band = near & border;
      if (cv::countNonZero(core) > 20 && cv::countNonZero(far_border) > 20 && cv::countNonZero(in_band) > 0 &&
          cv::countNonZero(out_band) > 0) {
        const cv::Scalar ct = cv::mean(lab, core), cb = cv::mean(lab, far_border);
        int crossing = 0, total = 0;
        for (int y = 0; y < lab.rows; ++y) {
          const auto* p = lab.ptr<cv::Vec3f>(y);
          const auto* ib = in_band.ptr<std::uint8_t>(y);
          const auto* ob = out_band.ptr<std::uint8_t>(y);
          for (int x = 0; x < lab.cols; ++x) {
            if (!ib[x] && !ob[x]) continue;
            double dt = 0, db = 0;
            for (int k = 0; k < 3; ++k) {
              dt += (p[x][k] - ct[k]) * (p[x][k] - ct[k]);
              db += (p[x][k] - cb[k]) * (p[x][k] - cb[k]);
            }
            ++total;
            crossing += ib[x] ? db < dt : dt < db;
          }
        }
        m[18] = static_cast<double>(crossing) / total;
      }
    }
  }
  return m;
}

double Wasserstein1(std::vector<double> a, std::vector<double> b) {
  if (a.empty() || b.empty()) return kNaN;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  // Integrate |F_a - F_b| over the merged breakpoints.
  std::vector<double> xs = a;
  xs.insert(xs.end(), b.begin(), b.end());
  std::sort(xs.begin(), xs.end());
  double w = 0;
  size_t ia = 0, ib = 0;
  for (size_t k = 0; k + 1 < xs.size(); ++k) {
    while (ia < a.size() && a[ia] <= xs[k]) ++ia;
    while (ib < b.size() && b[ib] <= xs[k]) ++ib;
    const double fa = static_cast<double>(ia) / static_cast<double>(a.size());
    const double fb = static_cast<double>(ib) / static_cast<double>(b.size());
    w += std::abs(fa - fb) * (xs[k + 1] - xs[k]);
  }
  return w;
}

std::vector<MeasureComparison> CompareMeasures(const std::vector<std::vector<double>>& real,
                                               const std::vector<std::vector<double>>& synthetic) {
  const std::vector<MeasureInfo>& infos = RealismMeasures();
  std::vector<MeasureComparison> out;
  constexpr std::array<double, 5> kLevels{0.05, 0.25, 0.5, 0.75, 0.95};
  for (size_t k = 0; k < infos.size(); ++k) {
    std::vector<double> r, s;
    for (const auto& row : real)
      if (k < row.size() && std::isfinite(row[k])) r.push_back(row[k]);
    for (const auto& row : synthetic)
      if (k < row.size() && std::isfinite(row[k])) s.push_back(row[k]);
    MeasureComparison c;
    c.info = infos[k];
    c.real_n = static_cast<int>(r.size());
    c.synthetic_n = static_cast<int>(s.size());
    for (size_t q = 0; q < kLevels.size(); ++q) {
      c.real[q] = r.empty() ? kNaN : common::Quantile(r, kLevels[q]);
      c.synthetic[q] = s.empty() ? kNaN : common::Quantile(s, kLevels[q]);
    }
    c.w1 = Wasserstein1(r, s);
    double spread = r.empty() ? 0 : c.real[3] - c.real[1];
    if (!(spread > 0) && r.size() > 1) {
      const double mean = common::Mean(r);
      double ss = 0;
      for (double x : r) ss += (x - mean) * (x - mean);
      spread = std::sqrt(ss / static_cast<double>(r.size() - 1));
    }
    c.real_spread = spread > 0 ? spread : 1.0;
    c.distance = c.w1 / c.real_spread;
    c.median_in_real_band = !r.empty() && !s.empty() && c.synthetic[2] >= c.real[1] && c.synthetic[2] <= c.real[3];
    out.push_back(c);
  }
  return out;
}

std::vector<LabelledImage> ReadLabelledFolder(const std::string& dir, int width) {
  const fs::path rgb = fs::path(dir) / "rgb", masks = fs::path(dir) / "masks";
  if (!fs::is_directory(rgb) || !fs::is_directory(masks))
    throw InputError(dir + ": not a labelled image folder (it needs rgb/ and masks/, the Freiburg Forest layout)");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(rgb)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
    if (ext == ".jpg" || ext == ".jpeg" || ext == ".png") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(rgb.string() + ": no .jpg/.jpeg/.png images");
  std::vector<LabelledImage> out;
  for (const fs::path& file : files) {
    const fs::path mask_path = masks / (file.stem().string() + ".png");
    if (!fs::is_regular_file(mask_path))
      throw InputError(mask_path.string() + ": the mask of " + file.string() + " is missing");
    cv::Mat bgr = ReadImageFile(file, cv::IMREAD_COLOR);
    const cv::Mat labels = ReadImageFile(mask_path, cv::IMREAD_COLOR);
    if (labels.size() != bgr.size())
      throw InputError(mask_path.string() + ": mask size differs from its image " + file.string());
    LabelledImage im;
    im.name = file.filename().string();
    cv::inRange(labels, cv::Scalar(170, 170, 170), cv::Scalar(170, 170, 170), im.trail);
    cv::inRange(labels, cv::Scalar(255, 120, 0), cv::Scalar(255, 120, 0), im.sky);  // RGB 0,120,255
    const cv::Size size(width, std::max(1, static_cast<int>(std::lround(static_cast<double>(bgr.rows) * width / bgr.cols))));
    cv::resize(bgr, im.bgr, size, 0, 0, size.width < bgr.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
    cv::resize(im.trail, im.trail, size, 0, 0, cv::INTER_NEAREST);
    cv::resize(im.sky, im.sky, size, 0, 0, cv::INTER_NEAREST);
    out.push_back(std::move(im));
    common::ThrowIfInterrupted();
  }
  return out;
}

std::vector<LabelledImage> SampleScenarioFrames(const std::vector<std::string>& scenario_files,
                                                const FrameSampling& sampling, int width) {
  common::Require(sampling.worlds >= 0 && sampling.worlds <= 1000, "--worlds", sampling.worlds, "must be in [0, 1000]");
  common::Require(sampling.frames_per_world >= 1 && sampling.frames_per_world <= 1000, "--frames",
                  sampling.frames_per_world, "must be in [1, 1000]");
  common::Require(sampling.max_lateral_m >= 0 && sampling.max_lateral_m <= 2, "--lateral", sampling.max_lateral_m,
                  "must be in [0, 2]");
  common::Require(sampling.settle_frames >= 1 && sampling.settle_frames <= 200, "--settle", sampling.settle_frames,
                  "must be in [1, 200]");
  // Every file is read before anything renders.
  std::vector<specs::Scenario> files;
  for (const std::string& path : scenario_files) files.push_back(scenario::LoadScenario(path));
  std::vector<LabelledImage> out;
  for (size_t f = 0; f < files.size(); ++f) {
    const int worlds = sampling.worlds > 0 ? sampling.worlds : files[f].population.worlds;
    for (int w = 0; w < worlds; ++w) {
      const std::uint64_t seed = files[f].population.first_seed + static_cast<std::uint64_t>(w);
      // World w as the suite makes it: the file with its seeds set.
      const specs::Scenario sc = scenario::LoadPopulationWorld(scenario_files[f], seed);
      const worlds::World world = worlds::World::Generate(sc.world);
      render::Renderer renderer(world, sc.light);
      common::Rng rng(common::StreamSeed(seed, "realism/places"));
      const double first = std::min(5.0, 0.5 * world.trail().length());
      const double last = std::max(first, world.trail().length() - 5.0);
      for (int k = 0; k < sampling.frames_per_world; ++k) {
        const double s = sampling.frames_per_world == 1
                             ? 0.5 * (first + last)
                             : first + (last - first) * k / (sampling.frames_per_world - 1.0);
        const double lateral = sampling.max_lateral_m * (2 * rng.Uniform() - 1);
        const Eigen::Isometry3d X_WV = sensors::StandingPose(world, s, lateral);
        renderer.SetRobotPose(X_WV);
        renderer.SetHeadlightPose(X_WV);
        const sensors::SettledView v = sensors::SettledForwardView(renderer, sc, X_WV, sampling.settle_frames);
        LabelledImage im;
        char at[32];
        std::snprintf(at, sizeof at, " s=%.1f", s);
        im.name = sc.name + at;
        const cv::Size size(width, std::max(1, static_cast<int>(std::lround(static_cast<double>(v.picture.rows) * width /
                                                                            v.picture.cols))));
        const int interpolation = size.width < v.picture.cols ? cv::INTER_AREA : cv::INTER_LINEAR;
        cv::resize(v.picture, im.bgr, size, 0, 0, interpolation);
        cv::resize(v.view.trail_mask, im.trail, size, 0, 0, cv::INTER_NEAREST);
        cv::Mat sky = v.view.depth <= 0;
        cv::resize(sky, im.sky, size, 0, 0, cv::INTER_NEAREST);
        out.push_back(std::move(im));
        common::ThrowIfInterrupted();
      }
    }
  }
  return out;
}

namespace {

std::vector<std::vector<double>> MeasureAll(const std::vector<LabelledImage>& images, const RealismOptions& o) {
  tracker::TriangleTrackerOptions to;
  to.single_image_iterations = o.iterations;
  to.seed = o.seed;
  tracker::TriangleTracker tracker(to);
  std::vector<std::vector<double>> rows;
  for (const LabelledImage& im : images) {
    rows.push_back(MeasureImage(im, tracker));
    common::ThrowIfInterrupted();
  }
  return rows;
}

nlohmann::json NumberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json Percentiles(const std::array<double, 5>& p) {
  return {{"p05", NumberOrNull(p[0])}, {"p25", NumberOrNull(p[1])}, {"p50", NumberOrNull(p[2])},
          {"p75", NumberOrNull(p[3])}, {"p95", NumberOrNull(p[4])}};
}

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "&ndash;";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// A measure's two empirical distribution functions.
std::string CdfSvg(const MeasureComparison& c, const std::vector<std::vector<double>>& real,
                   const std::vector<std::vector<double>>& synthetic, size_t k) {
  report::Plot plot;
  plot.title = c.info.name + " (distance " + Fixed(c.distance, 2) + ")";
  plot.x_label = c.info.name + (c.info.unit.empty() ? "" : " (" + c.info.unit + ")");
  plot.y_label = "fraction of images at or below";
  plot.width = 420;
  plot.height = 300;
  auto series = [&](const std::string& label, const std::vector<std::vector<double>>& rows) {
    std::vector<double> v;
    for (const auto& row : rows)
      if (std::isfinite(row[k])) v.push_back(row[k]);
    std::sort(v.begin(), v.end());
    report::PlotSeries s;
    s.label = label + " (" + std::to_string(v.size()) + ")";
    for (size_t i = 0; i < v.size(); ++i) {
      s.x.push_back(v[i]);
      s.y.push_back(static_cast<double>(i) / static_cast<double>(v.size()));
      s.x.push_back(v[i]);
      s.y.push_back(static_cast<double>(i + 1) / static_cast<double>(v.size()));
    }
    return s;
  };
  plot.series.push_back(series("photographs", real));
  plot.series.push_back(series("the bed", synthetic));
  if (plot.series[0].x.empty() || plot.series[1].x.empty()) return "";
  return report::PlotSvg(plot);
}

// Every `shown`-th image of a set, evenly through it, as a PNG with its
// trail edge drawn; their file names.
std::vector<std::string> WriteSamples(const std::vector<LabelledImage>& images, int shown, const fs::path& dir,
                                      const std::string& prefix) {
  std::vector<std::string> names;
  const int n = std::min<int>(shown, static_cast<int>(images.size()));
  for (int i = 0; i < n; ++i) {
    const LabelledImage& im = images[static_cast<size_t>(i) * images.size() / static_cast<size_t>(n)];
    cv::Mat picture = im.bgr.clone();
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(im.trail.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(picture, contours, -1, cv::Scalar(255, 0, 255), 1);
    const std::string name = prefix + std::to_string(i) + ".png";
    WriteImage(dir / name, picture);
    names.push_back(name);
  }
  return names;
}

}  // namespace

RealismResult RunRealism(const RealismOptions& o) {
  common::Require(o.width >= 64 && o.width <= 2048, "--width", o.width, "must be in [64, 2048]");
  common::Require(o.shown >= 0 && o.shown <= 100, "--shown", o.shown, "must be in [0, 100]");
  common::Require(o.iterations >= 1 && o.iterations <= 100000, "--iterations", o.iterations, "must be in [1, 100000]");
  if (o.scenarios.empty() == o.synthetic_dir.empty())
    throw InputError("give either scenario files or --frames DIR for the bed's side, not both or neither");
  if (o.out_dir.empty()) throw InputError("--out is required");
  common::RequireReplaceable(o.out_dir, "realism");
  const std::vector<LabelledImage> real = ReadLabelledFolder(o.real_dir, o.width);
  const std::vector<LabelledImage> synthetic = o.synthetic_dir.empty()
                                                   ? SampleScenarioFrames(o.scenarios, o.sampling, o.width)
                                                   : ReadLabelledFolder(o.synthetic_dir, o.width);
  const auto real_rows = MeasureAll(real, o), synthetic_rows = MeasureAll(synthetic, o);
  RealismResult result;
  result.measures = CompareMeasures(real_rows, synthetic_rows);
  result.real_images = static_cast<int>(real.size());
  result.synthetic_images = static_cast<int>(synthetic.size());

  common::OutputFolder folder(o.out_dir, "realism");
  const fs::path out = folder.path();
  // realism.json
  nlohmann::json measures = nlohmann::json::array();
  int inside = 0, defined = 0;
  std::vector<double> distances;
  for (const MeasureComparison& c : result.measures) {
    measures.push_back({{"name", c.info.name},
                        {"unit", c.info.unit},
                        {"what", c.info.what},
                        {"real", {{"images", c.real_n}, {"percentiles", Percentiles(c.real)}}},
                        {"synthetic", {{"images", c.synthetic_n}, {"percentiles", Percentiles(c.synthetic)}}},
                        {"wasserstein1", NumberOrNull(c.w1)},
                        {"real_spread", c.real_spread},
                        {"distance", NumberOrNull(c.distance)},
                        {"median_in_real_band", c.median_in_real_band}});
    if (std::isfinite(c.distance)) {
      ++defined;
      inside += c.median_in_real_band;
      distances.push_back(c.distance);
    }
  }
  nlohmann::json synthetic_side = {{"images", result.synthetic_images}};
  if (o.synthetic_dir.empty()) {
    synthetic_side["scenarios"] = o.scenarios;
    synthetic_side["worlds"] = o.sampling.worlds;
    synthetic_side["frames_per_world"] = o.sampling.frames_per_world;
    synthetic_side["max_lateral_m"] = o.sampling.max_lateral_m;
    synthetic_side["settle_frames"] = o.sampling.settle_frames;
  } else {
    synthetic_side["folder"] = o.synthetic_dir;
  }
  common::WriteFileAtomically(
      out / "realism.json",
      common::JsonText({{"real", {{"folder", o.real_dir}, {"images", result.real_images}}},
                        {"synthetic", synthetic_side},
                        {"width", o.width},
                        {"tracker", {{"iterations", o.iterations}, {"seed", o.seed}}},
                        {"distance", "wasserstein1 / real interquartile range"},
                        {"summary",
                         {{"median_distance", NumberOrNull(distances.empty() ? kNaN : common::Median(distances))},
                          {"medians_in_real_band", inside},
                          {"measures", defined}}},
                        {"measures", measures}}));
  // images.csv: every image's measures.
  {
    std::ostringstream csv;
    csv.precision(6);
    csv << "set,image";
    for (const MeasureInfo& m : RealismMeasures()) csv << ',' << m.name;
    csv << '\n';
    auto rows = [&csv](const char* set, const std::vector<LabelledImage>& images,
                       const std::vector<std::vector<double>>& values) {
      for (size_t i = 0; i < images.size(); ++i) {
        csv << set << ",\"" << images[i].name << '"';
        for (double v : values[i]) {
          csv << ',';
          if (std::isfinite(v)) csv << v;
        }
        csv << '\n';
      }
    };
    rows("real", real, real_rows);
    rows("synthetic", synthetic, synthetic_rows);
    common::WriteFileAtomically(out / "images.csv", csv.str());
  }
  // realism.html
  fs::create_directories(out / "samples");
  const auto real_samples = WriteSamples(real, o.shown, out / "samples", "real_");
  const auto synthetic_samples = WriteSamples(synthetic, o.shown, out / "samples", "bed_");
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>trailbed realism</title>\n"
       "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;margin-bottom:1em}"
       "td,th{border:1px solid #bbb;padding:3px 7px;text-align:right}td:first-child{text-align:left}"
       ".in{background:#d9f2d9}.out{background:#f8e0c8}img{margin:2px;border:1px solid #888}</style>\n</head>\n<body>\n";
  h << "<h1>trailbed realism</h1>\n<p>" << result.real_images << " photographs (<code>"
    << report::markup::Escape(o.real_dir) << "</code>) against " << result.synthetic_images
    << " of the bed's frames, each at " << o.width
    << " pixels across. Distance: the Wasserstein-1 distance of the two distributions over the photographs' "
       "interquartile range. Green: the bed's median inside the photographs' 25&ndash;75 % band.</p>\n";
  h << "<table>\n<tr><th>measure</th><th>photographs 25 / 50 / 75 %</th><th>the bed 25 / 50 / 75 %</th>"
       "<th>images</th><th>distance</th></tr>\n";
  for (const MeasureComparison& c : result.measures)
    h << "<tr class=\"" << (c.median_in_real_band ? "in" : "out") << "\"><td title=\""
      << report::markup::Escape(c.info.what) << "\">" << report::markup::Escape(c.info.name)
      << (c.info.unit.empty() ? "" : " (" + report::markup::Escape(c.info.unit) + ")") << "</td><td>"
      << Fixed(c.real[1], 3) << " / " << Fixed(c.real[2], 3) << " / " << Fixed(c.real[3], 3) << "</td><td>"
      << Fixed(c.synthetic[1], 3) << " / " << Fixed(c.synthetic[2], 3) << " / " << Fixed(c.synthetic[3], 3)
      << "</td><td>" << c.real_n << " / " << c.synthetic_n << "</td><td>" << Fixed(c.distance, 2) << "</td></tr>\n";
  h << "</table>\n<h2>Photographs</h2>\n<div>";
  for (const std::string& s : real_samples) h << "<img src=\"samples/" << s << "\" alt=\"" << s << "\">";
  h << "</div>\n<h2>The bed's frames</h2>\n<div>";
  for (const std::string& s : synthetic_samples) h << "<img src=\"samples/" << s << "\" alt=\"" << s << "\">";
  h << "</div>\n<h2>Each measure</h2>\n<div>";
  for (size_t k = 0; k < result.measures.size(); ++k)
    h << CdfSvg(result.measures[k], real_rows, synthetic_rows, k);
  h << "</div>\n</body>\n</html>\n";
  common::WriteFileAtomically(out / "realism.html", h.str());
  folder.Commit();
  return result;
}

std::string RealismText(const RealismResult& r) {
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof line, "%-22s %28s %28s %9s\n", "measure", "photographs 25/50/75 %", "the bed 25/50/75 %",
                "distance");
  o << line;
  for (const MeasureComparison& c : r.measures) {
    std::snprintf(line, sizeof line, "%-22s %9.3g %9.3g %9.3g %9.3g %9.3g %9.3g %9.2f%s\n", c.info.name.c_str(),
                  c.real[1], c.real[2], c.real[3], c.synthetic[1], c.synthetic[2], c.synthetic[3], c.distance,
                  c.median_in_real_band ? "  in band" : "");
    o << line;
  }
  std::snprintf(line, sizeof line, "%d photographs, %d frames of the bed\n", r.real_images, r.synthetic_images);
  o << line;
  return o.str();
}

}  // namespace trail::loop
