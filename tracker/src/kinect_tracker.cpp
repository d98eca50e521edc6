#include "trail/tracker/kinect_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <opencv2/imgproc.hpp>

#include "arc_regions.hpp"
#include "select_nth.hpp"
#include "trail/common/validation.hpp"

namespace trail::tracker {
namespace {

using common::Require;

// Median absolute deviation of v (reordered): median |v - median(v)|, each
// median the upper one of an even count.
float Mad(std::vector<float>& v) {
  const int n = static_cast<int>(v.size());
  const float m = SelectNth(v.data(), n, n / 2);
  for (float& x : v) x = std::abs(x - m);
  return SelectNth(v.data(), n, n / 2);
}

// 0 below lo, 1 above hi, linear between.
double Ramp(double x, double lo, double hi) { return std::clamp((x - lo) / (hi - lo), 0.0, 1.0); }

}  // namespace

void KinectMapOptions::Validate() const {
  Require(cell_m >= 0.02 && cell_m <= 1, "cell_m", cell_m, "must be in [0.02, 1]");
  Require(x_max_m <= 20, "x_max_m", x_max_m, "must be at most 20");
  Require(std::isfinite(x_min_m) && x_min_m < x_max_m, "x_min_m", x_min_m, "must be below map.x_max_m");
  Require(y_max_m > 0 && y_max_m <= 20, "y_max_m", y_max_m, "must be in (0, 20]");
  Require(processing_size.width >= 16 && processing_size.height >= 12, "processing_size", processing_size.width,
          "must be at least 16x12");
  Require(height_window_m >= cell_m && height_window_m <= 3, "height_window_m", height_window_m,
          "must be in [map.cell_m, 3]");
  Require(normal_window_m >= cell_m && normal_window_m <= 3, "normal_window_m", normal_window_m,
          "must be in [map.cell_m, 3]");
  Require(normal_neighbours >= 3 && normal_neighbours <= 200, "normal_neighbours", normal_neighbours,
          "must be in [3, 200]");
  if (normal_search != "window" && normal_search != "pcl")
    throw common::ValidationError("normal_search", "'" + normal_search + "'", "must be one of: window, pcl");
  Require(normal_window_px >= 3 && normal_window_px <= 31 && normal_window_px % 2 == 1, "normal_window_px",
          normal_window_px, "must be odd, in [3, 31]");
  Require(normal_window_px * normal_window_px >= normal_neighbours, "normal_window_px", normal_window_px,
          "squared must hold map.normal_neighbours");
  Require(min_window_points >= 1, "min_window_points", min_window_points, "must be >= 1");
  Require(max_height_m > 0 && max_height_m <= 10, "max_height_m", max_height_m, "must be in (0, 10]");
  Require(threads >= 1 && threads <= 64, "threads", threads, "must be in [1, 64]");
  Require(bright_level >= 1 && bright_level <= 255, "bright_level", bright_level, "must be in [1, 255]");
  Require(dark_level >= 0 && dark_level < bright_level, "dark_level", dark_level,
          "must be in [0, map.bright_level)");
}

void CueWeightingOptions::Validate() const {
  Require(depth_high > 0 && depth_high <= 1, "depth_high", depth_high, "must be in (0, 1]");
  Require(depth_low >= 0 && depth_low < depth_high, "depth_low", depth_low,
          "must be in [0, weighting.depth_high)");
  Require(exposed_high > 0 && exposed_high <= 1, "exposed_high", exposed_high, "must be in (0, 1]");
  Require(exposed_low >= 0 && exposed_low < exposed_high, "exposed_low", exposed_low,
          "must be in [0, weighting.exposed_high)");
}

void KinectTrackerOptions::Validate() const {
  Require(particles >= 1 && particles <= 100000, "particles", particles, "must be in [1, 100000]");
  Require(d_max > 0 && d_max <= 20, "d_max", d_max, "must be in (0, 20] m");
  Require(d_min >= 0 && d_min < d_max, "d_min", d_min, "must be in [0, d_max)");
  Require(neighbour_width_factor > 0 && neighbour_width_factor <= 3, "neighbour_width_factor", neighbour_width_factor,
          "must be in (0, 3]");
  common::Within("limits", [&] { limits.Validate(); });
  Require(limits.kappa_max * d_max < 3.0, "limits.kappa_max", limits.kappa_max, "times d_max must be below 3 rad");
  for (int i = 0; i < 4; ++i) Require(diffusion[i] >= 0, "diffusion", diffusion[i], "must be >= 0");
  Require(reinit_fraction >= 0 && reinit_fraction <= 1, "reinit_fraction", reinit_fraction, "must be in [0, 1]");
  Require(homogeneity_weight >= 0 && homogeneity_weight <= 1, "homogeneity_weight", homogeneity_weight,
          "must be in [0, 1]");
  Require(height_weight >= 0 && height_weight <= 10, "height_weight", height_weight, "must be in [0, 10]");
  Require(normal_weight >= 0 && normal_weight <= 10, "normal_weight", normal_weight, "must be in [0, 10]");
  Require(height_weight + normal_weight > 0, "height_weight", height_weight, "plus normal_weight must be above 0");
  Require(height_scale_m > 0 && height_scale_m <= 1, "height_scale_m", height_scale_m, "must be in (0, 1]");
  Require(normal_scale > 0 && normal_scale <= 1, "normal_scale", normal_scale, "must be in (0, 1]");
  Require(appearance_weight >= 0 && appearance_weight <= 10, "appearance_weight", appearance_weight, "must be in [0, 10]");
  Require(structure_weight >= 0 && structure_weight <= 10, "structure_weight", structure_weight, "must be in [0, 10]");
  Require(appearance_weight + structure_weight > 0, "appearance_weight", appearance_weight,
          "plus structure_weight must be above 0");
  common::Within("weighting", [&] { weighting.Validate(); });
  Require(weight_exponent >= 1 && weight_exponent <= 64, "weight_exponent", weight_exponent, "must be in [1, 64]");
  Require(min_region_cells >= 1, "min_region_cells", min_region_cells, "must be >= 1");
  Require(min_visible_fraction >= 0 && min_visible_fraction <= 1, "min_visible_fraction", min_visible_fraction,
          "must be in [0, 1]");
  Require(confidence_threshold >= 0 && confidence_threshold <= 1, "confidence_threshold", confidence_threshold,
          "must be in [0, 1]");
  common::Within("textons", [&] { textons.Validate(); });
  common::Within("map", [&] { map.Validate(); });
}

CueWeights WeighCues(double valid_depth_fraction, double well_exposed_fraction, const CueWeightingOptions& o) {
  // The Kinect paper III: "Thresholds on the number of 'good' depth pixels in an
  // image vs. the number of well-exposed ... RGB pixels may be used as
  // absolute bounds, but there is still a light range in between where the
  // relative efficacy of these cues must be estimated": the ramps are the
  // bounds, the fractions themselves the estimate in between.
  const double s = Ramp(valid_depth_fraction, o.depth_low, o.depth_high) * valid_depth_fraction;
  const double a = Ramp(well_exposed_fraction, o.exposed_low, o.exposed_high) * well_exposed_fraction;
  if (s + a <= 0) return {};
  return {a / (s + a), s / (s + a)};
}

KinectTracker::KinectTracker(std::vector<PinholeCamera> cameras, KinectTrackerOptions options)
    : options_((options.Validate(), options)),
      cameras_(std::move(cameras)),
      textonizer_(options.textons),
      rng_(options.seed) {
  if (cameras_.empty()) throw std::invalid_argument("KinectTracker: needs at least one camera");
  const KinectMapOptions& m = options_.map;
  maps_.cell_m = m.cell_m;
  maps_.cols = static_cast<int>(std::ceil(2 * m.y_max_m / m.cell_m - 1e-9));
  maps_.rows = static_cast<int>(std::ceil((m.x_max_m - m.x_min_m) / m.cell_m - 1e-9));
  maps_.x_min_m = m.x_min_m;
  maps_.y_min_m = -m.y_max_m;
  const cv::Size size = m.processing_size;
  std::vector<std::uint8_t> seen(static_cast<size_t>(maps_.cols) * maps_.rows, 0);
  for (const PinholeCamera& c : cameras_) {
    const double sx = static_cast<double>(c.width) / size.width, sy = static_cast<double>(c.height) / size.height;
    const Eigen::Matrix3d R = c.X_VC.linear();
    const Eigen::Vector3d o = c.X_VC.translation();
    std::vector<Eigen::Vector3f> rays(static_cast<size_t>(size.area()));
    std::vector<int> cells(rays.size(), -1);
    for (int v = 0; v < size.height; ++v)
      for (int u = 0; u < size.width; ++u) {
        // The processing pixel's centre in the camera's own pixels.
        // The ray of the camera pixel the processing pixel's depth is taken
        // from (the one its centre falls in; depth is sampled, not averaged).
        const Eigen::Vector3d ray = c.Ray({std::floor(sx * (u + 0.5)), std::floor(sy * (v + 0.5))});
        const Eigen::Vector3d r = R * (ray / ray.z());
        const size_t i = static_cast<size_t>(v) * size.width + u;
        rays[i] = r.cast<float>();
        if (r.z() > -1e-6) continue;
        const Eigen::Vector3d g = o - o.z() / r.z() * r;
        const int row = static_cast<int>(std::floor((g.x() - maps_.x_min_m) / m.cell_m));
        const int col = static_cast<int>(std::floor((g.y() - maps_.y_min_m) / m.cell_m));
        if (row < 0 || row >= maps_.rows || col < 0 || col >= maps_.cols) continue;
        cells[i] = row * maps_.cols + col;
        seen[static_cast<size_t>(cells[i])] = 1;
      }
    rays_.push_back(std::move(rays));
    ground_cell_.push_back(std::move(cells));
  }
  for (int cell = 0; cell < maps_.cols * maps_.rows; ++cell)
    if (seen[static_cast<size_t>(cell)]) {
      const int row = cell / maps_.cols, col = cell % maps_.cols;
      ground_cells_.push_back({static_cast<float>(maps_.x_min_m + (row + 0.5) * m.cell_m),
                               static_cast<float>(maps_.y_min_m + (col + 0.5) * m.cell_m), cell});
    }
}

void KinectTracker::Reset() {
  particles_.clear();
  particle_weights_.clear();
  textonizer_.Reset();
}

void KinectTracker::Prepare(const std::vector<KinectImage>& frames) {
  if (frames.size() != cameras_.size())
    throw std::invalid_argument("KinectTracker: " + std::to_string(frames.size()) + " frames for " +
                                std::to_string(cameras_.size()) + " cameras");
  const KinectMapOptions& m = options_.map;
  const cv::Size size = m.processing_size;
  const int cols = maps_.cols, rows = maps_.rows, cells = cols * rows;
  KinectMaps& maps = maps_;
  maps.colour_cells.clear();
  maps.labels.clear();
  maps.structure_cells.clear();
  maps.height_mad.clear();
  maps.normal_mad.clear();
  maps.points.clear();
  maps.point_labels.clear();
  maps.label_count = textonizer_.label_count();

  // Every pixel's place in V: through its depth where it has one, else
  // where its ray meets the ground plane (the Kinect paper, II-C: "by assuming that
  // all pixels lie on the ground plane ... we can simply intersect pixel
  // rays with the ground plane"). Pixels that land outside the map are
  // left out of the clustering too.
  struct Placed {
    int cell;
    int point;  // index in maps.points, -1 without depth
  };
  std::vector<Placed> placed;
  std::vector<cv::Vec3b> colours;
  std::vector<int> first_of_camera;
  // Each camera's depth points as an organised cloud (NaN: none), and the
  // index in maps.points of each, for the normals.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<std::vector<Eigen::Vector3f>> grids(frames.size());
  std::vector<std::vector<int>> grid_points(frames.size());
  long valid = 0, exposed = 0, pixels = 0;
  for (size_t c = 0; c < frames.size(); ++c) {
    const KinectImage& f = frames[c];
    if (f.bgr.empty() || f.bgr.type() != CV_8UC3)
      throw std::invalid_argument("KinectTracker: camera " + std::to_string(c) + " needs an 8-bit BGR picture");
    if (f.depth.empty() || f.depth.type() != CV_32F)
      throw std::invalid_argument("KinectTracker: camera " + std::to_string(c) + " needs a CV_32F depth image");
    cv::Mat bgr, depth(size, CV_32F);
    cv::resize(f.bgr, bgr, size, 0, 0, cv::INTER_AREA);
    // Depth sampled, not averaged: a mean would blend missing depth (0) and
    // surfaces at different ranges into points that are on neither. Each
    // processing pixel takes the camera pixel its centre falls in.
    const double sx = static_cast<double>(f.depth.cols) / size.width, sy = static_cast<double>(f.depth.rows) / size.height;
    for (int v = 0; v < size.height; ++v)
      for (int u = 0; u < size.width; ++u)
        depth.at<float>(v, u) = f.depth.at<float>(static_cast<int>(sy * (v + 0.5)), static_cast<int>(sx * (u + 0.5)));
    const Eigen::Vector3f o = cameras_[c].X_VC.translation().cast<float>();
    first_of_camera.push_back(static_cast<int>(colours.size()));
    grids[c].assign(static_cast<size_t>(size.area()), Eigen::Vector3f::Constant(nan));
    grid_points[c].assign(static_cast<size_t>(size.area()), -1);
    for (int v = 0; v < size.height; ++v) {
      const auto* px = bgr.ptr<cv::Vec3b>(v);
      const auto* z = depth.ptr<float>(v);
      for (int u = 0; u < size.width; ++u) {
        const size_t i = static_cast<size_t>(v) * size.width + u;
        ++pixels;
        // Under-exposed by its luma (BT.601; a dark picture's colour noise
        // lifts single channels, not the mean), over-exposed by any
        // clipped channel.
        const int brightest = std::max({px[u][0], px[u][1], px[u][2]});
        const int luma = (29 * px[u][0] + 150 * px[u][1] + 77 * px[u][2]) >> 8;
        exposed += luma > m.dark_level && brightest < m.bright_level;
        int cell = ground_cell_[c][i];
        int point = -1;
        if (z[u] > 0 && std::isfinite(z[u])) {
          ++valid;
          const Eigen::Vector3f p = o + z[u] * rays_[c][i];
          const int row = static_cast<int>(std::floor((p.x() - maps.x_min_m) / m.cell_m));
          const int col = static_cast<int>(std::floor((p.y() - maps.y_min_m) / m.cell_m));
          cell = row >= 0 && row < rows && col >= 0 && col < cols ? row * cols + col : -1;
          if (cell >= 0 && p.z() <= m.max_height_m) {
            point = static_cast<int>(maps.points.size());
            maps.points.push_back(p);
            grids[c][i] = p;
            grid_points[c][i] = point;
          }
        }
        if (cell < 0) continue;
        placed.push_back({cell, point});
        colours.push_back(px[u]);
      }
    }
  }
  maps.valid_depth_fraction = pixels > 0 ? static_cast<double>(valid) / static_cast<double>(pixels) : 0.0;
  maps.well_exposed_fraction = pixels > 0 ? static_cast<double>(exposed) / static_cast<double>(pixels) : 0.0;
  weights_ = options_.automatic_weighting
                 ? WeighCues(maps.valid_depth_fraction, maps.well_exposed_fraction, options_.weighting)
                 : CueWeights{1.0, 1.0};

  // Colour: both pictures' pixels clustered together (the Kinect paper, II-C: "a
  // small set of exemplar colors for both Kinect RGB images jointly (after
  // post-processing to try to match their separate exposures)"). The
  // exposures are matched where the cameras see the same ground: for the
  // map cells both see, the mean lightness of each camera's pixels there
  // gives their exposure ratio (an exposure gain g scales L + 16 by g^(1/3)
  // above CIE L's linear toe), and each camera's L + 16 is scaled to the
  // cameras' geometric mean. Too few shared cells: whole pictures' means.
  std::vector<std::uint8_t> pixel_labels;
  if (!colours.empty()) {
    cv::Mat row(1, static_cast<int>(colours.size()), CV_8UC3, colours.data());
    LabImage lab = ToLab(row, options_.textons);
    first_of_camera.push_back(static_cast<int>(colours.size()));
    const auto* l = lab.lab.ptr<cv::Vec3f>(0);
    const auto* sat = lab.saturation.ptr<std::uint8_t>(0);
    const size_t n_cameras = first_of_camera.size() - 1;
    if (n_cameras > 1) {
      // Per camera and cell: sum of L + 16 and count of unsaturated pixels.
      std::vector<std::vector<double>> cell_sum(n_cameras, std::vector<double>(static_cast<size_t>(cells), 0.0));
      std::vector<std::vector<int>> cell_n(n_cameras, std::vector<int>(static_cast<size_t>(cells), 0));
      std::vector<double> whole(n_cameras, 0.0);
      std::vector<long> whole_n(n_cameras, 0);
      for (size_t c = 0; c < n_cameras; ++c)
        for (int i = first_of_camera[c]; i < first_of_camera[c + 1]; ++i) {
          if (sat[i] != 0) continue;
          const auto cell = static_cast<size_t>(placed[static_cast<size_t>(i)].cell);
          cell_sum[c][cell] += l[i][0] + 16.0;
          ++cell_n[c][cell];
          whole[c] += l[i][0] + 16.0;
          ++whole_n[c];
        }
      // Each camera's level against camera 0's, on the cells both see
      // (3 pixels each at least), else on the whole pictures.
      constexpr int kMinPixels = 3, kMinCells = 10;
      std::vector<double> log_ratio(n_cameras, 0.0);
      for (size_t c = 1; c < n_cameras; ++c) {
        double mine = 0, reference = 0;
        int shared = 0;
        for (size_t cell = 0; cell < static_cast<size_t>(cells); ++cell)
          if (cell_n[c][cell] >= kMinPixels && cell_n[0][cell] >= kMinPixels) {
            mine += cell_sum[c][cell] / cell_n[c][cell];
            reference += cell_sum[0][cell] / cell_n[0][cell];
            ++shared;
          }
        if (shared < kMinCells) {
          mine = whole_n[c] > 0 ? whole[c] / static_cast<double>(whole_n[c]) : 0.0;
          reference = whole_n[0] > 0 ? whole[0] / static_cast<double>(whole_n[0]) : 0.0;
        }
        if (mine > 0 && reference > 0) log_ratio[c] = std::log(mine / reference);
      }
      double mean_log = 0;
      for (double r : log_ratio) mean_log += r / static_cast<double>(n_cameras);
      auto* lw = lab.lab.ptr<cv::Vec3f>(0);
      for (size_t c = 0; c < n_cameras; ++c) {
        const auto gain = static_cast<float>(std::exp(mean_log - log_ratio[c]));
        for (int i = first_of_camera[c]; i < first_of_camera[c + 1]; ++i)
          lw[i][0] = std::clamp((lw[i][0] + 16.0f) * gain - 16.0f, 0.0f, 100.0f);
      }
    }
    const cv::Mat labels = textonizer_.Label(lab, Cue::kLab);
    pixel_labels.assign(labels.ptr<std::uint8_t>(0), labels.ptr<std::uint8_t>(0) + colours.size());
  }

  // The label map: each cell's mode label (the Kinect paper, Fig. 4b).
  const int bins = maps.label_count;
  std::vector<int> histogram(static_cast<size_t>(cells) * bins, 0);
  maps.point_labels.assign(maps.points.size(), 0);
  for (size_t i = 0; i < placed.size(); ++i) {
    ++histogram[static_cast<size_t>(placed[i].cell) * bins + pixel_labels[i]];
    if (placed[i].point >= 0) maps.point_labels[static_cast<size_t>(placed[i].point)] = pixel_labels[i];
  }
  for (int cell = 0; cell < cells; ++cell) {
    const int* h = &histogram[static_cast<size_t>(cell) * bins];
    const int mode = static_cast<int>(std::max_element(h, h + bins) - h);
    if (h[mode] == 0) continue;
    const int row = cell / cols, col = cell % cols;
    maps.colour_cells.push_back({static_cast<float>(maps.x_min_m + (row + 0.5) * m.cell_m),
                                 static_cast<float>(maps.y_min_m + (col + 0.5) * m.cell_m), cell});
    maps.labels.push_back(static_cast<std::uint8_t>(mode));
  }

  // Structure, from the depth points alone: the points bucketed by cell,
  // then for each cell the median absolute deviation of their heights over
  // the height window and of their normals' vertical component over the
  // normal window (the Kinect paper, II-D).
  std::vector<int> start(static_cast<size_t>(cells) + 1, 0);
  std::vector<int> cell_of(maps.points.size());
  for (size_t i = 0; i < maps.points.size(); ++i) {
    const Eigen::Vector3f& p = maps.points[i];
    const int row = static_cast<int>(std::floor((p.x() - maps.x_min_m) / m.cell_m));
    const int col = static_cast<int>(std::floor((p.y() - maps.y_min_m) / m.cell_m));
    cell_of[i] = row * cols + col;
    ++start[static_cast<size_t>(cell_of[i]) + 1];
  }
  for (int cell = 0; cell < cells; ++cell) start[static_cast<size_t>(cell) + 1] += start[static_cast<size_t>(cell)];
  std::vector<int> order(maps.points.size());
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < maps.points.size(); ++i) order[static_cast<size_t>(fill[static_cast<size_t>(cell_of[i])]++)] = static_cast<int>(i);
  }
  const int height_reach = std::max(0, static_cast<int>(std::lround(0.5 * m.height_window_m / m.cell_m - 0.5)));
  const int normal_reach = std::max(0, static_cast<int>(std::lround(0.5 * m.normal_window_m / m.cell_m - 0.5)));
  // Each cell gives a window at most kCellSample of its points (evenly
  // spread through its list), so that the dense cells near the cameras do
  // not outweigh a window's farther cells, nor take the time.
  constexpr int kCellSample = 16;
  auto sampled = [&](int cell, int t) {
    const int first = start[static_cast<size_t>(cell)], count = start[static_cast<size_t>(cell) + 1] - first;
    return order[static_cast<size_t>(first + t * count / std::min(count, kCellSample))];
  };
  // The normals of the points a window samples, and only those (each
  // depends on its own neighbourhood alone, so the rest need not be
  // found: about a third of the points near the cameras).
  std::vector<float> vertical(maps.points.size(), 0.0f);
  {
    std::vector<std::uint8_t> needed(maps.points.size(), 0);
    for (int cell = 0; cell < cells; ++cell) {
      const int take = std::min(start[static_cast<size_t>(cell) + 1] - start[static_cast<size_t>(cell)], kCellSample);
      for (int t = 0; t < take; ++t) needed[static_cast<size_t>(sampled(cell, t))] = 1;
    }
    for (size_t c = 0; c < grids.size(); ++c) {
      std::vector<std::uint8_t> wanted(grid_points[c].size(), 0);
      for (size_t i = 0; i < wanted.size(); ++i)
        wanted[i] = grid_points[c][i] >= 0 && needed[static_cast<size_t>(grid_points[c][i])];
      const std::vector<float> v =
          m.normal_search == "pcl"
              ? OrganizedNormalVerticals(grids[c], size.width, size.height, m.normal_neighbours, m.threads)
              : WindowNormalVerticals(grids[c], size.width, size.height, m.normal_neighbours, m.normal_window_px / 2,
                                      m.threads, &wanted);
      for (size_t i = 0; i < v.size(); ++i)
        if (wanted[i]) vertical[static_cast<size_t>(grid_points[c][i])] = v[i];
    }
  }
  // Each cell's sampled heights and verticals, side by side in cell order.
  std::vector<int> sample_start(static_cast<size_t>(cells) + 1, 0);
  for (int cell = 0; cell < cells; ++cell)
    sample_start[static_cast<size_t>(cell) + 1] =
        sample_start[static_cast<size_t>(cell)] +
        std::min(start[static_cast<size_t>(cell) + 1] - start[static_cast<size_t>(cell)], kCellSample);
  std::vector<float> sample_height(static_cast<size_t>(sample_start.back())), sample_vertical(sample_height.size());
  for (int cell = 0; cell < cells; ++cell)
    for (int t = 0, o = sample_start[static_cast<size_t>(cell)]; o < sample_start[static_cast<size_t>(cell) + 1]; ++t, ++o) {
      const auto i = static_cast<size_t>(sampled(cell, t));
      sample_height[static_cast<size_t>(o)] = maps.points[i].z();
      sample_vertical[static_cast<size_t>(o)] = vertical[i];
    }
  std::vector<float> height_mad(static_cast<size_t>(cells), -1.0f), normal_mad(static_cast<size_t>(cells), -1.0f);
  auto band = [&](int row0, int row1) {
    std::vector<float> heights, verticals;
    auto gather = [&](int row, int col, int reach, const std::vector<float>& samples, std::vector<float>& out) {
      out.clear();
      const int c0 = std::max(0, col - reach), c1 = std::min(cols - 1, col + reach);
      for (int r = std::max(0, row - reach); r <= std::min(rows - 1, row + reach); ++r)
        out.insert(out.end(), samples.begin() + sample_start[static_cast<size_t>(r * cols + c0)],
                   samples.begin() + sample_start[static_cast<size_t>(r * cols + c1) + 1]);
    };
    for (int row = row0; row < row1; ++row)
      for (int col = 0; col < cols; ++col) {
        const int cell = row * cols + col;
        // A cell counts only if a point of its own is there (its window
        // alone would smear the map past what the cameras saw).
        if (start[static_cast<size_t>(cell) + 1] == start[static_cast<size_t>(cell)]) continue;
        gather(row, col, height_reach, sample_height, heights);
        gather(row, col, normal_reach, sample_vertical, verticals);
        if (static_cast<int>(heights.size()) < m.min_window_points ||
            static_cast<int>(verticals.size()) < m.min_window_points)
          continue;
        height_mad[static_cast<size_t>(cell)] = Mad(heights);
        normal_mad[static_cast<size_t>(cell)] = Mad(verticals);
      }
  };
  {
    // Row bands on the threads: each cell's values depend on the points
    // alone, so the result is the same with any number of them.
    const int bands = std::clamp(m.threads, 1, std::max(1, rows));
    std::vector<std::thread> workers;
    for (int b = 1; b < bands; ++b) workers.emplace_back(band, b * rows / bands, (b + 1) * rows / bands);
    band(0, rows / bands);
    for (std::thread& w : workers) w.join();
  }
  for (int cell = 0; cell < cells; ++cell) {
    if (height_mad[static_cast<size_t>(cell)] < 0) continue;
    const int row = cell / cols, col = cell % cols;
    maps.structure_cells.push_back({static_cast<float>(maps.x_min_m + (row + 0.5) * m.cell_m),
                                    static_cast<float>(maps.y_min_m + (col + 0.5) * m.cell_m), cell});
    maps.height_mad.push_back(height_mad[static_cast<size_t>(cell)]);
    maps.normal_mad.push_back(normal_mad[static_cast<size_t>(cell)]);
  }
}

KinectCues KinectTracker::Cues(const TrailState& x) const {
  KinectCues cues = RawCues(x);
  // Rasmussen et al. 2009's minimum visible area, for regions on a map: a hypothesis
  // whose regions the cameras mostly do not see (a wide region reaching
  // past the view, its neighbours the few rough cells at the view's edge)
  // scores nothing.
  for (double v : cues.visible)
    if (v < options_.min_visible_fraction) {
      cues.colour = cues.height = cues.normal = 0;
      break;
    }
  return cues;
}

KinectCues KinectTracker::RawCues(const TrailState& x) const {
  KinectCues cues;
  const double neighbour = options_.neighbour_width_factor * x.w;
  const int bins = maps_.label_count;
  if (!maps_.colour_cells.empty()) {
    std::vector<int> h(static_cast<size_t>(3 * bins));
    cues.colour_cells = ArcHistograms(x, options_.d_min, options_.d_max, neighbour, maps_.colour_cells,
                                      maps_.labels.data(), bins, h.data(), h.data() + bins, h.data() + 2 * bins);
    cues.colour = ArcAppearance(h.data(), h.data() + bins, h.data() + 2 * bins, bins, cues.colour_cells,
                                options_.homogeneity_weight, options_.min_region_cells);
    // How much of each region the cameras see: its cells with colour over
    // its area in cells (a band between lateral offsets a < b along the arc
    // has area L (b - a) (1 - kappa (a + b) / 2)).
    const double length = options_.d_max - options_.d_min, cell2 = maps_.cell_m * maps_.cell_m;
    const double mid = 0.5 * (x.w + neighbour);
    const std::array<double, 3> area{length * neighbour * (1 - x.kappa * mid), length * x.w,
                                     length * neighbour * (1 + x.kappa * mid)};
    for (size_t r = 0; r < 3; ++r)
      cues.visible[r] = area[r] > 0 ? std::min(1.0, cues.colour_cells[r] * cell2 / area[r]) : 0.0;
  }
  if (!maps_.structure_cells.empty()) {
    std::array<double, 3> height{0, 0, 0}, normal{0, 0, 0};
    cues.structure_cells = ClassifyArc(x, options_.d_min, options_.d_max, neighbour, maps_.structure_cells.data(),
                                       maps_.structure_cells.size(), [&](std::size_t i, int region) {
                                         height[static_cast<size_t>(region)] += maps_.height_mad[i];
                                         normal[static_cast<size_t>(region)] += maps_.normal_mad[i];
                                       });
    const std::array<int, 3>& n = cues.structure_cells;
    if (n[0] >= options_.min_region_cells && n[1] >= options_.min_region_cells && n[2] >= options_.min_region_cells) {
      // The Kinect paper: "a weighted sum of the badnesses of the neighboring
      // regions (which we want to be high) minus that of the central region"
      // (equal weights on the two sides).
      cues.height = 0.5 * (height[0] / n[0] + height[2] / n[2]) - height[1] / n[1];
      cues.normal = 0.5 * (normal[0] / n[0] + normal[2] / n[2]) - normal[1] / n[1];
    }
  }
  return cues;
}

double KinectTracker::Likelihood(const TrailState& x) const {
  const KinectCues c = Cues(x);
  const KinectTrackerOptions& o = options_;
  const double structure =
      (o.height_weight * c.height / o.height_scale_m + o.normal_weight * c.normal / o.normal_scale) /
      (o.height_weight + o.normal_weight);
  const double l = weights_.appearance * o.appearance_weight * c.colour + weights_.structure * o.structure_weight * structure;
  return std::max(0.0, l);
}

KinectEstimate KinectTracker::Update(const std::vector<KinectImage>& frames, const PlanarMotion& motion) {
  Prepare(frames);
  // The Kinect paper names no cue variable: every particle is weighed on the one
  // set of maps (the cue stays LAB, the clustering's).
  AdvanceParticles(particles_, particle_weights_, motion,
                   {options_.particles, options_.limits, options_.diffusion, 0.0, options_.reinit_fraction, 1}, rng_);
  const size_t n = particles_.size();
  particle_weights_.assign(n, 0.0);
  size_t best = 0;
  double best_l = -1;
  for (size_t i = 0; i < n; ++i) {
    const double l = Likelihood(particles_[i].state);
    particle_weights_[i] = std::pow(l, options_.weight_exponent);
    if (l > best_l) {
      best_l = l;
      best = i;
    }
  }
  // The heaviest particle, as the arc tracker reports.
  KinectEstimate e;
  e.arc.state = particles_[best].state;
  e.arc.cue = Cue::kLab;
  e.arc.likelihood = std::max(0.0, best_l);
  e.arc.trail = e.arc.likelihood >= options_.confidence_threshold;
  e.weights = weights_;
  e.cues = Cues(e.arc.state);
  return e;
}

}  // namespace trail::tracker
