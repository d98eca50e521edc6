#include "trail/tracker/fisheye_model.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <stdexcept>

#include "opencv_matrix.hpp"
#include "trail/common/validation.hpp"

namespace trail::tracker {
namespace {

double Horner(const std::vector<double>& c, double x) {
  double y = 0;
  for (size_t i = c.size(); i-- > 0;) y = y * x + c[i];
  return y;
}

cv::Mat Matrix(const cv::FileNode& node, const std::string& path, const std::string& key, int n) {
  cv::Mat m;
  if (!node.empty() && detail::MatrixOfSize(node, n)) {
    try {
      node >> m;
    } catch (const cv::Exception&) {
      m.release();
    }
  }
  if (m.empty() || static_cast<int>(m.total()) != n)
    throw common::InputError(path + ": key '" + key + "' must be an opencv-matrix of " + std::to_string(n) + " numbers");
  m.convertTo(m, CV_64F);
  return m;
}

std::vector<double> List(const cv::FileNode& node, const std::string& path, const std::string& key) {
  std::vector<double> v;
  if (node.isSeq())
    for (const auto& item : node)
      if (item.isReal() || item.isInt()) v.push_back(static_cast<double>(item));
  if (v.empty() || v.size() != node.size())
    throw common::InputError(path + ": key '" + key + "' must be a list of numbers");
  return v;
}

double Number(const cv::FileNode& node, const std::string& path, const std::string& key) {
  if (!(node.isReal() || node.isInt())) throw common::InputError(path + ": key '" + key + "' must be a number");
  return static_cast<double>(node);
}

}  // namespace

FisheyeModel FisheyeModel::Load(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw common::InputError(path + ": calibration file not found");
  detail::RequireCalibrationText(path);
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& ex) {
    throw common::InputError(path + ": not a readable calibration file (" + ex.err + ")");
  } catch (const std::exception& ex) {
    // OpenCV's parser also throws the standard library's errors (a crafted
    // length: std::length_error).
    throw common::InputError(path + ": not a readable calibration file (" + ex.what() + ")");
  }
  if (!fs.isOpened()) throw common::InputError(path + ": not a readable calibration file");
  // OpenCV asserts (cv::Exception) on a key looked up in what is not a map.
  if (!fs.root().isMap()) throw common::InputError(path + ": a calibration file must be a map of keys to values");
  FisheyeModel m;
  const std::string model = fs["model"].isString() ? static_cast<std::string>(fs["model"]) : "";
  if (model == "scaramuzza") {
    m.kind = Kind::kScaramuzza;
  } else if (model == "equidistant" || model == "equisolid" || model == "kannala_brandt") {
    m.kind = Kind::kKannalaBrandt;
  } else {
    throw common::InputError(path + ": key 'model' must be one of: equidistant, equisolid, kannala_brandt, scaramuzza");
  }
  const cv::FileNode w = fs["image_width"], h = fs["image_height"];
  if (!w.isInt() || !h.isInt() || static_cast<int>(w) <= 0 || static_cast<int>(h) <= 0)
    throw common::InputError(path + ": keys 'image_width' and 'image_height' must be positive integers");
  m.width = static_cast<int>(w);
  m.height = static_cast<int>(h);
  m.fov_deg = Number(fs["fov_deg"], path, "fov_deg");
  if (!(m.fov_deg > 0 && m.fov_deg <= 360)) throw common::InputError(path + ": key 'fov_deg' must be in (0, 360]");
  if (m.kind == Kind::kKannalaBrandt) {
    const cv::Mat K = Matrix(fs["camera_matrix"], path, "camera_matrix", 9);
    m.fx = K.at<double>(0);
    m.fy = K.at<double>(4);
    m.cx = K.at<double>(2);
    m.cy = K.at<double>(5);
    if (!(m.fx > 0 && m.fy > 0)) throw common::InputError(path + ": key 'camera_matrix' must have positive focal lengths");
    const cv::Mat D = Matrix(fs["distortion_coefficients"], path, "distortion_coefficients", 4);
    for (int i = 0; i < 4; ++i) m.k[i] = D.at<double>(i);
  } else {
    const cv::FileNode s = fs["scaramuzza"];
    if (!s.isMap()) throw common::InputError(path + ": key 'scaramuzza' must be a map (pol, invpol, xc, yc, c, d, e)");
    m.pol = List(s["pol"], path, "scaramuzza.pol");
    m.invpol = List(s["invpol"], path, "scaramuzza.invpol");
    m.xc = Number(s["xc"], path, "scaramuzza.xc");
    m.yc = Number(s["yc"], path, "scaramuzza.yc");
    m.c = Number(s["c"], path, "scaramuzza.c");
    m.d = Number(s["d"], path, "scaramuzza.d");
    m.e = Number(s["e"], path, "scaramuzza.e");
    if (std::abs(m.c - m.d * m.e) < 1e-9) throw common::InputError(path + ": key 'scaramuzza': the affine c - d e is 0");
  }
  const cv::Mat T = Matrix(fs["T_vehicle_camera"], path, "T_vehicle_camera", 16);
  Eigen::Matrix4d X;
  cv::cv2eigen(T.reshape(1, 4), X);
  m.X_VC.matrix() = X;
  return m;
}

std::optional<Eigen::Vector2d> FisheyeModel::Project(const Eigen::Vector3d& p) const {
  const double rxy = p.head<2>().norm();
  const double theta = std::atan2(rxy, p.z());
  if (p.norm() == 0 || theta > 0.5 * fov_deg * std::numbers::pi / 180.0 + 1e-9) return std::nullopt;
  const double cphi = rxy > 0 ? p.x() / rxy : 1.0, sphi = rxy > 0 ? p.y() / rxy : 0.0;
  if (kind == Kind::kKannalaBrandt) {
    const double t2 = theta * theta;
    const double td = theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
    return Eigen::Vector2d(cx + fx * td * cphi, cy + fy * td * sphi);
  }
  const double rho = Horner(invpol, theta);
  const double x = rho * cphi, y = rho * sphi;
  // OCamCalib's affine: [u - xc, v - yc] = [[c, d], [e, 1]] [x, y].
  return Eigen::Vector2d(xc + c * x + d * y, yc + e * x + y);
}

std::optional<Eigen::Vector3d> FisheyeModel::Ray(const Eigen::Vector2d& uv) const {
  Eigen::Vector3d ray;
  if (kind == Kind::kKannalaBrandt) {
    const double a = (uv.x() - cx) / fx, b = (uv.y() - cy) / fy, td = std::hypot(a, b);
    // Newton on theta_d(theta).
    double t = td;
    for (int it = 0; it < 30; ++it) {
      const double t2 = t * t;
      const double g = t * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])))) - td;
      const double dg = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
      if (dg <= 0) return std::nullopt;
      t -= g / dg;
      if (std::abs(g) < 1e-14) break;
    }
    const double phi = std::atan2(b, a);
    ray = Eigen::Vector3d(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t));
  } else {
    const double du = uv.x() - xc, dv = uv.y() - yc, det = c - d * e;
    const double x = (du - d * dv) / det, y = (-e * du + c * dv) / det;
    ray = Eigen::Vector3d(x, y, Horner(pol, std::hypot(x, y))).normalized();
  }
  // (A hair of slack for the rim's own pixels.)
  if (std::acos(std::clamp(ray.z(), -1.0, 1.0)) > 0.5 * fov_deg * std::numbers::pi / 180.0 + 1e-9) return std::nullopt;
  return ray;
}

}  // namespace trail::tracker
