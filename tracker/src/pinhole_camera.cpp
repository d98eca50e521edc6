#include "trail/tracker/pinhole_camera.hpp"

#include <cstdio>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <stdexcept>

#include "opencv_matrix.hpp"
#include "trail/common/validation.hpp"

namespace trail::tracker {
namespace {

cv::Mat ReadMatrix(const cv::FileStorage& fs, const std::string& path, const char* key,
                   int rows, int cols) {
  const cv::FileNode node = fs[key];
  if (node.empty())
    throw common::InputError(path + ": missing key '" + key + "' (a " + std::to_string(rows) +
                             "x" + std::to_string(cols) + " opencv-matrix)");
  cv::Mat m;
  if (detail::MatrixOfSize(node, rows * cols)) try {
      node >> m;
    } catch (const cv::Exception&) {
      m.release();
    }
  if (m.empty() || m.total() != static_cast<size_t>(rows * cols))
    throw common::InputError(path + ": key '" + key + "' must be a " + std::to_string(rows) +
                             "x" + std::to_string(cols) + " opencv-matrix");
  m.convertTo(m, CV_64F);
  return m.reshape(1, rows);
}

}  // namespace

PinholeCamera PinholeCamera::Load(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    throw common::InputError(path + ": calibration file not found");
  detail::RequireCalibrationText(path);
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw common::InputError(path + ": not a readable calibration file (" + e.err + ")");
  } catch (const std::exception& e) {
    // OpenCV's parser also throws the standard library's errors (a crafted
    // length: std::length_error).
    throw common::InputError(path + ": not a readable calibration file (" + e.what() + ")");
  }
  if (!fs.isOpened()) throw common::InputError(path + ": not a readable calibration file");
  // OpenCV asserts (cv::Exception) on a key looked up in what is not a map.
  if (!fs.root().isMap()) throw common::InputError(path + ": a calibration file must be a map of keys to values");
  PinholeCamera cam;
  const cv::FileNode w = fs["image_width"], h = fs["image_height"];
  if (!w.isInt() || !h.isInt() || static_cast<int>(w) <= 0 || static_cast<int>(h) <= 0)
    throw common::InputError(path + ": keys 'image_width' and 'image_height' must be positive integers");
  cam.width = static_cast<int>(w);
  cam.height = static_cast<int>(h);
  const cv::Mat k = ReadMatrix(fs, path, "camera_matrix", 3, 3);
  cam.fx = k.at<double>(0, 0);
  cam.fy = k.at<double>(1, 1);
  cam.cx = k.at<double>(0, 2);
  cam.cy = k.at<double>(1, 2);
  if (!(cam.fx > 0 && cam.fy > 0))
    throw common::InputError(path + ": key 'camera_matrix' must have positive focal lengths");
  const cv::Mat d = ReadMatrix(fs, path, "distortion_coefficients", 5, 1);
  for (int i = 0; i < 5; ++i) cam.distortion[i] = d.at<double>(i);
  const cv::Mat t = ReadMatrix(fs, path, "T_vehicle_camera", 4, 4);
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = t.at<double>(r, c);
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
