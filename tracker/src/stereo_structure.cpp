#include "trail/tracker/stereo_structure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "trail/common/validation.hpp"

namespace trail::tracker {
namespace {

using common::Require;


double Median(std::vector<double>& v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(mid), v.end());
  return v[mid];
}

}  // namespace

bool SegmentMeetsBox(const Eigen::Vector3d& o, const Eigen::Vector3d& r, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi, double t_max) {
  double t0 = 0, t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(r[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) / r[a], tb = (hi[a] - o[a]) / r[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

void StereoOptions::Validate() const {
  const std::string k;
  Require(rectified_size.width >= 32 && rectified_size.height >= 32, k + "rectified_size", rectified_size.width,
          "must be at least 32x32");
  Require(hfov_deg > 10 && hfov_deg < 170, k + "hfov_deg", hfov_deg, "must be in (10, 170)");
  Require(pitch_deg >= 0 && pitch_deg <= 90, k + "pitch_deg", pitch_deg, "must be in [0, 90]");
  Require(num_disparities >= 16 && num_disparities % 16 == 0, k + "num_disparities", num_disparities,
          "must be a positive multiple of 16");
  Require(block_size >= 3 && block_size % 2 == 1 && block_size <= 21, k + "block_size", block_size,
          "must be odd, in [3, 21]");
  Require(cell_m > 0.005 && cell_m <= 1, k + "cell_m", cell_m, "must be in (0.005, 1]");
  Require(grid_ahead_m > 0 && grid_ahead_m <= 50, k + "grid_ahead_m", grid_ahead_m, "must be in (0, 50]");
  Require(grid_half_width_m > 0 && grid_half_width_m <= 50, k + "grid_half_width_m", grid_half_width_m,
          "must be in (0, 50]");
  Require(max_range_m > 0, k + "max_range_m", max_range_m, "must be > 0");
  for (int a = 0; a < 3; ++a) {
    Require(std::isfinite(body_min[a]), k + "body_min", body_min[a], "must be finite");
    Require(body_max[a] >= body_min[a], k + "body_max", body_max[a], "must not be below body_min on any axis");
  }
}

std::optional<float> HeightMap::At(double x, double y) const {
  const int i = static_cast<int>(std::floor(x / cell_m)), j = static_cast<int>(std::floor((y - y0) / cell_m));
  if (i < 0 || j < 0 || i >= height.rows || j >= height.cols) return std::nullopt;
  const float h = height.at<float>(i, j);
  if (std::isnan(h)) return std::nullopt;
  return h;
}

StereoRig::StereoRig(const FisheyeModel& left, const FisheyeModel& right, StereoOptions options)
    : options_(options) {
  options_.Validate();
  t_left_ = left.X_VC.translation();
  const Eigen::Vector3d b = right.X_VC.translation() - t_left_;
  baseline_ = b.norm();
  if (baseline_ < 1e-3) throw std::invalid_argument("StereoRig: the two calibrations' cameras coincide");
  // The rectified pair (Rasmussen et al. 2011, IV-A, after its refs. [19]-[21]): both
  // virtual cameras share one orientation whose x runs from the left
  // camera to the right one, so epipolar lines are image rows; its optical
  // axis looks ahead, pitch_deg below the horizon.
  const Eigen::Vector3d x = b / baseline_;
  const double p = options_.pitch_deg * 3.14159265358979323846 / 180.0;
  Eigen::Vector3d z(std::cos(p), 0, -std::sin(p));
  z = (z - z.dot(x) * x).normalized();
  const Eigen::Vector3d y = z.cross(x);
  R_V_R_.col(0) = x;
  R_V_R_.col(1) = y;
  R_V_R_.col(2) = z;
  const int w = options_.rectified_size.width, h = options_.rectified_size.height;
  f_ = 0.5 * w / std::tan(0.5 * options_.hfov_deg * 3.14159265358979323846 / 180.0);
  cx_ = 0.5 * (w - 1);
  cy_ = 0.5 * (h - 1);
  map_left_x_.create(h, w, CV_32F);
  map_left_y_.create(h, w, CV_32F);
  map_right_x_.create(h, w, CV_32F);
  map_right_y_.create(h, w, CV_32F);
  valid_ = cv::Mat(h, w, CV_8UC1, cv::Scalar(255));
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d ray_V = R_V_R_ * Eigen::Vector3d((u - cx_) / f_, (v - cy_) / f_, 1.0).normalized();
      bool ok = true;
      for (int side = 0; side < 2; ++side) {
        const FisheyeModel& cam = side == 0 ? left : right;
        const auto uv = cam.Project(cam.X_VC.linear().transpose() * ray_V);
        // The robot's own body, seen on the way to the ground (or to 10 m).
        const Eigen::Vector3d o = cam.X_VC.translation();
        const double t_ground = ray_V.z() < -1e-6 ? -o.z() / ray_V.z() : options_.max_range_m;
        if (!uv || SegmentMeetsBox(o, ray_V, options_.body_min, options_.body_max, t_ground)) ok = false;
        (side == 0 ? map_left_x_ : map_right_x_).at<float>(v, u) = uv ? static_cast<float>(uv->x()) : -1.0f;
        (side == 0 ? map_left_y_ : map_right_y_).at<float>(v, u) = uv ? static_cast<float>(uv->y()) : -1.0f;
      }
      if (!ok) valid_.at<uchar>(v, u) = 0;
    }
}

StereoRig::Result StereoRig::Compute(const cv::Mat& left_bgr, const cv::Mat& right_bgr) const {
  if (left_bgr.type() != CV_8UC3 || right_bgr.type() != CV_8UC3)
    throw std::invalid_argument("StereoRig::Compute: expects two 8-bit BGR pictures");
  Result r;
  cv::Mat gl, gr;
  cv::cvtColor(left_bgr, gl, cv::COLOR_BGR2GRAY);
  cv::cvtColor(right_bgr, gr, cv::COLOR_BGR2GRAY);
  cv::remap(gl, r.left_rectified, map_left_x_, map_left_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::remap(gr, r.right_rectified, map_right_x_, map_right_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  r.left_rectified.setTo(0, valid_ == 0);
  r.right_rectified.setTo(0, valid_ == 0);
  cv::Mat d16;
  const int bs = options_.block_size;
  if (options_.use_sgbm) {
    // P1, P2 as OpenCV's documentation suggests for one channel.
    const auto sgbm = cv::StereoSGBM::create(0, options_.num_disparities, bs, 8 * bs * bs, 32 * bs * bs, 1, 0, 10, 100,
                                             2, cv::StereoSGBM::MODE_SGBM_3WAY);
    sgbm->compute(r.left_rectified, r.right_rectified, d16);
  } else {
    const auto bm = cv::StereoBM::create(options_.num_disparities, std::max(5, bs));
    bm->compute(r.left_rectified, r.right_rectified, d16);
  }
  d16.convertTo(r.disparity, CV_32F, 1.0 / 16.0);
  r.disparity.setTo(-1.0f, valid_ == 0);
  // Every disparity to the vehicle frame; heights averaged per grid cell.
  HeightMap& hm = r.heights;
  hm.cell_m = options_.cell_m;
  hm.y0 = -options_.grid_half_width_m;
  const int rows = static_cast<int>(std::ceil(options_.grid_ahead_m / hm.cell_m));
  const int cols = static_cast<int>(std::ceil(2 * options_.grid_half_width_m / hm.cell_m));
  cv::Mat sum(rows, cols, CV_64F, cv::Scalar(0)), count(rows, cols, CV_32S, cv::Scalar(0));
  const double fb = f_ * baseline_;
  for (int v = 0; v < r.disparity.rows; ++v) {
    const float* d = r.disparity.ptr<float>(v);
    for (int u = 0; u < r.disparity.cols; ++u) {
      if (d[u] <= 0.5f) continue;
      const double Z = fb / d[u];
      if (Z > options_.max_range_m) continue;
      const Eigen::Vector3d p = t_left_ + R_V_R_ * Eigen::Vector3d((u - cx_) * Z / f_, (v - cy_) * Z / f_, Z);
      const int i = static_cast<int>(std::floor(p.x() / hm.cell_m));
      const int j = static_cast<int>(std::floor((p.y() - hm.y0) / hm.cell_m));
      if (i < 0 || j < 0 || i >= rows || j >= cols) continue;
      sum.at<double>(i, j) += p.z();
      ++count.at<int>(i, j);
    }
  }
  hm.height = cv::Mat(rows, cols, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j)
      if (count.at<int>(i, j) > 0) hm.height.at<float>(i, j) = static_cast<float>(sum.at<double>(i, j) / count.at<int>(i, j));
  return r;
}

void StructureOptions::Validate() const {
  Require(intervals >= 3 && intervals <= 100, "intervals", intervals, "must be in [3, 100]");
  Require(edge_offset_m > 0 && edge_offset_m <= 1, "edge_offset_m", edge_offset_m,
          "must be in (0, 1]");
  Require(min_valid_fraction >= 0 && min_valid_fraction <= 1, "min_valid_fraction",
          min_valid_fraction, "must be in [0, 1]");
}

double HeightSnakes(const HeightMap& heights, const TrailState& x, double d_min, double d_max,
                    const StructureOptions& options) {
  const int n = options.intervals;
  double total = 0;
  for (const double side : {1.0, -1.0}) {  // left edge, right edge
    // At each depth interval a short segment across the edge: a point just
    // inside the region and one just outside (Rasmussen et al. 2011, IV-B).
    std::vector<std::optional<float>> inside(static_cast<size_t>(n)), outside(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const double d = d_min + (d_max - d_min) * (i + 0.5) / n;
      const double hd = CentrelineHeading(x, d);
      const Eigen::Vector2d c = CentrelinePoint(x, d), normal(-std::sin(hd), std::cos(hd));
      const Eigen::Vector2d in = c + side * (0.5 * x.w - options.edge_offset_m) * normal;
      const Eigen::Vector2d out = c + side * (0.5 * x.w + options.edge_offset_m) * normal;
      inside[static_cast<size_t>(i)] = heights.At(in.x(), in.y());
      outside[static_cast<size_t>(i)] = heights.At(out.x(), out.y());
    }
    std::vector<double> lateral, distal;
    for (int i = 0; i < n; ++i) {
      const auto& a = inside[static_cast<size_t>(i)];
      const auto& b = outside[static_cast<size_t>(i)];
      if (a && b) lateral.push_back(std::abs(*a - *b));
      if (i + 1 < n && a && inside[static_cast<size_t>(i + 1)]) distal.push_back(std::abs(*a - *inside[static_cast<size_t>(i + 1)]));
    }
    if (static_cast<double>(lateral.size()) < options.min_valid_fraction * n || distal.empty()) return 0.0;
    total += Median(lateral) - Median(distal);
  }
  return total;
}

}  // namespace trail::tracker
