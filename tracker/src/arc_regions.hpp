#pragma once
// Which of a hypothesis' three regions (left neighbour, trail, right
// neighbour) each ground point lies in: the inner loop every arc likelihood
// shares (the fisheye's ground pixels, the Kinect map's cells).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "trail/tracker/arc_tracker.hpp"


namespace trail::tracker {

// Calls visit(i, region) for every point i of `points` (anything with float
// members x and y, vehicle frame) inside the regions of x over [d_min,
// d_max], region 0 left, 1 trail, 2 right, each neighbour `neighbour_width`
// wide; returns the points per region.
template <class Point, class Visit>
std::array<int, 3> ClassifyArc(const TrailState& x, double d_min, double d_max, double neighbour_width,
                               const Point* points, std::size_t count, Visit&& visit) {
  std::array<int, 3> n{0, 0, 0};
  const double half = 0.5 * x.w, outer = half + neighbour_width;
  const double ct = std::cos(x.theta), st = std::sin(x.theta);
  // c0 and the arc's frame (t0 along, n0 to the left).
  const double c0x = -x.dx * st, c0y = x.dx * ct;
  const double reach2 = (d_max + outer) * (d_max + outer);
  auto count_in = [&](std::size_t i, double lateral) {
    const int region = lateral > half ? 0 : lateral >= -half ? 1 : 2;
    ++n[static_cast<std::size_t>(region)];
    visit(i, region);
  };
  const double k = x.kappa;
  if (std::abs(k) < 1e-6) {
    for (std::size_t i = 0; i < count; ++i) {
      const double qx = points[i].x - c0x, qy = points[i].y - c0y;
      const double a = qx * ct + qy * st, b = -qx * st + qy * ct;
      if (a < d_min || a > d_max || std::abs(b) > outer) continue;
      count_in(i, b);
    }
    return n;
  }
  // ToArc without its atan2 and square root (the same classes; a test
  // checks): with u = (1 - kappa b, kappa a), kappa d is u's angle, so d in
  // [d_min, d_max] is u inside the wedge between the angles kappa d_min and
  // kappa d_max (|kappa| (d_max - d_min) wide, below pi as the options
  // keep kappa_max d_max < 3); the lateral offset (1 - |u|) / kappa within
  // a band is |u|^2 within the band's squared bounds.
  const double lo = std::min(k * d_min, k * d_max), hi = std::max(k * d_min, k * d_max);
  const double cl = std::cos(lo), sl = std::sin(lo), ch = std::cos(hi), sh = std::sin(hi);
  // |u| = 1 - kappa lateral: the band edges' |u|, ordered.
  auto sq = [](double v) { return v * v; };
  const double ak = std::abs(k);
  const double in_lo = sq(std::max(0.0, 1 - ak * half)), in_hi = sq(1 + ak * half);
  const double out_lo = sq(std::max(0.0, 1 - ak * outer)), out_hi = sq(1 + ak * outer);
  for (std::size_t i = 0; i < count; ++i) {
    const double qx = points[i].x - c0x, qy = points[i].y - c0y;
    if (qx * qx + qy * qy > reach2) continue;
    const double a = qx * ct + qy * st, b = -qx * st + qy * ct;
    const double ux = 1.0 - k * b, uy = k * a;
    // Inside the wedge: left of the ray at lo, right of the ray at hi.
    if (cl * uy - sl * ux < 0 || ch * uy - sh * ux > 0) continue;
    const double u2 = ux * ux + uy * uy;
    if (u2 < out_lo || u2 > out_hi) continue;
    // Tread, or which side: |u| < 1 is towards the circle's centre, the
    // left for kappa > 0.
    const bool inside = u2 >= in_lo && u2 <= in_hi;
    const bool towards_centre = u2 < 1.0;
    count_in(i, inside ? 0.0 : (towards_centre == (k > 0)) ? outer : -outer);
  }
  return n;
}

// The same points bucketed on a grid of square cells, row by row, so that
// a hypothesis visits only the buckets its regions' bounding box touches.
// The counts are those of ClassifyArc over all the points (only points
// that cannot be in a region are skipped); visit gets the original index.
class BucketedPoints {
 public:
  BucketedPoints() = default;
  BucketedPoints(const std::vector<GroundLookup::Point>& points, double cell_m) : cell_(cell_m) {
    if (points.empty()) return;
    lo_x_ = hi_x_ = points[0].x;
    lo_y_ = hi_y_ = points[0].y;
    for (const GroundLookup::Point& p : points) {
      lo_x_ = std::min(lo_x_, static_cast<double>(p.x));
      hi_x_ = std::max(hi_x_, static_cast<double>(p.x));
      lo_y_ = std::min(lo_y_, static_cast<double>(p.y));
      hi_y_ = std::max(hi_y_, static_cast<double>(p.y));
    }
    cols_ = static_cast<int>((hi_x_ - lo_x_) / cell_) + 1;
    rows_ = static_cast<int>((hi_y_ - lo_y_) / cell_) + 1;
    start_.assign(static_cast<std::size_t>(cols_) * rows_ + 1, 0);
    std::vector<int> bucket(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      bucket[i] = Row(points[i].y) * cols_ + Col(points[i].x);
      ++start_[static_cast<std::size_t>(bucket[i]) + 1];
    }
    for (std::size_t b = 1; b < start_.size(); ++b) start_[b] += start_[b - 1];
    sorted_.resize(points.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < points.size(); ++i) {
      GroundLookup::Point p = points[i];
      p.pixel = static_cast<int>(i);  // the original index
      sorted_[static_cast<std::size_t>(fill[static_cast<std::size_t>(bucket[i])]++)] = p;
    }
  }

  template <class Visit>
  std::array<int, 3> Classify(const TrailState& x, double d_min, double d_max, double neighbour_width,
                              Visit&& visit) const {
    std::array<int, 3> n{0, 0, 0};
    if (sorted_.empty()) return n;
    // The regions' bounding box: centreline samples, widened by the outer
    // offset and the arc's sagitta between samples.
    constexpr int kSamples = 8;
    const double step = (d_max - d_min) / kSamples;
    const double pad = 0.5 * x.w + neighbour_width + std::abs(x.kappa) * step * step / 8 + 0.05;
    double bx0 = 1e30, bx1 = -1e30, by0 = 1e30, by1 = -1e30;
    for (int k = 0; k <= kSamples; ++k) {
      const Eigen::Vector2d c = CentrelinePoint(x, d_min + k * step);
      bx0 = std::min(bx0, c.x() - pad);
      bx1 = std::max(bx1, c.x() + pad);
      by0 = std::min(by0, c.y() - pad);
      by1 = std::max(by1, c.y() + pad);
    }
    if (bx1 < lo_x_ || bx0 > hi_x_ || by1 < lo_y_ || by0 > hi_y_) return n;
    const int c0 = Col(std::max(bx0, lo_x_)), c1 = Col(std::min(bx1, hi_x_));
    const int r0 = Row(std::max(by0, lo_y_)), r1 = Row(std::min(by1, hi_y_));
    for (int r = r0; r <= r1; ++r) {
      const int begin = start_[static_cast<std::size_t>(r * cols_ + c0)];
      const int end = start_[static_cast<std::size_t>(r * cols_ + c1) + 1];
      if (end <= begin) continue;
      const GroundLookup::Point* span = sorted_.data() + begin;
      const std::array<int, 3> m = ClassifyArc(x, d_min, d_max, neighbour_width, span, static_cast<std::size_t>(end - begin),
                                               [&](std::size_t k, int region) { visit(static_cast<std::size_t>(span[k].pixel), region); });
      for (std::size_t q = 0; q < 3; ++q) n[q] += m[q];
    }
    return n;
  }

 private:
  int Col(double px) const { return std::clamp(static_cast<int>((px - lo_x_) / cell_), 0, cols_ - 1); }
  int Row(double py) const { return std::clamp(static_cast<int>((py - lo_y_) / cell_), 0, rows_ - 1); }
  double cell_{0.5}, lo_x_{0}, hi_x_{0}, lo_y_{0}, hi_y_{0};
  int cols_{0}, rows_{0};
  std::vector<int> start_;
  std::vector<GroundLookup::Point> sorted_;
};

}  // namespace trail::tracker
