#include "trail/tracker/fisheye_model.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "calibration_file.hpp"
#include "trail/common/validation.hpp"

namespace trail::tracker {
namespace {

double Horner(const std::vector<double>& c, double x) {
  double y = 0;
  for (size_t i = c.size(); i-- > 0;) y = y * x + c[i];
  return y;
}

}  // namespace

FisheyeModel FisheyeModel::Load(const std::string& path) {
  const detail::CalibrationFile file(path);
  const nlohmann::json& root = file.root();
  auto at = [&root](const char* key) -> const nlohmann::json& { return detail::CalibrationFile::At(root, key); };
  FisheyeModel m;
  const std::string model = detail::CalibrationFile::Text(at("model"));
  if (model == "scaramuzza") {
    m.kind = Kind::kScaramuzza;
  } else if (model == "equidistant" || model == "equisolid" || model == "kannala_brandt") {
    m.kind = Kind::kKannalaBrandt;
  } else {
    throw common::InputError(path + ": key 'model' must be one of: equidistant, equisolid, kannala_brandt, scaramuzza");
  }
  m.width = file.PositiveInt(at("image_width"), "image_width");
  m.height = file.PositiveInt(at("image_height"), "image_height");
  m.fov_deg = file.Number(at("fov_deg"), "fov_deg");
  if (!(m.fov_deg > 0 && m.fov_deg <= 360)) throw common::InputError(path + ": key 'fov_deg' must be in (0, 360]");
  if (m.kind == Kind::kKannalaBrandt) {
    const std::vector<double> K = file.Matrix(at("camera_matrix"), "camera_matrix", 3, 3);
    m.fx = K[0];
    m.fy = K[4];
    m.cx = K[2];
    m.cy = K[5];
    if (!(m.fx > 0 && m.fy > 0)) throw common::InputError(path + ": key 'camera_matrix' must have positive focal lengths");
    const std::vector<double> D = file.Matrix(at("distortion_coefficients"), "distortion_coefficients", 4, 1);
    for (int i = 0; i < 4; ++i) m.k[i] = D[static_cast<size_t>(i)];
  } else {
    const nlohmann::json& s = at("scaramuzza");
    if (!s.is_object()) throw common::InputError(path + ": key 'scaramuzza' must be a map (pol, invpol, xc, yc, c, d, e)");
    auto in = [&s](const char* key) -> const nlohmann::json& { return detail::CalibrationFile::At(s, key); };
    m.pol = file.List(in("pol"), "scaramuzza.pol");
    m.invpol = file.List(in("invpol"), "scaramuzza.invpol");
    m.xc = file.Number(in("xc"), "scaramuzza.xc");
    m.yc = file.Number(in("yc"), "scaramuzza.yc");
    m.c = file.Number(in("c"), "scaramuzza.c");
    m.d = file.Number(in("d"), "scaramuzza.d");
    m.e = file.Number(in("e"), "scaramuzza.e");
    if (std::abs(m.c - m.d * m.e) < 1e-9) throw common::InputError(path + ": key 'scaramuzza': the affine c - d e is 0");
  }
  const std::vector<double> T = file.Matrix(at("T_vehicle_camera"), "T_vehicle_camera", 4, 4);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m.X_VC.matrix()(r, c) = T[static_cast<size_t>(4 * r + c)];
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
