#include "trail/tracker/pinhole_camera.hpp"

#include <cstdio>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <stdexcept>

#include "calibration_file.hpp"
#include "trail/common/validation.hpp"

namespace trail::tracker {
PinholeCamera PinholeCamera::Load(const std::string& path) {
  const detail::CalibrationFile file(path);
  auto at = [&file](const char* key) -> const nlohmann::json& { return detail::CalibrationFile::At(file.root(), key); };
  PinholeCamera cam;
  cam.width = file.PositiveInt(at("image_width"), "image_width");
  cam.height = file.PositiveInt(at("image_height"), "image_height");
  const std::vector<double> k = file.Matrix(at("camera_matrix"), "camera_matrix", 3, 3);
  cam.fx = k[0];
  cam.fy = k[4];
  cam.cx = k[2];
  cam.cy = k[5];
  if (!(cam.fx > 0 && cam.fy > 0))
    throw common::InputError(path + ": key 'camera_matrix' must have positive focal lengths");
  const std::vector<double> d = file.Matrix(at("distortion_coefficients"), "distortion_coefficients", 5, 1);
  for (int i = 0; i < 5; ++i) cam.distortion[i] = d[static_cast<size_t>(i)];
  const std::vector<double> t = file.Matrix(at("T_vehicle_camera"), "T_vehicle_camera", 4, 4);
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = t[static_cast<size_t>(4 * r + c)];
  const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
  if (!(rot.transpose() * rot).isApprox(Eigen::Matrix3d::Identity(), 1e-6) ||
      std::abs(rot.determinant() - 1.0) > 1e-6)
    throw common::InputError(path + ": key 'T_vehicle_camera' must hold a rotation (orthonormal, det +1)");
  cam.X_VC.linear() = rot;
  cam.X_VC.translation() = m.topRightCorner<3, 1>();
  return cam;
}

void PinholeCamera::Save(const std::string& path) const {
  const std::string tmp = path + ".tmp";
  {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE);
    if (!fs.isOpened()) throw common::InputError(path + ": cannot write calibration file");
    fs << "image_width" << width << "image_height" << height;
    cv::Mat k = (cv::Mat_<double>(3, 3) << fx, 0, cx, 0, fy, cy, 0, 0, 1);
    fs << "camera_matrix" << k;
    fs << "distortion_coefficients" << cv::Mat(cv::Mat(distortion).t());
    cv::Mat t(4, 4, CV_64F);
    const Eigen::Matrix4d m = X_VC.matrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) t.at<double>(r, c) = m(r, c);
    fs << "T_vehicle_camera" << t;
  }
  std::filesystem::rename(tmp, path);
}

std::optional<Eigen::Vector2d> PinholeCamera::Project(const Eigen::Vector3d& p_C) const {
  if (p_C.z() <= 1e-9) return std::nullopt;
  const double x = p_C.x() / p_C.z(), y = p_C.y() / p_C.z();
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3],
               k3 = distortion[4];
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return Eigen::Vector2d(fx * xd + cx, fy * yd + cy);
}

Eigen::Vector3d PinholeCamera::Ray(const Eigen::Vector2d& uv) const {
  double x = (uv.x() - cx) / fx, y = (uv.y() - cy) / fy;
  if (cv::norm(distortion) > 0) {
    const cv::Matx33d k(fx, 0, cx, 0, fy, cy, 0, 0, 1);
    std::vector<cv::Point2d> in{{uv.x(), uv.y()}}, out;
    cv::undistortPoints(in, out, k, distortion);
    x = out[0].x;
    y = out[0].y;
  }
  return Eigen::Vector3d(x, y, 1.0).normalized();
}

std::optional<Eigen::Vector3d> PinholeCamera::GroundPoint(const Eigen::Vector2d& uv) const {
  const Eigen::Vector3d d_V = X_VC.linear() * Ray(uv);
  const Eigen::Vector3d o_V = X_VC.translation();
  if (d_V.z() >= -1e-9) return std::nullopt;
  const double t = -o_V.z() / d_V.z();
  return o_V + t * d_V;
}

}  // namespace trail::tracker
