#pragma once
/// A procedural trail world: terrain heightfield, trail centreline with a
/// width profile and ragged borders sunk into a shallow trough, sections
/// (field, mixed, forest, campus, park) with their tread materials, and the
/// season. Pure data and geometry, deterministic from WorldSpec::seed; no GL,
/// no physics.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trail/worlds/objects.hpp"

namespace trail::worlds {

/// Kinds of trail section: Rasmussen et al. 2011's field, mixed and forest, and the live
/// runs' campus (asphalt path through lawn) and park (gravel path).
enum class SectionType { kField, kMixed, kForest, kCampus, kPark };
/// Tread materials.
/// kSand: a sandy farm track, ochre loam with grey grit in patches (the
/// Freiburg Forest photographs' field tracks).
enum class Material { kDirt, kGravel, kAsphalt, kLeafLitter, kSnow, kSand };
/// Seasons: the papers' late summer and late winter (dormant vegetation:
/// straw grass, dry leaves on beech and oak, leaf fall on forest trails),
/// and early spring as in central Europe's lowlands (last year's grass,
/// olive brown, with new green coming through in patches,
/// broadleaf trees and hedges bare, last autumn's leaves on the forest floor).
enum class Season { kSummer, kWinter, kSpring };

std::string_view Name(SectionType type);
std::string_view Name(Material material);
std::string_view Name(Season season);
/// The value named `name`, or nullopt; AllowedNames lists the names.
std::optional<SectionType> ParseSectionType(std::string_view name);
std::optional<Material> ParseMaterial(std::string_view name);
std::optional<Season> ParseSeason(std::string_view name);
/// "field, mixed, ..." for SectionType, Material or Season.
template <class E>
std::string AllowedNames();
template <>
std::string AllowedNames<SectionType>();
template <>
std::string AllowedNames<Material>();
template <>
std::string AllowedNames<Season>();

/// The tread material a section has unless told otherwise.
Material DefaultMaterial(SectionType type, Season season);
/// Diffuse albedo (linear RGB) of a tread material: packed dirt ~0.2-0.35,
/// gravel ~0.4, asphalt ~0.1, leaf litter ~0.2, old snow ~0.8, sand an
/// ochre ~0.2.
Eigen::Vector3d MaterialAlbedo(Material material);
/// How a tread material is textured at centimetre scale, for a renderer:
/// the share of its fine texture that is stones (pebbles, grit) rather than
/// soil-like noise, and the texture's relative amplitude.
struct MaterialTexture {
  double stones = 0;
  double amplitude = 0;
  /// The share of the tread that is grey grit in patches of about a metre
  /// (worn through to the gravel bed), where the rest is the material's colour.
  double grit = 0;
};
MaterialTexture TextureOf(Material material);
/// Albedo of the ground beside the trail: green grass or moss in summer,
/// dormant straw-coloured grass and leaf fall in winter (low contrast with
/// dirt, as in Rasmussen et al. 2011's winter runs), new grass in the open
/// and old leaves in the wood in spring.
Eigen::Vector3d BorderAlbedo(SectionType type, Season season);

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
  /// The undulations are scaled down until no 4 m stretch of the trail is
  /// steeper than this grade (rise over run). In (0, 1].
  double max_grade{0.12};
  /// Crests across the trail per km: a raised-cosine hump that gives the
  /// incline ahead where a horizontal lidar 0.5 m up strikes the ground
  /// (Rasmussen et al. 2009, III-A) and the crest beyond it. In [0, 100].
  double crests_per_km{6.0};
  /// Height (m) and length along the trail (m) of a crest. Height in [0, 5],
  /// length in [2, 200].
  double crest_height_m{0.5};
  double crest_length_m{12.0};
  /// Largest cross grade of the ground across the trail (side slope); its
  /// sign and size wander along the trail. In [0, 1].
  double side_slope_max{0.04};
  /// Drop-offs beside the trail: a ditch of this depth (m) beginning
  /// dropoff_offset_m from the centreline on the right, dropoff_width_m wide,
  /// present along a fraction dropoff_fraction of the trail. Depth in [0, 5].
  double dropoff_depth_m{0.8};
  double dropoff_offset_m{2.0};
  double dropoff_width_m{3.0};
  double dropoff_fraction{0.15};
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
  /// Depth (m) of the tread below its borders (Rasmussen et al. 2011: trails are worn a
  /// few centimetres into the ground). In [0, 0.5].
  double trough_depth_m{0.04};
  /// Amplitude (m) of the bumps of the ground cover beside a tread worn
  /// smooth (clumps, tussocks, roots): zero-mean, at the terrain grid's
  /// finest scale (~0.5 m), so the borders stand as high as the tread on
  /// average and differ from it in roughness only (the Kinect paper's normal cue).
  /// None on the tread, all of it 0.25 m beyond its edge. In [0, 0.2].
  double border_roughness_m{0.0};
  /// Amplitude (m) of each border's wander about its nominal line (ragged,
  /// indistinct edges). In [0, 0.5], below width_min_m / 4.
  double border_raggedness_m{0.05};
  /// Wavelength (m) of that wander. In [0.2, 20].
  double border_ragged_wavelength_m{0.7};
  /// Straight runs per km: stretches of straight_run_length_m where the
  /// curvature fades to zero (over 8 m either side). In [0, 50]; length in
  /// [2, 500].
  double straight_runs_per_km{3.0};
  double straight_run_length_m{25.0};
  /// Sharp turns around a tree per km: arcs of sharp_turn_radius_m through
  /// sharp_turn_angle_deg, sharper than curvature_max_per_m, with a tree on
  /// the inside. In [0, 50].
  double sharp_turns_per_km{2.0};
  /// Radius (m) of a sharp turn. In [2, 50], above width_max_m.
  double sharp_turn_radius_m{4.0};
  /// Angle (deg) a sharp turn turns through. In [10, 180].
  double sharp_turn_angle_deg{90.0};
  /// Puddles and mud patches on the tread per km (none on asphalt or snow).
  /// Each in [0, 500].
  double puddles_per_km{6.0};
  double mud_patches_per_km{8.0};
};

/// One section of the trail, in order from its start.
struct SectionSpec {
  SectionType type{SectionType::kField};
  /// Length (m) along the trail; the last section runs to the trail's end.
  /// In (0, 20000].
  double length_m{100.0};
  /// Tread material; the section type's default when not given.
  std::optional<Material> material;
  /// Mean trail width (m) in this section: the trail's width profile and
  /// its borders' raggedness scaled by width_m / trail.width_mean_m there,
  /// blended over appearance.section_blend_m at the section's ends (a field
  /// singletrack). Not given: the trail's own. In [0.2, trail.width_mean_m]: a section
  /// narrows the trail (for a wider one, widen the trail and narrow the
  /// rest).
  std::optional<double> width_m;
};

/// Surface albedos (linear RGB in [0, 1]).
struct AppearanceSpec {
  /// Relative amplitude of the albedo's spatial variation. In [0, 1].
  double texture_contrast{0.35};
  /// Length (m) over which albedos blend at a section boundary. In [0, 100].
  double section_blend_m{6.0};
  /// How far the tread's albedo is from the ground's beside it: 1 the
  /// material's own, 0 the border's (no colour contrast left, only texture,
  /// shade and structure). In [0, 1]. The low-contrast stress knob.
  double tread_contrast{1.0};
  /// Share of a broadleaf crown open to what lies behind it: the gaps
  /// between leaf clumps, a bare crown's twigs in winter (the renderer cuts
  /// holes of 0.3-1 m where the crown's noise is below it; the crowns'
  /// shade on the ground and the lidars' hits stay those of a solid
  /// crown). 0: solid crowns. In [0, 0.95].
  double crown_openness{0.0};
  /// Bare broadleaf crowns and bushes drawn as masses of twigs: fine twigs
  /// against the sky at the crowns' gaps and rims, the deeper twigs between
  /// them in the mass's own shade (the renderer's fragments; the shade on
  /// the ground and the lidars' hits stay those of solid crowns). Bare are
  /// spring's crowns, and winter's where crown_openness > 0 (solid winter
  /// crowns keep dry leaves). false: bare crowns are shells of their
  /// twigs' colour, holed only by crown_openness. No effect in summer.
  bool bare_twigs{true};
};

/// Everything that defines a world. Same spec -> same world, bit for bit.
struct WorldSpec {
  /// Seed of the world's random streams.
  std::uint64_t seed{1};
  TerrainSpec terrain;
  TrailSpec trail;
  AppearanceSpec appearance;
  Season season{Season::kSummer};
  /// Sections along the trail. Empty: a random sequence of field, mixed and
  /// forest sections of mean length section_length_mean_m.
  std::vector<SectionSpec> sections;
  /// Mean length (m) of generated sections. In [5, 20000].
  double section_length_mean_m{80.0};
  /// Vegetation rules per section type.
  VegetationSpecs vegetation;
  /// Obstacles placed on purpose, and scattered ones.
  std::vector<ObstacleSpec> obstacles;
  ObstacleScatterSpec obstacle_scatter;
  /// The park's bridge.
  BridgeSpec bridge;
  /// The user's own meshes.
  std::vector<PropSpec> props;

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
  /// Nominal trail width (m) at s.
  double width{0};
  /// Distances (m) from the centreline to the left and right borders at s,
  /// ragged: about width / 2 each.
  double left_edge{0}, right_edge{0};
};

/// A stretch of trail with one section type and tread material.
struct SectionRun {
  double s_begin{0}, s_end{0};
  SectionType type{SectionType::kField};
  Material material{Material::kDirt};
  /// The trail's width there as a share of its own (SectionSpec::width_m).
  double width_scale{1.0};
};

/// A trail centreline sampled at equal arc-length steps, with its width.
class Trail {
 public:
  Trail() = default;
  /// `points` are centreline samples `spacing` apart; `widths` one per point.
  /// `ragged_left` / `ragged_right` (one per point, or empty for straight
  /// borders) move each border outwards (m) from width / 2.
  Trail(std::vector<Eigen::Vector2d> points, std::vector<double> widths, double spacing,
        std::vector<double> ragged_left = {}, std::vector<double> ragged_right = {});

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
  /// Distances (m) of the left and right borders from the centreline at s.
  std::pair<double, double> EdgesAt(double s) const;
  /// The trail's outline between arc lengths s0 < s1, sampled every `step`
  /// metres: the right border from s0 to s1, then the left border back, a
  /// closed counter-clockwise polygon in the ground plane.
  std::vector<Eigen::Vector2d> Polygon(double s0, double s1, double step = 0.25) const;
  /// Sets the width to `width` and straightens both borders over [s0, s1]
  /// (a bridge deck), blending back over 1 m at each end.
  void SetStraightWidth(double s0, double s1, double width);
  /// Multiplies the width and both borders' raggedness at each sample by
  /// scale_at(s) (the sections' widths).
  void ScaleWidths(const std::function<double(double)>& scale_at);
  /// Nearest centreline point to p over the whole trail.
  TrailPoint Nearest(const Eigen::Vector2d& p) const;
  /// Nearest centreline point to p among arc lengths [s_lo, s_hi].
  TrailPoint Nearest(const Eigen::Vector2d& p, double s_lo, double s_hi) const;
  /// The trail as a robot at `here` heading `yaw_rad` sees it (Rasmussen et
  /// al. 2011's state, the bed's ground truth): its width, its curvature
  /// over s +- 0.5 m (+ turning left), the centreline's offset left of the
  /// robot and its direction relative to the robot's heading
  /// (counter-clockwise).
  struct LocalState {
    double w_m{0}, kappa_per_m{0}, dx_m{0}, theta_rad{0};
  };
  LocalState StateSeenFrom(const TrailPoint& here, double yaw_rad) const;
  /// True when p is within half the local width of the centreline and its
  /// nearest point is not beyond either end of the trail.
  bool IsOnTrail(const Eigen::Vector2d& p) const;

 private:
  std::vector<Eigen::Vector2d> points_;
  std::vector<double> widths_;
  std::vector<double> ragged_left_, ragged_right_;
  double spacing_{1.0};
};

/// A generated world.
/// The most ground-grid cells a world may have (see World::TerrainCells):
/// a world costs about 30 bytes a cell with its vegetation (a 10 km trail
/// about 140 million cells and 4 GB; docs/reliability.md).
inline constexpr long long kMaxTerrainCells = 200'000'000;

class World {
 public:
  /// Builds the world of `spec`; throws std::invalid_argument if the spec is
  /// invalid.
  static World Generate(const WorldSpec& spec);
  /// The cells of the ground grid `spec` makes (the trail's bounding box
  /// plus terrain.margin_m, at terrain.cell_size_m): what sizes a world's
  /// memory. Plans the trail only (milliseconds).
  static long long TerrainCells(const WorldSpec& spec);
  /// Throws common::ValidationError (key trail.length_m) when the ground
  /// grid would have more than kMaxTerrainCells; Generate checks it too.
  static void RequireBoundedSize(const WorldSpec& spec);
  /// Assembles a world from given parts (hand-made worlds in tests and
  /// tools). No sections given: one field section of dirt.
  World(WorldSpec spec, Heightfield terrain, Trail trail, std::vector<SectionRun> sections = {});

  const WorldSpec& spec() const { return spec_; }
  const Heightfield& terrain() const { return terrain_; }
  const Trail& trail() const { return trail_; }
  const std::vector<SectionRun>& sections() const { return sections_; }
  /// The section at arc length s (clamped to the trail).
  const SectionRun& SectionAt(double s) const;
  /// Albedo of the tread at s and of the ground beside it, blended over
  /// appearance.section_blend_m across section boundaries.
  Eigen::Vector3d TreadAlbedoAt(double s) const;
  Eigen::Vector3d BorderAlbedoAt(double s) const;
  /// Albedo of the ground `edge_distance_m` beyond the tread's edge at s:
  /// the border's, or within a section's verge (VegetationSpec::
  /// verge_width_m) its yellow grass (the tread's albedo x (1, 1.08, 0.85)),
  /// fading out over the verge's outer third. On the tread (< 0): the border's.
  Eigen::Vector3d GroundAlbedoAt(double s, double edge_distance_m) const;
  /// The same at the point p of the ground, with the patches that vary
  /// there: on the tread its material's grit (MaterialTexture::grit: grey
  /// of the same luminance, a little brighter), beside it in spring's open
  /// sections the new grass coming through the dormant (BorderAlbedo), in
  /// patches of a few metres, and a section's leaf litter
  /// (VegetationSpec::leaf_litter_fraction). All from the world's seed.
  Eigen::Vector3d TreadAlbedoAt(double s, const Eigen::Vector2d& p) const;
  Eigen::Vector3d GroundAlbedoAt(double s, double edge_distance_m, const Eigen::Vector2d& p) const;
  /// The tread at p, `edge_distance_m` (< 0) from its edge: TreadAlbedoAt(s,
  /// p) with the floor's leaves reaching onto it (VegetationSpec::
  /// tread_litter_m), linearly to none at that depth.
  Eigen::Vector3d TreadAlbedoAt(double s, double edge_distance_m, const Eigen::Vector2d& p) const;
  /// How much of the ground at p is under leaves (VegetationSpec::
  /// leaf_litter_fraction's patches): 0-1.
  double LeafLitterAt(double s, const Eigen::Vector2d& p) const;
  /// The tread's material texture at s, blended the same way.
  MaterialTexture TreadTextureAt(double s) const;

  /// Ground point (m) at (x, y).
  Eigen::Vector3d GroundAt(const Eigen::Vector2d& p) const;
  /// For every heightfield vertex (x fastest), the signed distance (m) to
  /// the trail's edge (negative on the tread; the trail's ends are cut square)
  /// and the arc length s (m) of the nearest centreline point. Vertices
  /// farther than `radius_m` from the centreline get edge distance
  /// `radius_m` and s = -1. Also the signed lateral offset (m, + left) and
  /// how far (m) the vertex lies beyond an end of the trail (< 0 when not).
  struct TrailField {
    std::vector<float> edge_distance_m;
    std::vector<float> s_m;
    std::vector<float> lateral_m;
    std::vector<float> beyond_end_m;
  };
  TrailField ComputeTrailField(double radius_m) const;
  /// Arc length (m) of the nearest trail point for every heightfield vertex
  /// (x fastest): `field.s_m` where it has one, elsewhere flooded outwards
  /// over a lattice of every `coarse`-th vertex (so far-away ground belongs
  /// to the nearest stretch of trail, for its section's look).
  std::vector<float> ArcLengthEverywhere(const TrailField& field, int coarse = 8) const;
  /// 64-bit FNV-1a hash of every height, centreline sample, section and
  /// placed object: two worlds with the same hash are, for all practical
  /// purposes, the same world.
  std::uint64_t Hash() const;

  // ------------------------------------------------------------ objects
  /// Asset names by index: the built-in catalogue, then each user mesh path
  /// (as given in the spec's props).
  const std::vector<std::string>& asset_names() const { return asset_names_; }
  /// Every placed mesh: vegetation, obstacles, the bridge's parts, props.
  const std::vector<Instance>& instances() const { return instances_; }
  /// Solid shapes (tree trunks, rocks, logs, the bridge, solid props).
  const std::vector<Solid>& solids() const { return solids_; }
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  const std::vector<TreadPatch>& tread_patches() const { return patches_; }
  const std::vector<SharpTurn>& sharp_turns() const { return turns_; }
  /// Arc-length ranges (m) held straight: the straight runs and the bridge.
  const std::vector<std::pair<double, double>>& straight_runs() const { return straight_runs_; }
  const std::optional<Bridge>& bridge() const { return bridge_; }
  /// How many instances of each asset (by name) the world holds.
  std::vector<std::pair<std::string, int>> InstanceCounts() const;

  /// Height (m) of whatever a wheel would stand on at (x, y): the ground,
  /// the bridge deck, or the top of a solid there.
  double SurfaceHeightAt(double x, double y) const;
  /// True when a solid occupies any point of the vertical segment at (x, y)
  /// from z_lo to z_hi (m, world heights).
  bool IsOccupied(double x, double y, double z_lo, double z_hi) const;
  /// Indices of the solids whose footprint comes within `radius` (m) of p.
  std::vector<int> SolidsNear(const Eigen::Vector2d& p, double radius) const;
  /// Fraction (0..1) of direct light from direction `to_light` (unit, +z
  /// up) that reaches point p: solids (trunks, rocks, logs, the bridge)
  /// block it, crowns and bushes pass exp(-density x chord) of it, so tree
  /// shade is dappled rather than black. With to_light = +z it is the share
  /// of the sky straight up (for the sky light under a canopy). The solids
  /// of instance `own` (a point on that object itself) do not count.
  /// `without_mapped`, if given, receives the same without the solids a
  /// renderer draws into its sun shadow map (all but rocks: trunks, logs,
  /// branches, the bridge, props), which it then shades sharply itself.
  double LightTransmittance(const Eigen::Vector3d& p, const Eigen::Vector3d& to_light, int own = -1,
                            double* without_mapped = nullptr) const;

  /// What the ground is at p: the bridge's planks (wet in winter), mud or
  /// standing water (puddles count as mud) where they cover more than half,
  /// the tread's material on the trail, and beside it grass, or leaf
  /// litter in forest. With s_hint >= 0 (an arc length near p's, e.g. the
  /// last one found) only the trail within 10 m of it is searched.
  Surface SurfaceAt(const Eigen::Vector2d& p, double s_hint = -1, double* s_found = nullptr) const;

  /// Mud and puddle cover (each 0..1) of the tread at p, whose nearest
  /// trail point has arc length s (m).
  std::pair<double, double> MudAndPuddleAt(const Eigen::Vector2d& p, double s) const;

  /// Places the world's objects (done by Generate; public for hand-made
  /// worlds in tests). Replaces any placed before.
  void PlaceObjects();
  /// Adds a puddle or mud patch to the tread (hand-made worlds: tests, a
  /// user's course). Its semi-axes must be in (0, 2.5] m; throws
  /// std::invalid_argument naming the field otherwise.
  void AddTreadPatch(const TreadPatch& patch);

 private:
  friend class ObjectPlacer;
  void IndexSolids();
  void IndexFoliage();
  // Crowns and bushes as ellipsoids that pass some light.
  struct Foliage {
    Eigen::Vector3d centre, radii;
    double density;  // extinction per metre of chord
  };
  std::vector<Foliage> foliage_;
  std::vector<std::vector<int>> foliage_cells_;  // on the solids' grid

  WorldSpec spec_;
  Heightfield terrain_;
  Trail trail_;
  std::vector<SectionRun> sections_;
  std::vector<std::string> asset_names_;
  std::vector<Instance> instances_;
  std::vector<Solid> solids_;
  std::vector<Obstacle> obstacles_;
  std::vector<TreadPatch> patches_;
  std::vector<SharpTurn> turns_;
  std::vector<std::pair<double, double>> straight_runs_;
  std::optional<Bridge> bridge_;
  // Solids bucketed on a square grid of kSolidCell metres.
  Eigen::Vector2d solid_origin_{0, 0};
  int solid_nx_{0}, solid_ny_{0};
  std::vector<std::vector<int>> solid_cells_;
};

}  // namespace trail::worlds
