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
  std::vector<float> projector(static_cast<size_t>(w));
  const Intrinsics ko = other_spec ? other_spec->intrinsics() : Intrinsics{};
  const Eigen::Isometry3f X_OC = other_X_CO ? other_X_CO->inverse().cast<float>() : Eigen::Isometry3f::Identity();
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
  // Each pixel's ray (x, y, 1): a point is its depth times it.
  std::vector<float> ray_x(static_cast<size_t>(w)), ray_y(static_cast<size_t>(h));
  for (int x = 0; x < w; ++x) ray_x[static_cast<size_t>(x)] = (static_cast<float>(x) - cx) / f;
  for (int y = 0; y < h; ++y) ray_y[static_cast<size_t>(y)] = (static_cast<float>(y) - cy) / f;
  auto point = [&](int x, int y) {
    const float z = truth.at<float>(y, x);
    return Eigen::Vector3f(z * ray_x[static_cast<size_t>(x)], z * ray_y[static_cast<size_t>(y)], z);
  };
  for (int y = 0; y < h; ++y) {
    const float* zt = truth.ptr<float>(y);
    // The projector, baseline_m along +x, sees a point of column x at
    // column x - f b / z: the nearest surface over each projector column
    // lights it, farther ones behind are in its shadow.
    std::fill(projector.begin(), projector.end(), std::numeric_limits<float>::infinity());
    if (fb > 0)
      for (int x = 0; x < w; ++x) {
        if (zt[x] <= 0) continue;
        const float xp = static_cast<float>(x) - fb / zt[x];
        const int c0 = std::max(0, static_cast<int>(std::floor(xp - 0.5f))), c1 = std::min(w - 1, static_cast<int>(std::ceil(xp + 0.5f)));
        for (int c = c0; c <= c1; ++c) projector[static_cast<size_t>(c)] = std::min(projector[static_cast<size_t>(c)], zt[x]);
      }
    const std::uint8_t* ir = sun_ir.ptr<std::uint8_t>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const float z = zt[x];
      if (z < zmin || z > zmax) continue;
      const std::uint64_t pixel = static_cast<std::uint64_t>(y) * static_cast<std::uint64_t>(w) + static_cast<std::uint64_t>(x);
      const std::uint64_t bits = Mix(frame_seed + 2 * pixel), bits2 = Mix(frame_seed + 2 * pixel + 1);
      if (fb > 0) {
        const int c = static_cast<int>(std::lround(static_cast<float>(x) - fb / z));
        if (c >= 0 && c < w && z > projector[static_cast<size_t>(c)] * 1.01f + 0.01f) continue;  // in its shadow
      }
      // Sunlight drowns the pattern.
      if (Unit(bits) >= keep_of[ir[x] & 127]) continue;
      // Incidence from the surface's normal (neighbours' points).
      float angle_term = 0;
      if (s.noise_angle_m > 0 && x > 0 && x + 1 < w && y > 0 && y + 1 < h && zt[x - 1] > 0 && zt[x + 1] > 0 &&
          truth.at<float>(y - 1, x) > 0 && truth.at<float>(y + 1, x) > 0) {
        const Eigen::Vector3f n = (point(x + 1, y) - point(x - 1, y)).cross(point(x, y + 1) - point(x, y - 1));
        const Eigen::Vector3f p = point(x, y);
        const float c = std::abs(n.dot(p)) / noise::Sqrt(std::max(n.squaredNorm() * p.squaredNorm(), 1e-24f));
        angle_term = angle_of[static_cast<size_t>(noise::Clamp(c, 0.0f, 1.0f) * 1024.0f + 0.5f)] / noise::Sqrt(z);
      }
      const float dz = z - static_cast<float>(s.noise_z0_m);
      float sigma = static_cast<float>(s.noise_a_m) + static_cast<float>(s.noise_b_per_m) * dz * dz +
                    static_cast<float>(s.noise_angle_m) * angle_term;
      // The other Kinect's pattern on the same surface.
      if (other_X_CO) {
        const Eigen::Vector3f q = X_OC * point(x, y);
        if (q.z() > static_cast<float>(other_spec->min_range_m) && q.z() < static_cast<float>(other_spec->max_range_m)) {
          const float u = static_cast<float>(ko.fx) * q.x() / q.z() + static_cast<float>(ko.cx);
          const float v = static_cast<float>(ko.fy) * q.y() / q.z() + static_cast<float>(ko.cy);
          if (u >= 0 && v >= 0 && u < static_cast<float>(ko.width) && v < static_cast<float>(ko.height)) {
            if (Unit(bits2) < static_cast<float>(s.interference_dropout)) continue;
            sigma *= static_cast<float>(s.interference_noise_gain);
          }
        }
      }
      float zn = z + sigma * normal[(bits >> 32) & ((1u << noise::kNormalBits) - 1)];
      if (s.disparity_step_px > 0 && fb > 0) {
        const float step = static_cast<float>(s.disparity_step_px);
        const float d = std::round(fb / zn / step) * step;
        if (d <= 0) continue;
        zn = fb / d;
      }
      if (zn >= zmin && zn <= zmax) o[x] = zn;
    }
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
