#pragma once
/// The world's geometry for ray casting (Embree): the terrain's triangles
/// and every instance's full-detail mesh — the same triangles the cameras
/// draw near the robot, grass blades and bush and tree crowns included —
/// baked per square cell of the world when it first comes within a
/// sensor's reach, freed when it has been out of use for a while.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "trail/worlds/world.hpp"

namespace trail::sensors {

/// What a ray met.
enum class HitKind : std::uint8_t {
  kNone = 0,        ///< nothing within range
  kGround = 1,      ///< the terrain (tread or border)
  kVegetation = 2,  ///< a tree, bush or grass mesh
  kObstacle = 3,    ///< a rock, log, branch, split log or prop
  kBridge = 4,      ///< deck, post or rail of the bridge
};

struct RayHit {
  /// Distance (m) along the unit direction; infinity when kind is kNone.
  float range{0};
  HitKind kind{HitKind::kNone};
  /// Index into World::instances() (-1 for the ground or no hit).
  int instance{-1};
  /// Unit geometric normal of the surface hit, facing the ray.
  Eigen::Vector3f normal{0, 0, 1};
};

/// One ray of a batch: origin + t dir (dir of unit length), t in [t_min, t_max].
struct Ray {
  Eigen::Vector3d origin, dir;
  double t_min{0}, t_max{0};
};

class RayScene {
 public:
  /// Loads each asset's full-detail mesh (built-in or prop, as the renderer
  /// does; throws MeshError for a bad file). Cells are `cell_m` square.
  explicit RayScene(const worlds::World& world, double cell_m = 8.0);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  /// Makes sure every triangle within `radius` (m, horizontally) of
  /// `centre` is in the scene; re-forms the set of cells when it is not.
  void Prepare(const Eigen::Vector3d& centre, double radius);
  /// Nearest hit along origin + t dir (dir of unit length) for t in
  /// [t_min, t_max]; only geometry Prepare()d is seen.
  RayHit Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min, double t_max) const;
  /// The nearest hit of each ray, as Cast() finds it, traced together:
  /// rays from one place in neighbouring directions (a scan's beams) share
  /// their way through the scene in 16-wide packets. `hits` is resized.
  void Cast(const std::vector<Ray>& rays, std::vector<RayHit>& hits) const;

  /// How often the set of cells was re-formed, and what it holds now.
  int rebuilds() const;
  int cells_in_window() const;
  long triangles_in_window() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trail::sensors
