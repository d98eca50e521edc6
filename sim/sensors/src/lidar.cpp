#include "trail/common/angles.hpp"
#include "trail/sensors/lidar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace trail::sensors {
namespace {

using common::kDeg;

Eigen::Isometry3d MountOf(const LidarSpec& s) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = s.position_m;
  X.linear() = (Eigen::AngleAxisd(s.yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(s.pitch_deg * kDeg, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(s.roll_deg * kDeg, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return X;
}

}  // namespace

Lidar::Lidar(const LidarSpec& spec, std::uint64_t seed) : spec_(spec), X_VS_(MountOf(spec)), rng_(seed) {
  spec_.Validate();
}

LaserScan Lidar::Scan(RayScene& scene, const Eigen::Isometry3d& X_WV, double t_s) {
  const LidarSpec& s = spec_;
  const Eigen::Isometry3d X_WS = X_WV * X_VS_;
  const Eigen::Vector3d o = X_WS.translation();
  scene.Prepare(o, s.max_range_m + 0.5);
  LaserScan scan;
  scan.t_s = t_s;
  scan.angle_min_rad = -0.5 * s.fov_deg * kDeg;
  scan.angle_increment_rad = s.step_deg * kDeg;
  scan.range_min_m = static_cast<float>(s.min_range_m);
  scan.range_max_m = static_cast<float>(s.max_range_m);
  const int n = s.beams();
  scan.ranges.resize(static_cast<size_t>(n));
  scan.truth_kind.resize(static_cast<size_t>(n));
  scan.truth_instance.resize(static_cast<size_t>(n));
  scan.truth_range.resize(static_cast<size_t>(n));
  const Eigen::Matrix3d R = X_WS.linear();
  const double half_div = 0.5e-3 * s.beam_divergence_mrad;
  // Every beam's centre ray first, traced together; then the rims of the
  // beams (below), each only as far as its centre's echo.
  std::vector<Ray>& rays = rays_;
  std::vector<RayHit>& hits = hits_;
  rays.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double a = scan.angle_min_rad + i * scan.angle_increment_rad;
    rays[static_cast<size_t>(i)] = {o, R * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0), 0.0, s.max_range_m};
  }
  scene.Cast(rays, hits);
  std::vector<double> range(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const RayHit& centre = hits[static_cast<size_t>(i)];
    scan.truth_kind[static_cast<size_t>(i)] = centre.kind;
    scan.truth_instance[static_cast<size_t>(i)] = centre.instance;
    scan.truth_range[static_cast<size_t>(i)] = centre.kind == HitKind::kNone ? scan.range_max_m : centre.range;
    range[static_cast<size_t>(i)] = centre.kind == HitKind::kNone ? std::numeric_limits<double>::infinity() : centre.range;
  }
  if (half_div > 0) {
    // The beam's footprint: four rays at its rim, in and across the scan
    // plane; the first echo wins (a twig or a leaf edge in the beam). Only
    // a nearer echo matters: the search stops at the range found.
    rays.clear();
    const Eigen::Vector3d across = R.col(2);
    for (int i = 0; i < n; ++i) {
      const double a = scan.angle_min_rad + i * scan.angle_increment_rad;
      const Eigen::Vector3d d = R * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
      const Eigen::Vector3d in_plane = R * Eigen::Vector3d(-std::sin(a), std::cos(a), 0.0);
      const double t_max = std::min(range[static_cast<size_t>(i)], s.max_range_m);
      for (const Eigen::Vector3d& ray : {(d + half_div * in_plane).normalized(), (d - half_div * in_plane).normalized(),
                                         (d + half_div * across).normalized(), (d - half_div * across).normalized()})
        rays.push_back({o, ray, 0.0, t_max});
    }
    scene.Cast(rays, hits);
    for (size_t k = 0; k < hits.size(); ++k)
      if (hits[k].kind != HitKind::kNone) range[k / 4] = std::min(range[k / 4], static_cast<double>(hits[k].range));
  }
  for (int i = 0; i < n; ++i) {
    const double r = range[static_cast<size_t>(i)];
    // One draw per beam whatever it met, so the stream does not depend on the scene.
    const double noise = rng_.Normal();
    float out = scan.range_max_m;
    if (std::isfinite(r)) {
      double noisy = r + std::max(s.noise_sigma_m, s.noise_fraction * r) * noise;
      if (s.resolution_m > 0) noisy = std::round(noisy / s.resolution_m) * s.resolution_m;
      out = noisy < s.min_range_m ? 0.0f : static_cast<float>(std::min(noisy, s.max_range_m));
    }
    scan.ranges[static_cast<size_t>(i)] = out;
  }
  return scan;
}

cv::Mat PlotScan(const LaserScan& scan, int size_px) {
  cv::Mat img(size_px, size_px, CV_8UC3, cv::Scalar(250, 250, 250));
  const double scale = size_px / (2.2 * scan.range_max_m);  // px per m
  const cv::Point2d c(0.5 * size_px, 0.5 * size_px);
  // The scan plane seen from its +z: scanner x up the image, y to the left.
  auto px = [&](double x, double y) { return cv::Point(cvRound(c.x - y * scale), cvRound(c.y - x * scale)); };
  for (int m = 1; m <= static_cast<int>(scan.range_max_m); ++m)
    cv::circle(img, px(0, 0), cvRound(m * scale), cv::Scalar(225, 225, 225), 1, cv::LINE_AA);
  cv::circle(img, px(0, 0), cvRound(scan.range_max_m * scale), cv::Scalar(180, 180, 180), 1, cv::LINE_AA);
  static const cv::Scalar kColour[] = {cv::Scalar(200, 200, 200), cv::Scalar(40, 90, 140), cv::Scalar(40, 160, 40),
                                       cv::Scalar(30, 30, 220), cv::Scalar(0, 140, 255)};
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    const float r = scan.ranges[i];
    const bool none = r <= 0 || r >= scan.range_max_m;
    const double rr = none ? scan.range_max_m : r;
    const cv::Point p = px(rr * std::cos(a), rr * std::sin(a));
    cv::line(img, px(0, 0), p, none ? cv::Scalar(235, 235, 235) : cv::Scalar(215, 215, 215), 1);
    if (!none) cv::circle(img, p, 2, kColour[static_cast<int>(scan.truth_kind[i])], cv::FILLED, cv::LINE_AA);
  }
  cv::circle(img, px(0, 0), 4, cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(img, "1 m rings; brown ground, green vegetation, red obstacle, orange bridge", {6, size_px - 8},
              cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  return img;
}

}  // namespace trail::sensors
