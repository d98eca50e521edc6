#pragma once
// Which of a hypothesis' three regions (left neighbour, trail, right
// neighbour) each ground point lies in: the inner loop every arc likelihood
// shares (the fisheye's ground pixels, the Kinect map's cells).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "trail/tracker/trail_state.hpp"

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

}  // namespace trail::tracker
