#include "trail/common/angles.hpp"
#include "trail/sensors/kinect.hpp"

#include "noise.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace trail::sensors {

using render::ViewRequest;
namespace {

using common::kDeg;

using noise::Mix;
using noise::Unit;

// std::lround of a float of magnitude below 2^23 (every column here),
// branch-free and inlined: trunc, then the exact remainder's half.
inline int RoundColumn(float v) {
  const int t = static_cast<int>(v);
  const float f = v - static_cast<float>(t);
  return t + (f >= 0.5f) - (f <= -0.5f);
}

#if defined(__SSE2__)
// std::round of four floats (halves away from zero), exactly: values of
// magnitude 2^23 and more (inf too) are integers already and kept; NaN
// gives a negative number (the disparity is then refused, as NaN was).
inline __m128 Round4(__m128 v) {
  const __m128 t = _mm_cvtepi32_ps(_mm_cvttps_epi32(v));
  const __m128 f = _mm_sub_ps(v, t);
  const __m128 one = _mm_set1_ps(1.0f);
  __m128 r = _mm_add_ps(t, _mm_and_ps(_mm_cmpge_ps(f, _mm_set1_ps(0.5f)), one));
  r = _mm_sub_ps(r, _mm_and_ps(_mm_cmple_ps(f, _mm_set1_ps(-0.5f)), one));
  const __m128 abs = _mm_and_ps(v, _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff)));
  const __m128 big = _mm_cmpge_ps(abs, _mm_set1_ps(8388608.0f));
  return _mm_or_ps(_mm_and_ps(big, v), _mm_andnot_ps(big, r));
}

// x0 + (x1 + x2): the order Eigen sums a 3-vector's dot product and
// squared norm in, so that four lanes give its bits.
inline __m128 Sum3(__m128 x0, __m128 x1, __m128 x2) { return _mm_add_ps(x0, _mm_add_ps(x1, x2)); }
#endif

}  // namespace

tracker::PinholeCamera CalibrationOf(const KinectSpec& spec) { return CalibrationOf(spec.intrinsics(), spec.Mount()); }

Kinect::Kinect(const KinectSpec& spec, std::uint64_t seed)
    : spec_(spec), seed_(seed), effects_(spec.effects, Mix(seed ^ 0x6b696e656374ull)) {
  spec_.Validate();
}

cv::Mat Kinect::MeasureDepth(const cv::Mat& truth, const cv::Mat& sun_ir, const Eigen::Isometry3d* other_X_CO,
                             const KinectSpec* other_spec) {
  const KinectSpec& s = spec_;
  const Intrinsics k = s.intrinsics();
  const int w = truth.cols, h = truth.rows;
  const float f = static_cast<float>(k.fx), cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
  const float fb = f * static_cast<float>(s.baseline_m);
  const float zmin = static_cast<float>(s.min_range_m), zmax = static_cast<float>(s.max_range_m);
  const std::uint64_t frame_seed = Mix(seed_ ^ Mix(static_cast<std::uint64_t>(frame_++) + 0x4b696e));
  cv::Mat out(h, w, CV_32F, cv::Scalar(0));
  const Intrinsics ko = other_spec ? other_spec->intrinsics() : Intrinsics{};
  const Eigen::Matrix<float, 3, 4> X_OC =
      (other_X_CO ? other_X_CO->inverse().cast<float>() : Eigen::Isometry3f::Identity()).matrix().topRows<3>();
  // Per near-infrared level: the chance the pattern survives the sunlight.
  std::array<float, 128> keep_of{};
  for (int i = 0; i < 128; ++i)
    keep_of[static_cast<size_t>(i)] = static_cast<float>(
        1.0 / (1.0 + std::pow(i / 127.0 / s.washout_half_irradiance, s.washout_steepness)));
  // The incidence term theta^2 / (pi/2 - theta)^2 by the cosine of theta, in
  // 1/1024 steps (theta at most 80 degrees).
  std::array<float, 1025> angle_of{};
  for (int i = 0; i <= 1024; ++i) {
    const double theta = std::min(std::acos(i / 1024.0), 1.4);
    angle_of[static_cast<size_t>(i)] = static_cast<float>(theta * theta / ((0.5 * std::numbers::pi - theta) * (0.5 * std::numbers::pi - theta)));
  }
  const float* normal = noise::NormalTable().data();
  const float noise_a = static_cast<float>(s.noise_a_m), noise_b = static_cast<float>(s.noise_b_per_m);
  const float noise_angle = static_cast<float>(s.noise_angle_m), z0 = static_cast<float>(s.noise_z0_m);
  const float other_min = other_spec ? static_cast<float>(other_spec->min_range_m) : 0.0f;
  const float other_max = other_spec ? static_cast<float>(other_spec->max_range_m) : 0.0f;
  const float ofx = static_cast<float>(ko.fx), ofy = static_cast<float>(ko.fy);
  const float ocx = static_cast<float>(ko.cx), ocy = static_cast<float>(ko.cy);
  const float ow = static_cast<float>(ko.width), oh = static_cast<float>(ko.height);
  const float dropout = static_cast<float>(s.interference_dropout), gain = static_cast<float>(s.interference_noise_gain);
  const float step = static_cast<float>(s.disparity_step_px);
  const bool stepped = s.disparity_step_px > 0 && fb > 0;
  // Rows are worked in stages over whole rows, the arithmetic four pixels
  // at a time (the same operations in the same order as one at a time, so
  // the same bits): each pixel's noise sigma and whether the other Kinect
  // sees its point; then, one pixel at a time, the random draws (shadow,
  // wash-out, interference dropout, noise); then the disparity steps.
  // Row buffers are padded by a zero on each side and to whole groups of
  // four, so a pixel's neighbours need no bounds test: a zero depth there
  // leaves the incidence term out, as at the image's edge.
  const int groups = (w + 3) / 4, padded = 4 * groups + 8;
  std::vector<float> ray_x(static_cast<size_t>(padded), 0.0f), ray_y(static_cast<size_t>(h));
  for (int x = 0; x < w; ++x) ray_x[static_cast<size_t>(x) + 1] = (static_cast<float>(x) - cx) / f;
  for (int y = 0; y < h; ++y) ray_y[static_cast<size_t>(y)] = (static_cast<float>(y) - cy) / f;
  std::vector<float> here(static_cast<size_t>(padded), 0.0f);
  std::vector<float> above_row(static_cast<size_t>(padded), 0.0f), below_row(static_cast<size_t>(padded), 0.0f);
  std::vector<float> projector(static_cast<size_t>(w)), column(static_cast<size_t>(w));
  std::vector<float> sigma(static_cast<size_t>(padded)), seen(static_cast<size_t>(padded));
  std::vector<float> zn_row(static_cast<size_t>(padded)), disparity(static_cast<size_t>(padded));
  std::vector<int> kept;
  kept.reserve(static_cast<size_t>(w));
  auto copy_row = [&](int y, std::vector<float>& row) {
    if (y < 0 || y >= h) return std::fill(row.begin(), row.end(), 0.0f);
    std::copy_n(truth.ptr<float>(y), w, row.begin() + 1);
  };
  copy_row(-1, above_row);
  copy_row(0, here);
  for (int y = 0; y < h; ++y) {
    copy_row(y + 1, below_row);
    const float* zt = here.data() + 1;  // zt[-1] and zt[w] are 0
    // The projector, baseline_m along +x, sees a point of column x at
    // column x - f b / z: the nearest surface over each projector column
    // lights it, farther ones behind are in its shadow.
    std::fill(projector.begin(), projector.end(), std::numeric_limits<float>::infinity());
    if (fb > 0)
      for (int x = 0; x < w; ++x) {
        if (zt[x] <= 0) continue;
        const float xp = static_cast<float>(x) - fb / zt[x];
        column[static_cast<size_t>(x)] = xp;
        const int c0 = std::max(0, static_cast<int>(std::floor(xp - 0.5f))), c1 = std::min(w - 1, static_cast<int>(std::ceil(xp + 0.5f)));
        for (int c = c0; c <= c1; ++c) projector[static_cast<size_t>(c)] = std::min(projector[static_cast<size_t>(c)], zt[x]);
      }
    const float ry = ray_y[static_cast<size_t>(y)];
    const float ry_up = y > 0 ? ray_y[static_cast<size_t>(y) - 1] : 0.0f, ry_down = y + 1 < h ? ray_y[static_cast<size_t>(y) + 1] : 0.0f;
#if defined(__SSE2__)
    const __m128 zero = _mm_setzero_ps();
    for (int g = 0; g < groups; ++g) {
      const size_t i = static_cast<size_t>(4 * g) + 1;  // padded index of pixel 4 g
      const __m128 z = _mm_loadu_ps(&here[i]), rx = _mm_loadu_ps(&ray_x[i]);
      const __m128 p0 = _mm_mul_ps(z, rx), p1 = _mm_mul_ps(z, _mm_set1_ps(ry));
      const __m128 dz = _mm_sub_ps(z, _mm_set1_ps(z0));
      __m128 sig = _mm_add_ps(_mm_set1_ps(noise_a), _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(noise_b), dz), dz));
      if (noise_angle > 0) {
        // Incidence from the surface's normal (the neighbours' points).
        const __m128 zl = _mm_loadu_ps(&here[i - 1]), zr = _mm_loadu_ps(&here[i + 1]);
        const __m128 zu = _mm_loadu_ps(&above_row[i]), zd = _mm_loadu_ps(&below_row[i]);
        const __m128 a0 = _mm_sub_ps(_mm_mul_ps(zr, _mm_loadu_ps(&ray_x[i + 1])), _mm_mul_ps(zl, _mm_loadu_ps(&ray_x[i - 1])));
        const __m128 a1 = _mm_sub_ps(_mm_mul_ps(zr, _mm_set1_ps(ry)), _mm_mul_ps(zl, _mm_set1_ps(ry)));
        const __m128 a2 = _mm_sub_ps(zr, zl);
        const __m128 b0 = _mm_sub_ps(_mm_mul_ps(zd, rx), _mm_mul_ps(zu, rx));
        const __m128 b1 = _mm_sub_ps(_mm_mul_ps(zd, _mm_set1_ps(ry_down)), _mm_mul_ps(zu, _mm_set1_ps(ry_up)));
        const __m128 b2 = _mm_sub_ps(zd, zu);
        const __m128 n0 = _mm_sub_ps(_mm_mul_ps(a1, b2), _mm_mul_ps(a2, b1));
        const __m128 n1 = _mm_sub_ps(_mm_mul_ps(a2, b0), _mm_mul_ps(a0, b2));
        const __m128 n2 = _mm_sub_ps(_mm_mul_ps(a0, b1), _mm_mul_ps(a1, b0));
        const __m128 dot = Sum3(_mm_mul_ps(n0, p0), _mm_mul_ps(n1, p1), _mm_mul_ps(n2, z));
        const __m128 nn = Sum3(_mm_mul_ps(n0, n0), _mm_mul_ps(n1, n1), _mm_mul_ps(n2, n2));
        const __m128 pp = Sum3(_mm_mul_ps(p0, p0), _mm_mul_ps(p1, p1), _mm_mul_ps(z, z));
        const __m128 abs_dot = _mm_and_ps(dot, _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff)));
        const __m128 c = _mm_div_ps(abs_dot, _mm_sqrt_ps(_mm_max_ps(_mm_mul_ps(nn, pp), _mm_set1_ps(1e-24f))));
        const __m128 cc = _mm_min_ps(_mm_max_ps(c, zero), _mm_set1_ps(1.0f));
        alignas(16) std::int32_t index[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(index),
                        _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(cc, _mm_set1_ps(1024.0f)), _mm_set1_ps(0.5f))));
        const __m128 table = _mm_setr_ps(angle_of[static_cast<size_t>(index[0])], angle_of[static_cast<size_t>(index[1])],
                                         angle_of[static_cast<size_t>(index[2])], angle_of[static_cast<size_t>(index[3])]);
        const __m128 term = _mm_div_ps(table, _mm_sqrt_ps(_mm_max_ps(z, zero)));
        const __m128 all = _mm_and_ps(_mm_and_ps(_mm_cmpgt_ps(zl, zero), _mm_cmpgt_ps(zr, zero)),
                                      _mm_and_ps(_mm_cmpgt_ps(zu, zero), _mm_cmpgt_ps(zd, zero)));
        sig = _mm_add_ps(sig, _mm_mul_ps(_mm_set1_ps(noise_angle), _mm_and_ps(all, term)));
      }
      _mm_storeu_ps(&sigma[i], sig);
      if (other_X_CO) {
        // Where the other Kinect sees this point, if at all.
        auto row = [&](int r) {
          // An Eigen transform sums its rows from the left: (x0 + x1) + x2.
          const __m128 m = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(X_OC(r, 0)), p0), _mm_mul_ps(_mm_set1_ps(X_OC(r, 1)), p1)),
                                      _mm_mul_ps(_mm_set1_ps(X_OC(r, 2)), z));
          return _mm_add_ps(_mm_set1_ps(X_OC(r, 3)), m);
        };
        const __m128 qx = row(0), qy = row(1), qz = row(2);
        const __m128 u = _mm_add_ps(_mm_div_ps(_mm_mul_ps(_mm_set1_ps(ofx), qx), qz), _mm_set1_ps(ocx));
        const __m128 v = _mm_add_ps(_mm_div_ps(_mm_mul_ps(_mm_set1_ps(ofy), qy), qz), _mm_set1_ps(ocy));
        const __m128 in = _mm_and_ps(
            _mm_and_ps(_mm_and_ps(_mm_cmpgt_ps(qz, _mm_set1_ps(other_min)), _mm_cmplt_ps(qz, _mm_set1_ps(other_max))),
                       _mm_and_ps(_mm_cmpge_ps(u, zero), _mm_cmpge_ps(v, zero))),
            _mm_and_ps(_mm_cmplt_ps(u, _mm_set1_ps(ow)), _mm_cmplt_ps(v, _mm_set1_ps(oh))));
        _mm_storeu_ps(&seen[i], _mm_and_ps(in, _mm_set1_ps(1.0f)));
      }
    }
#else
    // The same, one pixel at a time.
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(x) + 1;
      const float z = here[i];
      const Eigen::Vector3f p(z * ray_x[i], z * ry, z);
      const float dz = z - z0;
      float sig = noise_a + noise_b * dz * dz;
      if (noise_angle > 0) {
        const float zl = here[i - 1], zr = here[i + 1], zu = above_row[i], zd = below_row[i];
        float term = 0;
        if (zl > 0 && zr > 0 && zu > 0 && zd > 0) {
          const Eigen::Vector3f n = (Eigen::Vector3f(zr * ray_x[i + 1], zr * ry, zr) - Eigen::Vector3f(zl * ray_x[i - 1], zl * ry, zl))
                                        .cross(Eigen::Vector3f(zd * ray_x[i], zd * ry_down, zd) - Eigen::Vector3f(zu * ray_x[i], zu * ry_up, zu));
          const float c = std::abs(n.dot(p)) / noise::Sqrt(std::max(n.squaredNorm() * p.squaredNorm(), 1e-24f));
          term = angle_of[static_cast<size_t>(noise::Clamp(c, 0.0f, 1.0f) * 1024.0f + 0.5f)] / noise::Sqrt(z);
        }
        sig += noise_angle * term;
      }
      sigma[i] = sig;
      if (other_X_CO) {
        const Eigen::Vector3f q(X_OC(0, 3) + (X_OC(0, 0) * p.x() + X_OC(0, 1) * p.y() + X_OC(0, 2) * p.z()),
                                X_OC(1, 3) + (X_OC(1, 0) * p.x() + X_OC(1, 1) * p.y() + X_OC(1, 2) * p.z()),
                                X_OC(2, 3) + (X_OC(2, 0) * p.x() + X_OC(2, 1) * p.y() + X_OC(2, 2) * p.z()));
        const float u = ofx * q.x() / q.z() + ocx, v = ofy * q.y() / q.z() + ocy;
        seen[i] = q.z() > other_min && q.z() < other_max && u >= 0 && v >= 0 && u < ow && v < oh;
      }
    }
#endif
    const std::uint8_t* ir = sun_ir.ptr<std::uint8_t>(y);
    kept.clear();
    for (int x = 0; x < w; ++x) {
      const float z = zt[x];
      if (z < zmin || z > zmax) continue;
      const std::uint64_t pixel = static_cast<std::uint64_t>(y) * static_cast<std::uint64_t>(w) + static_cast<std::uint64_t>(x);
      const std::uint64_t bits = Mix(frame_seed + 2 * pixel);
      if (fb > 0) {
        const int c = RoundColumn(column[static_cast<size_t>(x)]);
        if (c >= 0 && c < w && z > projector[static_cast<size_t>(c)] * 1.01f + 0.01f) continue;  // in its shadow
      }
      // Sunlight drowns the pattern.
      if (Unit(bits) >= keep_of[ir[x] & 127]) continue;
      float sig = sigma[static_cast<size_t>(x) + 1];
      // The other Kinect's pattern on the same surface.
      if (other_X_CO && seen[static_cast<size_t>(x) + 1] != 0.0f) {
        if (Unit(Mix(frame_seed + 2 * pixel + 1)) < dropout) continue;
        sig *= gain;
      }
      zn_row[kept.size()] = z + sig * normal[(bits >> 32) & ((1u << noise::kNormalBits) - 1)];
      kept.push_back(x);
    }
    float* o = out.ptr<float>(y);
    const size_t n = kept.size();
    size_t j = 0;
#if defined(__SSE2__)
    if (stepped) {
      // The disparity in steps of disparity_step_px, four at a time.
      for (; j + 4 <= n; j += 4) {
        const __m128 zn = _mm_loadu_ps(&zn_row[j]);
        const __m128 d = _mm_mul_ps(Round4(_mm_div_ps(_mm_div_ps(_mm_set1_ps(fb), zn), _mm_set1_ps(step))), _mm_set1_ps(step));
        const __m128 zq = _mm_div_ps(_mm_set1_ps(fb), d);
        _mm_storeu_ps(&zn_row[j], zq);
        _mm_storeu_ps(&disparity[j], d);
      }
    }
#endif
    for (size_t t = 0; t < n; ++t) {
      float zn = zn_row[t];
      if (stepped) {
        float d;
        if (t < j) {
          d = disparity[t];
        } else {
          d = std::round(fb / zn / step) * step;
          zn = fb / d;
        }
        if (d <= 0) continue;
      }
      if (zn >= zmin && zn <= zmax) o[kept[t]] = zn;
    }
    std::swap(above_row, here);
    std::swap(here, below_row);
  }
  return out;
}

KinectFrame Kinect::Capture(Renderer& renderer, const Eigen::Isometry3d& X_WV, const Kinect* other) {
  return std::move(CaptureTogether(renderer, X_WV, {this}, {other}).front());
}

std::vector<KinectFrame> Kinect::CaptureTogether(Renderer& renderer, const Eigen::Isometry3d& X_WV,
                                                 const std::vector<Kinect*>& kinects,
                                                 const std::vector<const Kinect*>& others) {
  if (kinects.size() != others.size())
    throw std::invalid_argument("Kinect::CaptureTogether: " + std::to_string(kinects.size()) + " Kinects but " +
                                std::to_string(others.size()) + " partners");
  std::vector<ViewRequest> views;
  for (const Kinect* kinect : kinects) {
    ViewRequest view;
    view.X_WC = X_WV * kinect->spec_.Mount();
    view.k = kinect->spec_.intrinsics();
    // The colour view reaches farther than the depth (a tree rising into it).
    view.near_m = 0.05;
    view.far_m = 30.0;
    view.exposure = kinect->effects_.exposure();
    view.with_depth = true;
    views.push_back(view);
  }
  const std::vector<RenderedView> rendered = renderer.Render(views);
  std::vector<KinectFrame> frames;
  for (size_t i = 0; i < kinects.size(); ++i) frames.push_back(kinects[i]->Measure(rendered[i], others[i]));
  return frames;
}

KinectFrame Kinect::Measure(const RenderedView& v, const Kinect* other) {
  KinectFrame frame;
  frame.bgr = effects_.Apply(v.bgr);
  frame.trail_mask = v.trail_mask;
  frame.truth_depth = v.depth;
  Eigen::Isometry3d X_CO;
  if (other) X_CO = spec_.Mount().inverse() * other->spec_.Mount();
  frame.depth = MeasureDepth(v.depth, v.sun_ir, other ? &X_CO : nullptr, other ? &other->spec_ : nullptr);
  const int in_range = cv::countNonZero((v.depth >= spec_.min_range_m) & (v.depth <= spec_.max_range_m));
  frame.valid_fraction = in_range > 0 ? static_cast<double>(cv::countNonZero(frame.depth > 0)) / in_range : 0.0;
  return frame;
}

}  // namespace trail::sensors
