#pragma once
/// Scanning laser range finders: the triangle tracker's rig's SICK LMS 291 (a
/// horizontal sweep for obstacles) and Hokuyo URG-04LX (a sagittal sweep of
/// the ground ahead). Beams are cast into the same geometry the cameras see
/// (RayScene); a beam meeting nothing reads the maximum range, so
/// groundstrikes on inclines, hits on grass and bushes appear by themselves.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <opencv2/core.hpp>
#include <vector>

#include "trail/sensors/ray_scene.hpp"
#include "trail/common/random.hpp"
#include "trail/specs/lidar.hpp"

namespace trail::sensors {

using specs::HokuyoUrg04lx;
using specs::LidarSpec;
using specs::SickLms291;


/// One scan. Beam i points at angle_min_rad + i * angle_increment_rad in the
/// scanner's frame.
struct LaserScan {
  double t_s{0};
  double angle_min_rad{0};
  double angle_increment_rad{0};
  float range_min_m{0}, range_max_m{0};
  std::vector<float> ranges;
  /// Ground truth per beam: what the central ray met (and which of
  /// World::instances(), -1 for none or the ground), its noise-free range.
  std::vector<HitKind> truth_kind;
  std::vector<int> truth_instance;
  std::vector<float> truth_range;
};

class Lidar {
 public:
  /// `seed` starts this sensor's own random stream.
  Lidar(const LidarSpec& spec, std::uint64_t seed);
  /// Scans from the vehicle pose X_WV (prepares `scene` around the scanner).
  LaserScan Scan(RayScene& scene, const Eigen::Isometry3d& X_WV, double t_s);
  /// Scanner pose in the vehicle frame.
  const Eigen::Isometry3d& mount() const { return X_VS_; }
  const LidarSpec& spec() const { return spec_; }

 private:
  LidarSpec spec_;
  Eigen::Isometry3d X_VS_;
  common::Rng rng_;
  std::vector<Ray> rays_;  // scratch of Scan(): a scan's rays and their hits
  std::vector<RayHit> hits_;
};

/// A plot of a scan in its own plane (scanner at the centre, its x up the
/// image, 1 m rings): returns coloured by what they met, max-range beams faint.
/// For the SICK that is the view from above, for the sagittal Hokuyo from the side.
cv::Mat PlotScan(const LaserScan& scan, int size_px = 480);

}  // namespace trail::sensors
