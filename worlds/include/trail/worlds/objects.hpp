#pragma once
/// What stands on a world's ground: vegetation placed by rules, obstacles on
/// and beside the trail, a wooden bridge, puddles and mud on the tread. The
/// built-in asset catalogue below gives every mesh's size at scale 1; the
/// asset generator (assets/) builds its meshes to these sizes and the world
/// derives each object's solid shape (for physics and occupancy) from them.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace trail::worlds {

enum class SectionType;

/// What an asset is, which decides where it grows and how it collides.
enum class AssetClass { kTree, kBush, kGrass, kRock, kLog, kBranch, kSplitLog, kBridge, kRobot, kUser };

/// One mesh of the catalogue, with its size at scale 1. The mesh's origin is
/// where it meets the ground (trees, bushes, grass, rocks) or the centre of
/// its axis (logs, branches, rails: along local +x); +z is up.
struct AssetInfo {
  std::string_view name;
  AssetClass asset_class;
  /// Height (m) of the top above the origin.
  double height_m;
  /// Horizontal radius (m) of the whole mesh (a tree's canopy).
  double radius_m;
  /// Radius (m) of the solid part: a trunk, a rock, a log's cross-section.
  double solid_radius_m;
  /// Length (m) along local x of logs, branches, bridge deck and rails.
  double length_m;
};

/// The built-in assets, in a fixed order (their index is an instance's
/// `asset`). Names are the file names of assets/meshes/<name>.obj.
std::span<const AssetInfo> BuiltinAssets();
/// Index of the built-in asset called `name`, or nullopt.
std::optional<int> FindBuiltinAsset(std::string_view name);

/// One placed mesh. Position of its origin in the world; yaw (rad) about +z
/// counter-clockwise from +x; scale per axis of the mesh frame; a tint in
/// about [0.8, 1.2] that varies one instance's colour from the next.
struct Instance {
  std::uint16_t asset{0};
  Eigen::Vector3f position{0, 0, 0};
  float yaw{0};
  Eigen::Vector3f scale{1, 1, 1};
  float tint{1};
};

/// A solid shape for physics and occupancy, in the world frame. Cylinders
/// stand upright (kCylinderZ: radius = half_extents.x, half height =
/// half_extents.z) or lie along their yawed x axis (kCylinderX: half length
/// = half_extents.x, radius = half_extents.y); boxes are yawed about z.
struct Solid {
  enum class Shape { kCylinderZ, kCylinderX, kBox, kSphere };
  Shape shape{Shape::kBox};
  Eigen::Vector3d centre{0, 0, 0};
  Eigen::Vector3d half_extents{0.5, 0.5, 0.5};
  double yaw{0};
  /// Index of the instance this solid belongs to.
  int instance{-1};
  /// True when part of the bridge (deck, posts, rails): not an obstacle.
  bool bridge{false};
  /// True when the point (x, y, z) lies inside.
  bool Contains(const Eigen::Vector3d& p) const;
  /// Lowest and highest z (m) of the solid above (x, y), if it covers (x, y).
  std::optional<std::pair<double, double>> ColumnAt(double x, double y) const;
};

/// What a wheel rolls on.
enum class Surface { kDirt, kGravel, kAsphalt, kLeafLitter, kSnow, kGrass, kMud, kWood, kWetWood };
std::string_view Name(Surface surface);
/// Tyre-ground friction coefficient and rolling-resistance coefficient of
/// a surface, for rubber tyres (vehicle-dynamics handbook ranges: dry
/// asphalt ~0.9, gravel ~0.6, packed dirt ~0.65, dry grass ~0.45, mud ~0.3,
/// packed snow ~0.25, wet wood ~0.35; rolling resistance 0.015 on asphalt
/// to ~0.12 in mud), and the ratio of the resistance to a wheel sliding
/// sideways to its grip along its travel: below 1 on hard ground (the
/// tread's lugs grip along, the rubber scrubs across), above 1 where the
/// tyre sinks in and must push soil aside when it skids (Wong, Theory of
/// Ground Vehicles: bulldozing). A skid-steer robot's effective track in
/// turns follows it: ~1.7x the geometric track on asphalt to ~2x on grass
/// and mud, the range the instantaneous-centre-of-rotation literature fits
/// (Mandow et al. 2007; Kozlowski & Pazderski 2004).
struct SurfaceFriction {
  double mu;
  double rolling;
  double lateral{1.0};
};
SurfaceFriction FrictionOf(Surface surface);

/// Obstacle types of the seeds' runs.
enum class ObstacleType { kRock, kLog, kBranch, kSplitLog };
std::string_view Name(ObstacleType type);
std::optional<ObstacleType> ParseObstacleType(std::string_view name);
template <class E>
std::string AllowedNames();
template <>
std::string AllowedNames<ObstacleType>();

/// An obstacle placed on purpose at a given place along the trail.
struct ObstacleSpec {
  ObstacleType type{ObstacleType::kLog};
  /// Arc length (m) of its centre along the trail. In [0, trail length].
  double s_m{50.0};
  /// Signed lateral offset (m) of its centre from the centreline, + left.
  /// In [-50, 50].
  double lateral_m{0.0};
  /// Yaw (deg) relative to the trail's heading at s: 90 lies across the
  /// trail, 0 along it. In [-360, 360].
  double yaw_deg{90.0};
  /// Height (m) of its underside above the ground. Negative: the type's
  /// default (a fallen branch rests 0.3 m up on its stubs, below the SICK
  /// plane at 0.5 m; everything else lies on the ground). In [-1, 2].
  double height_m{-1.0};
  /// Size relative to the catalogue mesh. In [0.2, 5].
  double scale{1.0};
};

/// Random obstacles beside the trail (never on it unless asked for).
struct ObstacleScatterSpec {
  /// Rocks and logs per km of trail, beside the tread. In [0, 1000].
  double per_km{8.0};
  /// Their nearest point lies at least this far (m) outside the trail's
  /// edge. In [0, 20].
  double min_offset_m{0.4};
  /// Their centres lie at most this far (m) outside it. In [min_offset_m, 50].
  double max_offset_m{2.5};
};

/// How densely a section type is planted. Counts are per unit area of
/// ground within the band around the trail where the asset is placed.
struct VegetationSpec {
  /// Trees per hectare. In [0, 2500] (one per 4 m^2).
  double trees_per_ha{0};
  /// Bushes per hectare. In [0, 10000].
  double bushes_per_ha{0};
  /// Short grass tufts per m^2. In [0, 30].
  double grass_tufts_per_m2{0};
  /// Tall (yellow, dirt-coloured) grass clumps per metre of trail on each
  /// side, right beside the tread (Rasmussen et al. 2011's field sections). In [0, 50].
  double tall_grass_per_m{0};
  /// No tree trunk closer than this (m) to the trail's edge. In [0, 50].
  double tree_clearance_m{1.2};
  /// No bush centre closer than this (m) to the trail's edge. In [0, 50].
  double bush_clearance_m{0.6};
  /// Share of the section's length where one side of the trail is a hedge —
  /// a dense line of bushes 1-3 m tall with a tree every 8 m or so,
  /// hedge_offset_m beyond the tread's edge — and the other side open (no
  /// trees or bushes there): field trails along hedgerows, and with the
  /// mixed section's trees behind the hedge a wood's edge, as in most of
  /// the Freiburg Forest photographs. Stretches of 30-90 m, each on or off
  /// and its side drawn from the world's seed. In [0, 1].
  double hedge_fraction{0};
  /// Distance (m) from the tread's edge to the hedge's near side. In [0.3, 20].
  double hedge_offset_m{1.5};
  /// A verge of yellow, dry grass this wide (m, on average; it wanders
  /// between 0.6 and 1.4 times it along the trail) on each side of the
  /// tread, its colour the tread's own a little yellower, beyond it the
  /// section's ground: the late-summer field of Rasmussen et al. 2011,
  /// whose "yellow grass growing beside the trail" the k-means clustering
  /// grouped with the trail's dirt. With the tall grass (tall_grass_per_m)
  /// standing in it. In [0, 5]; 0: none.
  double verge_width_m{0};
  /// Share of the ground beside the trail under last autumn's leaves, in
  /// patches of a few metres (value noise from the world's seed), the rest
  /// the season's own ground: a broadleaf forest's floor in summer, where
  /// the herbs cover only part of it. The leaves are the spring forest
  /// floor's brown (BorderAlbedo); spring's and winter's forests are all
  /// leaves already. In [0, 1]; 0: none.
  double leaf_litter_fraction{0};
  /// How far (m) the floor's leaves reach onto the tread from each edge,
  /// fading to none there, where the floor beside it is under leaves
  /// (leaf_litter_fraction's patches): a forest trail's edges, which feet
  /// and wheels do not sweep. The trail's mask stays the tread's. In
  /// [0, 1]; 0: none.
  double tread_litter_m{0};
  /// Share of the section's trees that are conifers (spruce; the rest
  /// beech and birch, in the section type's own proportions): the default
  /// is the type's own mix (field 0.2, mixed wood 0.3, forest 0.65, campus
  /// 0, park 0.4); Freiburg's hedgerows and woods' edges are broadleaf. In
  /// [0, 1].
  double conifer_fraction{0.2};
};

/// Vegetation rules of every section type; how far from the trail they reach.
struct VegetationSpecs {
  VegetationSpec field{.trees_per_ha = 4, .bushes_per_ha = 40, .grass_tufts_per_m2 = 2.0, .tall_grass_per_m = 5.0};
  VegetationSpec mixed{.trees_per_ha = 250, .bushes_per_ha = 1200, .grass_tufts_per_m2 = 0.8,
                       .tall_grass_per_m = 0.5, .tree_clearance_m = 0.8, .bush_clearance_m = 0.4,
                       .conifer_fraction = 0.3};
  VegetationSpec forest{.trees_per_ha = 700, .bushes_per_ha = 150, .grass_tufts_per_m2 = 0.2,
                        .tall_grass_per_m = 0, .tree_clearance_m = 1.0, .conifer_fraction = 0.65};
  VegetationSpec campus{.trees_per_ha = 25, .bushes_per_ha = 30, .grass_tufts_per_m2 = 0, .tall_grass_per_m = 0,
                        .tree_clearance_m = 2.0, .bush_clearance_m = 1.5, .conifer_fraction = 0};
  VegetationSpec park{.trees_per_ha = 60, .bushes_per_ha = 200, .grass_tufts_per_m2 = 0.6, .tall_grass_per_m = 1.0,
                      .tree_clearance_m = 1.5, .conifer_fraction = 0.4};
  /// Trees and bushes grow within this distance (m) of the centreline. In [5, 500].
  double tree_band_m{45.0};
  /// Grass tufts are placed within this distance (m); beyond, the ground's
  /// texture stands for them. In [1, 100].
  double grass_band_m{14.0};
  /// Turns off all vegetation (bare worlds for tests and baselines).
  bool enabled{true};

  const VegetationSpec& For(SectionType type) const;
};

/// The park's wooden bridge (Rasmussen et al. 2011): a straight deck of planks across a
/// gully, railings on vertical supports either side.
struct BridgeSpec {
  /// Length (m) of the deck; 0: no bridge. The bridge is built in the first
  /// park section that holds it with 10 m to spare at both ends. In [0, 500].
  double length_m{60.0};
  /// Arc length (m) where the deck begins; negative: centred in that section.
  double s_m{-1.0};
  /// Deck width (m), also the trail's width on it. In [1, 5].
  double width_m{1.8};
  /// Depth (m) of the gully the bridge spans, at its middle. In [0, 20].
  double gully_depth_m{2.5};
  /// Height (m) of the top rail above the deck. In [0.5, 2].
  double railing_height_m{1.0};
  /// Spacing (m) of the vertical railing supports. In [0.5, 10].
  double post_spacing_m{2.0};
};

/// A wet or soft patch on the tread.
struct TreadPatch {
  enum class Kind { kPuddle, kMud };
  Kind kind{Kind::kMud};
  double s{0};                      ///< arc length (m) of its centre
  Eigen::Vector2d centre{0, 0};     ///< (m)
  double heading{0};                ///< rad, of its long axis (the trail's)
  double radius_along_m{1.0};       ///< semi-axes (m)
  double radius_across_m{0.5};
  double phase{0};                  ///< rad, of the wobble of its edge
  /// 0..1: how much of (x, y) the patch covers, with a soft, irregular edge.
  double CoverAt(const Eigen::Vector2d& p) const;
};

/// A sharp turn of the trail around a tree.
struct SharpTurn {
  double s_begin{0}, s_end{0};  ///< arc lengths (m) of the curve
  double curvature{0};          ///< signed (1/m), + to the left
  int tree_instance{-1};        ///< the tree on its inside
};

/// The built bridge.
struct Bridge {
  double s_begin{0}, s_end{0};  ///< arc lengths (m) of the deck's ends
  double width_m{1.8};
  double deck_z_begin{0}, deck_z_end{0};  ///< heights (m) of the deck's top at its ends
  /// Height (m) of the deck's top at arc length s on it.
  double DeckHeightAt(double s) const;
};

/// An obstacle in the world (from the spec or scattered).
struct Obstacle {
  ObstacleType type{ObstacleType::kRock};
  double s{0};          ///< arc length (m) of the nearest trail point
  double lateral{0};    ///< signed offset (m) of its centre, + left
  int instance{-1};     ///< its mesh instance
  int solid{-1};        ///< its solid
  double bottom_m{0};   ///< height (m) of its underside above the ground
  double top_m{0};      ///< height (m) of its top above the ground
  bool on_trail{false}; ///< its footprint reaches onto the tread
  bool placed{false};   ///< from the spec, not scattered
};

/// A user's own mesh (glTF, OBJ, anything assimp reads) placed beside or on
/// the trail from a scenario.
struct PropSpec {
  /// Mesh file; relative paths are relative to the scenario file.
  std::string mesh;
  /// Arc length (m) and signed lateral offset (m, + left) of its origin.
  /// s in [0, trail length], lateral in [-100, 100].
  double s_m{0.0};
  double lateral_m{0.0};
  /// Yaw (deg) relative to the trail's heading. In [-360, 360].
  double yaw_deg{0.0};
  /// Uniform scale of the mesh. In (0, 100].
  double scale{1.0};
  /// Radius (m) and height (m) of an upright cylinder that stands for it in
  /// physics and occupancy queries; radius 0: not solid. Both in [0, 50].
  double solid_radius_m{0.0};
  double solid_height_m{1.0};
  /// Or a box of this size (m: along the prop's x, y and z, standing on its
  /// origin, yawed with it); all zero: no box. Each in [0, 50]; not both.
  Eigen::Vector3d solid_box_m{0.0, 0.0, 0.0};
};

}  // namespace trail::worlds
