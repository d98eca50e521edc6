#pragma once
/// A procedural trail world: terrain heightfield, trail centreline with a
/// width profile, and the colours of tread and grass. Pure data and geometry,
/// deterministic from WorldSpec::seed; no GL, no physics.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace trail::worlds {

/// Terrain shape. Heights are in metres above the world origin's datum.
struct TerrainSpec {
  /// Grid spacing (m) of the heightfield. Must be in [0.05, 2].
  double cell_size_m{0.25};
  /// Terrain extends this far (m) beyond the trail's bounding box. >= 5.
  double margin_m{40.0};
  /// Amplitude (m) of the long undulations. In [0, 20].
  double undulation_amplitude_m{1.2};
  /// Wavelength (m) of the long undulations. In [10, 1000].
  double undulation_wavelength_m{80.0};
  /// Amplitude (m) of the short-scale roughness. In [0, 0.5].
  double roughness_amplitude_m{0.02};
  /// Wavelength (m) of the short-scale roughness. In [0.5, 20].
  double roughness_wavelength_m{2.0};
};

/// Trail centreline and width profile.
struct TrailSpec {
  /// Length (m) of the centreline. In [10, 20000].
  double length_m{250.0};
  /// Spacing (m) of the centreline samples. In [0.05, 2].
  double sample_spacing_m{0.25};
  /// Mean trail width (m). Must lie in [width_min_m, width_max_m].
  double width_mean_m{1.2};
  /// Narrowest trail width (m). > 0.
  double width_min_m{0.8};
  /// Widest trail width (m). >= width_min_m, <= 10.
  double width_max_m{1.6};
  /// Wavelength (m) of the width variation. In [1, 1000].
  double width_wavelength_m{30.0};
  /// Largest absolute curvature (1/m) of the centreline. In [0, 1].
  double curvature_max_per_m{0.06};
  /// Typical wavelength (m) of the curvature process. In [5, 2000].
  double curvature_wavelength_m{50.0};
  /// Straight run (m) at the start, where the robot is placed. In [0, length_m].
  double straight_start_m{8.0};
};

/// Surface albedos (linear RGB in [0, 1]).
struct AppearanceSpec {
  /// Albedo of the trail tread (dirt).
  Eigen::Vector3d tread_albedo{0.34, 0.26, 0.18};
  /// Albedo of the grass beside the trail.
  Eigen::Vector3d grass_albedo{0.10, 0.19, 0.05};
  /// Relative amplitude of the albedo's spatial variation. In [0, 1].
  double texture_contrast{0.35};
};

/// Everything that defines a world. Same spec -> same world, bit for bit.
struct WorldSpec {
  /// Seed of the world's random streams.
  std::uint64_t seed{1};
  TerrainSpec terrain;
  TrailSpec trail;
  AppearanceSpec appearance;

  /// Throws std::invalid_argument naming the key, the value and the rule.
  void Validate() const;
};

/// A regular heightfield. Vertex (i, j) lies at (origin + (i, j) * cell).
/// Each cell is split into two triangles along the diagonal from (i+1, j) to
/// (i, j+1), the same split as btHeightfieldTerrainShape's default, so the
/// rendered and the simulated ground are one surface.
class Heightfield {
 public:
  Heightfield() = default;
  Heightfield(Eigen::Vector2d origin, double cell, int nx, int ny);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double cell() const { return cell_; }
  const Eigen::Vector2d& origin() const { return origin_; }
  /// Height (m) of vertex (i, j); i along x, j along y.
  float& at(int i, int j) { return heights_[static_cast<size_t>(j) * nx_ + i]; }
  float at(int i, int j) const { return heights_[static_cast<size_t>(j) * nx_ + i]; }
  /// Row-major heights, x fastest (the layout Bullet reads).
  const std::vector<float>& data() const { return heights_; }
  /// Lowest and highest vertex (m).
  float min_height() const;
  float max_height() const;
  /// Position (m) of vertex (i, j) in the world frame.
  Eigen::Vector3d Vertex(int i, int j) const;
  /// Height (m) of the triangulated surface at (x, y); clamped to the grid.
  double HeightAt(double x, double y) const;
  /// Upward unit normal of the triangulated surface at (x, y).
  Eigen::Vector3d NormalAt(double x, double y) const;

 private:
  Eigen::Vector2d origin_{0, 0};
  double cell_{1.0};
  int nx_{0}, ny_{0};
  std::vector<float> heights_;
};

/// The trail point nearest to a query point.
struct TrailPoint {
  /// Arc length (m) of the nearest centreline point.
  double s{0};
  /// Nearest centreline point (m), in the ground plane.
  Eigen::Vector2d centre{0, 0};
  /// Signed lateral offset (m) of the query point, positive to the left of
  /// the direction of travel.
  double lateral{0};
  /// Heading (rad) of the centreline at s, counter-clockwise from +x.
  double heading{0};
  /// Trail width (m) at s.
  double width{0};
};

/// A trail centreline sampled at equal arc-length steps, with its width.
class Trail {
 public:
  Trail() = default;
  /// `points` are centreline samples `spacing` apart; `widths` one per point.
  Trail(std::vector<Eigen::Vector2d> points, std::vector<double> widths, double spacing);

  /// Total arc length (m).
  double length() const { return spacing_ * static_cast<double>(points_.size() - 1); }
  double spacing() const { return spacing_; }
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  const std::vector<double>& widths() const { return widths_; }

  /// Centreline point (m) at arc length s (clamped to [0, length]).
  Eigen::Vector2d PointAt(double s) const;
  /// Heading (rad) at arc length s.
  double HeadingAt(double s) const;
  /// Width (m) at arc length s.
  double WidthAt(double s) const;
  /// Nearest centreline point to p over the whole trail.
  TrailPoint Nearest(const Eigen::Vector2d& p) const;
  /// Nearest centreline point to p among arc lengths [s_lo, s_hi].
  TrailPoint Nearest(const Eigen::Vector2d& p, double s_lo, double s_hi) const;
  /// True when p is within half the local width of the centreline and its
  /// nearest point is not beyond either end of the trail.
  bool IsOnTrail(const Eigen::Vector2d& p) const;

 private:
  std::vector<Eigen::Vector2d> points_;
  std::vector<double> widths_;
  double spacing_{1.0};
};

/// A generated world.
class World {
 public:
  /// Builds the world of `spec`; throws std::invalid_argument if the spec is
  /// invalid.
  static World Generate(const WorldSpec& spec);
  /// Assembles a world from given parts (hand-made worlds in tests and tools).
  World(WorldSpec spec, Heightfield terrain, Trail trail);

  const WorldSpec& spec() const { return spec_; }
  const Heightfield& terrain() const { return terrain_; }
  const Trail& trail() const { return trail_; }

  /// Ground point (m) at (x, y).
  Eigen::Vector3d GroundAt(const Eigen::Vector2d& p) const;
  /// For every heightfield vertex (x fastest), the signed distance (m) to
  /// the trail's edge (negative on the tread; the trail's ends are cut square)
  /// and the arc length s (m) of the nearest centreline point. Vertices
  /// farther than `radius_m` from the centreline get edge distance
  /// `radius_m` and s = -1.
  struct TrailField {
    std::vector<float> edge_distance_m;
    std::vector<float> s_m;
  };
  TrailField ComputeTrailField(double radius_m) const;
  /// 64-bit FNV-1a hash of every height and centreline sample: two worlds
  /// with the same hash are, for all practical purposes, the same world.
  std::uint64_t Hash() const;

 private:
  WorldSpec spec_;
  Heightfield terrain_;
  Trail trail_;
};

}  // namespace trail::worlds
