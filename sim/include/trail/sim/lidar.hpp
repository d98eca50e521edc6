#pragma once
/// Scanning laser range finders: the seed-000 rig's SICK LMS 291 (a
/// horizontal sweep for obstacles) and Hokuyo URG-04LX (a sagittal sweep of
/// the ground ahead). Beams are cast into the same geometry the cameras see
/// (RayScene); a beam meeting nothing reads the maximum range, so
/// groundstrikes on inclines, hits on grass and bushes appear by themselves.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <opencv2/core.hpp>
#include <vector>

#include "trail/sim/ray_scene.hpp"
#include "trail/worlds/random.hpp"

namespace trail::sim {

struct LidarSpec {
  /// Name in reports and file names.
  std::string name{"sick"};
  /// Scan origin in the vehicle frame (m): x forward, y left, z up from the
  /// ground under the robot's centre.
  Eigen::Vector3d position_m{0.55, 0.0, 0.5};
  /// Orientation of the scanner: roll about x, then pitch about y (positive
  /// tilts the scan plane down), then yaw about z (deg); each in [-180, 180].
  /// Beams sweep the scanner's x-y plane counter-clockwise from -fov/2; a
  /// roll of 90 deg makes the sweep sagittal (positive angles upwards).
  double roll_deg{0}, pitch_deg{0}, yaw_deg{0};
  /// Field of view and angular step (deg). fov in (0, 360], step in [0.01, 10].
  double fov_deg{180.0};
  double step_deg{1.0};
  /// Shortest and longest range (m): returns nearer than min read 0 (the
  /// devices' error code), no return reads max. 0 <= min < max <= 100.
  double min_range_m{0.05};
  double max_range_m{8.0};
  /// Scans per second; must divide the physics rate. In (0, 200].
  double rate_hz{75.0};
  /// Range noise: Gaussian with sigma = max(noise_sigma_m, noise_fraction *
  /// range). noise_sigma_m in [0, 1], noise_fraction in [0, 0.2].
  double noise_sigma_m{0.01};
  double noise_fraction{0.0};
  /// Ranges are reported in steps of this (m). In [0, 0.1]; 0: exact.
  double resolution_m{0.001};
  /// Full-angle beam divergence (mrad). In [0, 50]. 0: one ray per beam;
  /// otherwise five rays across the beam's footprint and the first echo.
  double beam_divergence_mrad{0.0};

  int beams() const;
  /// Throws std::invalid_argument naming `key` (e.g. "lidars[0]") and the field.
  void Validate(const std::string& key = "lidar") const;
};

/// SICK LMS 291 as on seed 000's robot: horizontal, 0.5 m high at the front,
/// 180 deg at 1 deg, 8 m (mm mode), ~1 cm noise, 75 Hz, 4.4 mrad divergence.
LidarSpec SickLms291();
/// Hokuyo URG-04LX in a sagittal mount at the front: 240 deg at 0.36 deg,
/// 4 m, 10 Hz, 1 cm or 1 % noise.
LidarSpec HokuyoUrg04lx();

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
  worlds::Rng rng_;
};

/// A plot of a scan in its own plane (scanner at the centre, its x up the
/// image, 1 m rings): returns coloured by what they met, max-range beams faint.
/// For the SICK that is the view from above, for the sagittal Hokuyo from the side.
cv::Mat PlotScan(const LaserScan& scan, int size_px = 480);

}  // namespace trail::sim
