#include "trail/sensors/camera.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "trail/render/renderer.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>

namespace trail::sensors {

using render::ViewRequest;

tracker::PinholeCamera CalibrationOf(const Intrinsics& k, const Eigen::Isometry3d& X_VC) {
  tracker::PinholeCamera cam;
  cam.width = k.width;
  cam.height = k.height;
  cam.fx = k.fx;
  cam.fy = k.fy;
  cam.cx = k.cx;
  cam.cy = k.cy;
  cam.X_VC = X_VC;
  return cam;
}

tracker::PinholeCamera CalibrationOf(const CameraSpec& spec) {
  tracker::PinholeCamera cam = CalibrationOf(IntrinsicsOf(spec), CameraMount(spec));
  for (int i = 0; i < 5; ++i) cam.distortion[i] = spec.distortion[static_cast<size_t>(i)];
  return cam;
}

namespace {

// Brown-Conrady: distorted normalised coordinates of the ideal (x, y).
Eigen::Vector2d Distort(const std::array<double, 5>& d, double x, double y) {
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  return {x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x), y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y};
}

// The ideal coordinates a distorted (xd, yd) comes from, by Newton's method
// on the distortion (numerical Jacobian); false if it does not converge.
bool Undistort(const std::array<double, 5>& d, double xd, double yd, Eigen::Vector2d* out) {
  Eigen::Vector2d p(xd, yd);
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d e = Distort(d, p.x(), p.y()) - Eigen::Vector2d(xd, yd);
    if (e.norm() < 1e-12) break;
    constexpr double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (Distort(d, p.x() + h, p.y()) - Distort(d, p.x() - h, p.y())) / (2 * h);
    J.col(1) = (Distort(d, p.x(), p.y() + h) - Distort(d, p.x(), p.y() - h)) / (2 * h);
    if (std::abs(J.determinant()) < 1e-9) return false;
    p -= J.inverse() * e;
  }
  *out = p;
  return (Distort(d, p.x(), p.y()) - Eigen::Vector2d(xd, yd)).norm() < 1e-9;
}

}  // namespace

PerspectiveCamera::PerspectiveCamera(const CameraSpec& spec) : spec_(spec) {
  spec_.Validate();
  for (double c : spec_.distortion) distorted_ = distorted_ || c != 0;
  const Intrinsics k = IntrinsicsOf(spec_);
  canvas_ = k;
  if (!distorted_) return;
  // Where each output pixel's ray lies on the ideal image plane; the canvas
  // is the pinhole view that holds all of them (one pixel of margin).
  cv::Mat ux(k.height, k.width, CV_64F), uy(k.height, k.width, CV_64F);
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      Eigen::Vector2d p;
      if (!Undistort(spec_.distortion, (u - k.cx) / k.fx, (v - k.cy) / k.fy, &p))
        throw std::invalid_argument("camera.distortion does not invert at pixel (" + std::to_string(u) + ", " +
                                    std::to_string(v) + "): the model folds over inside the image");
      ux.at<double>(v, u) = p.x();
      uy.at<double>(v, u) = p.y();
      x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x()), y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
    }
  canvas_.width = static_cast<int>(std::ceil(k.fx * (x1 - x0))) + 4;
  canvas_.height = static_cast<int>(std::ceil(k.fy * (y1 - y0))) + 4;
  canvas_.cx = -k.fx * x0 + 2;
  canvas_.cy = -k.fy * y0 + 2;
  if (canvas_.width > 8192 || canvas_.height > 8192)
    throw std::invalid_argument("camera.distortion spreads the view over more than 8192 px: too strong");
  cv::Mat map_x(k.height, k.width, CV_32F), map_y(k.height, k.width, CV_32F);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      map_x.at<float>(v, u) = static_cast<float>(k.fx * ux.at<double>(v, u) + canvas_.cx);
      map_y.at<float>(v, u) = static_cast<float>(k.fy * uy.at<double>(v, u) + canvas_.cy);
    }
  // Fixed point once (cv::remap would convert float maps on every call).
  cv::convertMaps(map_x, map_y, map_fixed_, map_fraction_, CV_16SC2, false);
  cv::convertMaps(map_x, map_y, map_nearest_, cv::noArray(), CV_16SC2, true);
}

RenderedView PerspectiveCamera::Render(Renderer& renderer, const Eigen::Isometry3d& X_WC, double exposure,
                                       bool with_depth, const Eigen::Isometry3d* X_C0_C1) {
  RenderedView ideal =
      renderer.Render(X_WC, canvas_, spec_.near_m, spec_.far_m, exposure, with_depth || X_C0_C1 != nullptr);
  // Blurred on the pinhole canvas, before the lens distorts it.
  if (X_C0_C1) ideal.bgr = MotionBlur(ideal.bgr, ideal.depth, canvas_, *X_C0_C1);
  if (!distorted_) return ideal;
  RenderedView out;
  cv::remap(ideal.bgr, out.bgr, map_fixed_, map_fraction_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::remap(ideal.trail_mask, out.trail_mask, map_nearest_, cv::Mat(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
  if (with_depth) {
    cv::remap(ideal.depth, out.depth, map_nearest_, cv::Mat(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
    cv::remap(ideal.sun_ir, out.sun_ir, map_nearest_, cv::Mat(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
  }
  return out;
}

bool ProjectPinhole(const Intrinsics& k, const Eigen::Vector3d& p_C, Eigen::Vector2d* uv) {
  if (p_C.z() <= 1e-9) return false;
  *uv = {k.fx * p_C.x() / p_C.z() + k.cx, k.fy * p_C.y() / p_C.z() + k.cy};
  return true;
}

cv::Mat MotionBlur(const cv::Mat& bgr, const cv::Mat& depth, const Intrinsics& k, const Eigen::Isometry3d& X_C0_C1) {
  if (bgr.type() != CV_8UC3 || depth.type() != CV_32F || bgr.size() != depth.size())
    throw std::invalid_argument("MotionBlur: needs a CV_8UC3 view and its CV_32F depth of the same size");
  const int w = bgr.cols, h = bgr.rows;
  // Where each pixel's scene point is when the shutter closes: a point p in
  // the first camera frame is X_C0_C1^-1 p in the last.
  const Eigen::Isometry3d X_C1_C0 = X_C0_C1.inverse();
  const Eigen::Matrix3d R = X_C1_C0.linear();
  const Eigen::Vector3d t = X_C1_C0.translation();
  cv::Mat flow(h, w, CV_32FC2);
  float longest = 0;
  for (int y = 0; y < h; ++y) {
    const float* z = depth.ptr<float>(y);
    cv::Vec2f* f = flow.ptr<cv::Vec2f>(y);
    for (int x = 0; x < w; ++x) {
      const Eigen::Vector3d ray((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1.0);
      // The sky moves with the rotation alone.
      const Eigen::Vector3d q = z[x] > 0 ? Eigen::Vector3d(R * (ray * z[x]) + t) : Eigen::Vector3d(R * ray);
      if (q.z() <= 1e-6) {  // passes behind the camera: no trail to draw
        f[x] = cv::Vec2f(0, 0);
        continue;
      }
      const float dx = static_cast<float>(k.fx * q.x() / q.z() + k.cx - x);
      const float dy = static_cast<float>(k.fy * q.y() / q.z() + k.cy - y);
      f[x] = cv::Vec2f(dx, dy);
      longest = std::max(longest, std::hypot(dx, dy));
    }
  }
  if (longest < 1e-3f) return bgr.clone();
  // Pixel u sees, a fraction s of the way through the exposure, what was at
  // u - s flow(u) when it opened (the flow taken as locally uniform).
  const int samples = std::clamp(static_cast<int>(std::ceil(longest / 1.5f)) + 1, 2, 12);
  std::array<float, 256> decode{};
  for (int v = 0; v < 256; ++v) {
    const double c = v / 255.0;
    decode[static_cast<size_t>(v)] = static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
  }
  cv::Mat linear(h, w, CV_32FC3);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* in = bgr.ptr<std::uint8_t>(y);
    float* out = linear.ptr<float>(y);
    for (int i = 0; i < 3 * w; ++i) out[i] = decode[in[i]];
  }
  cv::Mat sum = cv::Mat::zeros(h, w, CV_32FC3), map(h, w, CV_32FC2), sampled;
  for (int n = 0; n < samples; ++n) {
    const float s = static_cast<float>(n) / static_cast<float>(samples - 1);
    for (int y = 0; y < h; ++y) {
      const float* f = flow.ptr<float>(y);
      float* m = map.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        m[2 * x] = static_cast<float>(x) - s * f[2 * x];
        m[2 * x + 1] = static_cast<float>(y) - s * f[2 * x + 1];
      }
    }
    cv::remap(linear, sampled, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    sum += sampled;
  }
  // Back to sRGB bytes through a table of 4096 linear levels.
  std::array<std::uint8_t, 4097> encode{};
  for (int i = 0; i <= 4096; ++i) {
    const double c = i / 4096.0;
    encode[static_cast<size_t>(i)] =
        static_cast<std::uint8_t>(std::lround(255.0 * (c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055)));
  }
  cv::Mat out(h, w, CV_8UC3);
  const float scale = 4096.0f / static_cast<float>(samples);
  for (int y = 0; y < h; ++y) {
    const float* in = sum.ptr<float>(y);
    std::uint8_t* o = out.ptr<std::uint8_t>(y);
    for (int i = 0; i < 3 * w; ++i)
      o[i] = encode[static_cast<size_t>(std::clamp(static_cast<int>(in[i] * scale + 0.5f), 0, 4096))];
  }
  return out;
}

}  // namespace trail::sensors
