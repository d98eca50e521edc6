#include "trail/common/angles.hpp"
#include "trail/sensors/fisheye.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace trail::sensors {

using render::ViewRequest;
namespace {

using common::kPi;

double Poly(const std::vector<double>& c, double x) {
  double y = 0;
  for (size_t i = c.size(); i-- > 0;) y = y * x + c[i];
  return y;
}

// The equisolid radius reaches its maximum 2f at theta = pi: beyond, no ray.
double RadiusOf(const FisheyeLensSpec& lens, double theta) {
  const double f = lens.focal_px;
  switch (lens.model) {
    case LensModel::kEquidistant: return f * theta;
    case LensModel::kEquisolid: return 2.0 * f * std::sin(0.5 * theta);
    case LensModel::kKannalaBrandt: {
      const double t2 = theta * theta;
      const auto& k = lens.kb;
      return f * theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
    }
    case LensModel::kScaramuzza: {
      // The radius whose ray is theta off the axis: atan2(r, pol(r)) grows
      // with r; bisection over the image's reach.
      double lo = 0, hi = 2.0 * std::hypot(lens.width, lens.height);
      for (int it = 0; it < 80; ++it) {
        const double mid = 0.5 * (lo + hi);
        (std::atan2(mid, Poly(lens.pol, mid)) < theta ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    }
  }
  return 0;
}

// Angle off the axis of the ray imaged at radius r (px); false if none.
bool ThetaOf(const FisheyeLensSpec& lens, double r, double* theta) {
  const double f = lens.focal_px;
  switch (lens.model) {
    case LensModel::kEquidistant: *theta = r / f; return true;
    case LensModel::kEquisolid:
      if (r > 2.0 * f) return false;
      *theta = 2.0 * std::asin(r / (2.0 * f));
      return true;
    case LensModel::kKannalaBrandt: {
      // Newton on theta_d(theta) = r / f from theta = r / f.
      const double td = r / f;
      double t = td;
      const auto& k = lens.kb;
      for (int it = 0; it < 30; ++it) {
        const double t2 = t * t;
        const double g = t * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])))) - td;
        const double dg = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
        if (dg <= 0) return false;
        const double step = g / dg;
        t -= step;
        if (std::abs(step) < 1e-13) break;
      }
      *theta = t;
      return std::isfinite(t) && t >= 0;
    }
    case LensModel::kScaramuzza: *theta = std::atan2(r, Poly(lens.pol, r)); return true;
  }
  return false;
}

// Least squares of y on the given powers of x.
std::vector<double> FitPowers(const std::vector<double>& x, const std::vector<double>& y, const std::vector<int>& powers,
                              double scale) {
  Eigen::MatrixXd A(static_cast<Eigen::Index>(x.size()), static_cast<Eigen::Index>(powers.size()));
  Eigen::VectorXd b(static_cast<Eigen::Index>(x.size()));
  for (size_t i = 0; i < x.size(); ++i) {
    for (size_t j = 0; j < powers.size(); ++j)
      A(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = std::pow(x[i] / scale, powers[j]);
    b(static_cast<Eigen::Index>(i)) = y[i];
  }
  const Eigen::VectorXd c = A.colPivHouseholderQr().solve(b);
  std::vector<double> out;
  for (size_t j = 0; j < powers.size(); ++j) out.push_back(c(static_cast<Eigen::Index>(j)) / std::pow(scale, powers[j]));
  return out;
}

}  // namespace

std::vector<double> FitScaramuzza(double focal_px, double rho_max, int degree) {
  std::vector<double> rho, z;
  for (int i = 0; i <= 400; ++i) {
    const double r = rho_max * i / 400.0;
    rho.push_back(r);
    z.push_back(r == 0 ? focal_px : r / std::tan(r / focal_px));
  }
  // OCamCalib's form: no linear term.
  std::vector<int> powers{0};
  for (int p = 2; p <= degree; ++p) powers.push_back(p);
  const std::vector<double> c = FitPowers(rho, z, powers, rho_max);
  std::vector<double> pol(static_cast<size_t>(degree) + 1, 0.0);
  for (size_t j = 0; j < powers.size(); ++j) pol[static_cast<size_t>(powers[j])] = c[j];
  return pol;
}

bool FisheyeRay(const FisheyeLensSpec& lens, double u, double v, Eigen::Vector3d* ray) {
  const double dx = u - lens.CentreX(), dy = v - lens.CentreY(), r = std::hypot(dx, dy);
  double theta = 0;
  if (!ThetaOf(lens, r, &theta) || theta > 0.5 * lens.fov_deg * kPi / 180.0 + 1e-9) return false;
  const double phi = std::atan2(dy, dx);
  *ray = Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
  return true;
}

bool FisheyeProject(const FisheyeLensSpec& lens, const Eigen::Vector3d& p, Eigen::Vector2d* uv) {
  const double rxy = p.head<2>().norm();
  const double theta = std::atan2(rxy, p.z());
  if (theta > 0.5 * lens.fov_deg * kPi / 180.0 + 1e-9 || p.norm() == 0) return false;
  const double r = RadiusOf(lens, theta);
  const double c = rxy > 0 ? p.x() / rxy : 1.0, s = rxy > 0 ? p.y() / rxy : 0.0;
  *uv = Eigen::Vector2d(lens.CentreX() + r * c, lens.CentreY() + r * s);
  return true;
}

FisheyeLensSpec CalibratedLens(const FisheyeLensSpec& lens) {
  FisheyeLensSpec calibrated = lens;
  if (calibrated.model == LensModel::kScaramuzza && calibrated.pol.empty())
    calibrated.pol =
        FitScaramuzza(calibrated.focal_px, calibrated.focal_px * 0.5 * calibrated.fov_deg * std::numbers::pi / 180.0);
  return calibrated;
}

void SaveFisheyeCalibration(const FisheyeLensSpec& lens, const Eigen::Isometry3d& X_VC, const std::string& path) {
  const double theta_max = 0.5 * lens.fov_deg * kPi / 180.0;
  // Kannala-Brandt: exact for equidistant and Kannala-Brandt lenses, fitted
  // to the others' r(theta) (focal length: the slope at the axis).
  double f = lens.focal_px;
  if (lens.model == LensModel::kScaramuzza) f = Poly(lens.pol, 0.0);
  std::array<double, 4> kb = lens.kb;
  if (lens.model == LensModel::kEquidistant) kb = {0, 0, 0, 0};
  if (lens.model == LensModel::kEquisolid || lens.model == LensModel::kScaramuzza) {
    std::vector<double> t, y;
    for (int i = 1; i <= 300; ++i) {
      const double th = theta_max * i / 300.0;
      t.push_back(th);
      y.push_back(RadiusOf(lens, th) / f - th);
    }
    const std::vector<double> c = FitPowers(t, y, {3, 5, 7, 9}, theta_max);
    kb = {c[0], c[1], c[2], c[3]};
  }
  // Scaramuzza: exact for such a lens, fitted to the others' z(rho); its
  // inverse as OCamCalib carries it, rho as a polynomial of theta.
  const double rho_max = RadiusOf(lens, theta_max);
  std::vector<double> pol = lens.pol;
  if (lens.model != LensModel::kScaramuzza) {
    std::vector<double> rho, z;
    for (int i = 0; i <= 400; ++i) {
      const double r = rho_max * i / 400.0;
      double th = 0;
      ThetaOf(lens, r, &th);
      rho.push_back(r);
      z.push_back(r == 0 ? f : r / std::tan(th));
    }
    std::vector<int> powers{0, 2, 3, 4, 5, 6, 7};
    const std::vector<double> c = FitPowers(rho, z, powers, rho_max);
    pol.assign(8, 0.0);
    for (size_t j = 0; j < powers.size(); ++j) pol[static_cast<size_t>(powers[j])] = c[j];
  }
  std::vector<double> th, rr;
  for (int i = 0; i <= 400; ++i) {
    const double t = theta_max * i / 400.0;
    th.push_back(t);
    rr.push_back(RadiusOf(lens, t));
  }
  const std::vector<double> inv_c = FitPowers(th, rr, {1, 2, 3, 4, 5, 6, 7, 8, 9}, theta_max);
  std::vector<double> invpol(10, 0.0);
  for (size_t j = 0; j < inv_c.size(); ++j) invpol[j + 1] = inv_c[j];

  const std::string tmp = path + ".tmp";
  {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE);
    if (!fs.isOpened()) throw std::runtime_error(path + ": cannot write");
    fs << "model" << std::string(Name(lens.model));
    fs << "image_width" << lens.width << "image_height" << lens.height;
    fs << "fov_deg" << lens.fov_deg;
    const cv::Matx33d K(f, 0, lens.CentreX(), 0, f, lens.CentreY(), 0, 0, 1);
    fs << "camera_matrix" << cv::Mat(K);
    fs << "distortion_coefficients" << cv::Mat(cv::Matx14d(kb[0], kb[1], kb[2], kb[3]));
    fs << "scaramuzza"
       << "{"
       << "pol" << pol << "invpol" << invpol << "xc" << lens.CentreX() << "yc" << lens.CentreY() << "c" << 1.0 << "d"
       << 0.0 << "e" << 0.0 << "}";
    cv::Mat X;
    cv::eigen2cv(Eigen::Matrix4d(X_VC.matrix()), X);
    fs << "T_vehicle_camera" << X;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error(path + ": cannot write");
}

FisheyeCamera::FisheyeCamera(const FisheyeLensSpec& in, int face_px) : lens_(in) {
  if (lens_.model == LensModel::kScaramuzza && lens_.pol.empty())
    lens_.pol = FitScaramuzza(lens_.focal_px, lens_.focal_px * 0.5 * lens_.fov_deg * kPi / 180.0);
  lens_.Validate();
  const int w = lens_.width, h = lens_.height;
  // The cube's faces: its axis and the face camera's x and y in the lens frame.
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  const std::array<std::array<Eigen::Vector3d, 3>, 6> axes{{{X, Y, Z},
                                                             {-Z, Y, X},
                                                             {Z, Y, -X},
                                                             {X, -Z, Y},
                                                             {X, Z, -Y},
                                                             {-X, Y, -Z}}};
  std::vector<Eigen::Matrix3d> R(6);
  for (size_t f = 0; f < 6; ++f) R[f].col(0) = axes[f][0], R[f].col(1) = axes[f][1], R[f].col(2) = axes[f][2];
  const double fpx = 0.5 * face_px, c = 0.5 * (face_px - 1);
  // Which face each pixel's ray goes through, and where.
  cv::Mat face_of(h, w, CV_8SC1, cv::Scalar(-1));
  cv::Mat fu(h, w, CV_32F), fv(h, w, CV_32F);
  valid_ = cv::Mat(h, w, CV_8UC1, cv::Scalar(0));
  std::array<Eigen::AlignedBox2d, 6> box;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      Eigen::Vector3d d;
      if (!FisheyeRay(lens_, u, v, &d)) continue;
      size_t best = 0;
      double best_z = -2;
      for (size_t f = 0; f < 6; ++f) {
        const double z = R[f].col(2).dot(d);
        if (z > best_z) best_z = z, best = f;
      }
      const Eigen::Vector3d q = R[best].transpose() * d;
      const Eigen::Vector2d p(fpx * q.x() / q.z() + c, fpx * q.y() / q.z() + c);
      face_of.at<std::int8_t>(v, u) = static_cast<std::int8_t>(best);
      fu.at<float>(v, u) = static_cast<float>(p.x());
      fv.at<float>(v, u) = static_cast<float>(p.y());
      box[best].extend(p);
      valid_.at<std::uint8_t>(v, u) = 255;
    }
  // Each face cropped to what the lens needs of it (one pixel of margin for
  // the bilinear lookup), stacked into one atlas with black rows between.
  std::array<int, 6> row_of{}, col0{};
  for (size_t f = 0; f < 6; ++f) {
    if (box[f].isEmpty()) continue;
    // The crop may reach two pixels past the face's own edges: a slightly
    // wider frustum, so the lookup near a seam never reads a neighbour.
    const int c0 = std::max(-2, static_cast<int>(std::floor(box[f].min().x())) - 1);
    const int c1 = std::min(face_px + 1, static_cast<int>(std::ceil(box[f].max().x())) + 1);
    const int r0 = std::max(-2, static_cast<int>(std::floor(box[f].min().y())) - 1);
    const int r1 = std::min(face_px + 1, static_cast<int>(std::ceil(box[f].max().y())) + 1);
    Face face;
    face.R_CF = R[f];
    face.k.width = c1 - c0 + 1;
    face.k.height = r1 - r0 + 1;
    face.k.fx = face.k.fy = fpx;
    face.k.cx = c - c0;
    face.k.cy = c - r0;
    face.atlas_row = atlas_height_;
    row_of[f] = atlas_height_ - r0;
    col0[f] = c0;
    atlas_height_ += face.k.height + 2;
    atlas_width_ = std::max(atlas_width_, face.k.width);
    faces_.push_back(face);
  }
  cv::Mat map_x(h, w, CV_32F), map_y(h, w, CV_32F);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int f = face_of.at<std::int8_t>(v, u);
      map_x.at<float>(v, u) = f < 0 ? -10.0f : fu.at<float>(v, u) - static_cast<float>(col0[static_cast<size_t>(f)]);
      map_y.at<float>(v, u) = f < 0 ? -10.0f : fv.at<float>(v, u) + static_cast<float>(row_of[static_cast<size_t>(f)]);
    }
  // OpenCV's fixed-point form of the maps, made once (cv::remap would
  // convert float maps on every call): integer pixel plus a 1/32 fraction
  // for the bilinear lookups, the rounded pixel for the nearest ones.
  cv::convertMaps(map_x, map_y, map_fixed_, map_fraction_, CV_16SC2, false);
  cv::convertMaps(map_x, map_y, map_nearest_, cv::noArray(), CV_16SC2, true);
  range_scale_ = cv::Mat(atlas_height_, atlas_width_, CV_32F, cv::Scalar(0));
  for (const Face& f : faces_)
    for (int y = 0; y < f.k.height; ++y)
      for (int x = 0; x < f.k.width; ++x) {
        const double a = (x - f.k.cx) / f.k.fx, b = (y - f.k.cy) / f.k.fy;
        range_scale_.at<float>(f.atlas_row + y, x) = static_cast<float>(std::sqrt(1 + a * a + b * b));
      }
}

long FisheyeCamera::face_pixels() const {
  long n = 0;
  for (const Face& f : faces_) n += static_cast<long>(f.k.width) * f.k.height;
  return n;
}

RenderedView FisheyeCamera::Render(Renderer& renderer, const Eigen::Isometry3d& X_WC, double near_m, double far_m,
                                   double exposure, bool with_depth) {
  return Remap(RenderFaces(renderer, X_WC, near_m, far_m, exposure, with_depth));
}

RenderedView FisheyeCamera::RenderFaces(Renderer& renderer, const Eigen::Isometry3d& X_WC, double near_m,
                                        double far_m, double exposure, bool with_depth) const {
  return std::move(RenderFaces(renderer, std::vector<Eigen::Isometry3d>{X_WC}, near_m, far_m,
                               std::vector<double>{exposure}, with_depth)
                       .front());
}

std::vector<RenderedView> FisheyeCamera::RenderFaces(Renderer& renderer, const std::vector<Eigen::Isometry3d>& X_WC,
                                                     double near_m, double far_m, const std::vector<double>& exposure,
                                                     bool with_depth) const {
  if (X_WC.size() != exposure.size())
    throw std::invalid_argument("FisheyeCamera::RenderFaces: " + std::to_string(X_WC.size()) + " poses but " +
                                std::to_string(exposure.size()) + " exposures");
  // Face by face, each into its rows of the atlas (measured: one pass of
  // all faces through viewports of one framebuffer was ~15 % slower on
  // llvmpipe than five small ones), all views' faces in one batch.
  std::vector<ViewRequest> requests;
  for (size_t i = 0; i < X_WC.size(); ++i)
    for (const Face& f : faces_) {
      ViewRequest r;
      r.X_WC = X_WC[i];
      r.X_WC.linear() = X_WC[i].linear() * f.R_CF;
      r.k = f.k;
      r.near_m = near_m;
      r.far_m = far_m;
      r.exposure = exposure[i];
      r.with_depth = with_depth;
      requests.push_back(r);
    }
  const std::vector<RenderedView> views = renderer.Render(requests);
  std::vector<RenderedView> atlases(X_WC.size());
  for (size_t i = 0; i < X_WC.size(); ++i) {
    RenderedView& atlas = atlases[i];
    atlas.bgr = cv::Mat(atlas_height_, atlas_width_, CV_8UC3, cv::Scalar::all(0));
    atlas.trail_mask = cv::Mat(atlas_height_, atlas_width_, CV_8UC1, cv::Scalar(0));
    if (with_depth) atlas.depth = cv::Mat(atlas_height_, atlas_width_, CV_32F, cv::Scalar(0));
    for (size_t j = 0; j < faces_.size(); ++j) {
      const Face& f = faces_[j];
      const RenderedView& v = views[i * faces_.size() + j];
      const cv::Rect roi(0, f.atlas_row, f.k.width, f.k.height);
      v.bgr.copyTo(atlas.bgr(roi));
      v.trail_mask.copyTo(atlas.trail_mask(roi));
      if (with_depth) v.depth.copyTo(atlas.depth(roi));
    }
  }
  return atlases;
}

RenderedView FisheyeCamera::Remap(const RenderedView& atlas) const {
  if (atlas.bgr.rows != atlas_height_ || atlas.bgr.cols != atlas_width_)
    throw std::invalid_argument("FisheyeCamera::Remap: not this lens' atlas");
  RenderedView out;
  cv::remap(atlas.bgr, out.bgr, map_fixed_, map_fraction_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  cv::remap(atlas.trail_mask, out.trail_mask, map_nearest_, cv::Mat(), cv::INTER_NEAREST, cv::BORDER_CONSTANT,
            cv::Scalar(0));
  if (!atlas.depth.empty()) {
    // Depth along each face's axis to range along each pixel's ray.
    const cv::Mat range = atlas.depth.mul(range_scale_);
    cv::remap(range, out.depth, map_nearest_, cv::Mat(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  return out;
}

}  // namespace trail::sensors
