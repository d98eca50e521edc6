#include "trail/specs/fisheye.hpp"

#include <cmath>

#include "trail/common/validation.hpp"

namespace trail::specs {

std::string_view Name(LensModel model) {
  switch (model) {
    case LensModel::kEquidistant: return "equidistant";
    case LensModel::kEquisolid: return "equisolid";
    case LensModel::kKannalaBrandt: return "kannala_brandt";
    case LensModel::kScaramuzza: return "scaramuzza";
  }
  return "?";
}

void FisheyeLensSpec::Validate() const {
  auto check = [](bool ok, const std::string& key, double v, const std::string& rule) {
    common::Require(ok, key, v, "must be " + rule);
  };
  check(width >= 16 && width <= 4096, "width", width, "in [16, 4096]");
  check(height >= 16 && height <= 4096, "height", height, "in [16, 4096]");
  check(focal_px >= 20 && focal_px <= 5000, "focal_px", focal_px, "in [20, 5000]");
  check(fov_deg >= 10 && fov_deg <= 270, "fov_deg", fov_deg, "in [10, 270]");
  check(cx < 0 || cx < width, "cx", cx, "negative (the centre) or inside the image");
  check(cy < 0 || cy < height, "cy", cy, "negative (the centre) or inside the image");
  for (double k : kb) check(std::isfinite(k) && std::abs(k) <= 10, "kb", k, "each in [-10, 10]");
  for (double a : pol) check(std::isfinite(a), "pol", a, "a list of finite numbers");
  if (model == LensModel::kScaramuzza && !pol.empty())
    check(pol[0] > 0, "pol", pol[0], "a list whose a0 is positive (+z is the optical axis)");
  if (model == LensModel::kEquisolid)
    check(fov_deg < 360, "fov_deg", fov_deg, "below 360 for the equisolid model");
}

void FisheyeRigSpec::Validate() const {
  auto check = [](bool ok, const std::string& key, double v, const std::string& rule) {
    common::Require(ok, key, v, "must be " + rule);
  };
  common::Within("lens", [&] { lens.Validate(); });
  check(position_m.allFinite() && position_m.z() > 0, "position_m.z", position_m.z(), "positive (above the ground)");
  check(baseline_m >= 0 && baseline_m <= 2, "baseline_m", baseline_m, "in [0, 2]");
  check(rate_hz > 0 && rate_hz <= 100, "rate_hz", rate_hz, "in (0, 100]");
  check(cube_face_px >= 64 && cube_face_px <= 2048, "cube_face_px", cube_face_px, "in [64, 2048]");
  check(near_m > 0 && near_m < far_m, "near_m", near_m, "positive and below far_m");
  check(far_m <= 5000, "far_m", far_m, "at most 5000");
  common::Within("effects", [&] { effects.Validate(); });
}

Eigen::Isometry3d FisheyeRigSpec::Mount(bool left) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = position_m + Eigen::Vector3d(0, (left ? 0.5 : -0.5) * baseline_m, 0);
  // Camera x along travel (+x_V), y to the right (-y_V), z down (-z_V).
  X.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return X;
}

}  // namespace trail::specs
