// Objects of a world: the asset catalogue, solids, and the rules that place
// vegetation, obstacles, the bridge, puddles and mud.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>

#include "trail/common/angles.hpp"
#include "trail/common/random.hpp"
#include "trail/worlds/world.hpp"

namespace trail::worlds {
namespace {

using common::kPi;
constexpr double kSolidCell = 4.0;  // m, side of the solids' grid cells

// Sizes at scale 1; the asset generator builds its meshes to these.
constexpr AssetInfo kAssets[] = {
    {"spruce_small", AssetClass::kTree, 6.0, 1.6, 0.10, 0},
    {"spruce_large", AssetClass::kTree, 18.0, 3.2, 0.25, 0},
    {"beech_small", AssetClass::kTree, 7.0, 2.6, 0.10, 0},
    {"beech_large", AssetClass::kTree, 20.0, 5.5, 0.30, 0},
    {"birch", AssetClass::kTree, 12.0, 2.2, 0.12, 0},
    {"bush_round", AssetClass::kBush, 1.3, 0.9, 0, 0},
    {"bush_wide", AssetClass::kBush, 0.9, 1.3, 0, 0},
    {"grass_tuft", AssetClass::kGrass, 0.35, 0.15, 0, 0},
    {"tall_grass", AssetClass::kGrass, 0.8, 0.35, 0, 0},
    {"rock_small", AssetClass::kRock, 0.25, 0.30, 0.30, 0},
    {"rock_large", AssetClass::kRock, 0.60, 0.70, 0.70, 0},
    {"log", AssetClass::kLog, 0.18, 2.0, 0.18, 4.0},
    {"branch", AssetClass::kBranch, 0.05, 1.5, 0.05, 3.0},
    {"split_log", AssetClass::kSplitLog, 0.20, 0.6, 0.20, 1.2},
    {"bridge_deck", AssetClass::kBridge, 0.0, 1.35, 0.0, 2.0},
    {"bridge_post", AssetClass::kBridge, 1.0, 0.07, 0.05, 0},
    {"bridge_rail", AssetClass::kBridge, 0.04, 1.0, 0.04, 2.0},
    {"rmp400", AssetClass::kRobot, 1.1, 0.75, 0, 1.2},
};

int Asset(std::string_view name) {
  const auto found = FindBuiltinAsset(name);
  if (!found) throw std::logic_error("worlds: no built-in asset " + std::string(name));
  return *found;
}

constexpr ObstacleType kObstacleTypes[] = {ObstacleType::kRock, ObstacleType::kLog, ObstacleType::kBranch,
                                           ObstacleType::kSplitLog};

// Poisson-distributed count of mean `mean` (Knuth's method; a rounded
// normal above 60, where the difference does not matter here).
int Poisson(common::Rng& rng, double mean) {
  if (mean <= 0) return 0;
  if (mean > 60) return std::max(0, static_cast<int>(std::lround(mean + std::sqrt(mean) * rng.Normal())));
  const double limit = std::exp(-mean);
  int k = 0;
  for (double p = rng.Uniform(); p > limit; p *= rng.Uniform()) ++k;
  return k;
}

// Picks an index by weights.
template <size_t N>
int Pick(common::Rng& rng, const std::array<double, N>& weights) {
  double total = 0;
  for (double w : weights) total += w;
  double u = rng.Uniform() * total;
  for (size_t i = 0; i < N; ++i) {
    if (u < weights[i]) return static_cast<int>(i);
    u -= weights[i];
  }
  return static_cast<int>(N - 1);
}

// Centreline segments bucketed on a grid, for nearest-trail queries
// anywhere in a large world.
class TrailIndex {
 public:
  TrailIndex(const Trail& trail, double cell) : trail_(trail), cell_(cell) {
    const auto& pts = trail.points();
    lo_ = hi_ = pts.front();
    for (const auto& p : pts) {
      lo_ = lo_.cwiseMin(p);
      hi_ = hi_.cwiseMax(p);
    }
    nx_ = static_cast<int>((hi_.x() - lo_.x()) / cell_) + 1;
    ny_ = static_cast<int>((hi_.y() - lo_.y()) / cell_) + 1;
    cells_.resize(static_cast<size_t>(nx_) * ny_);
    for (size_t k = 0; k + 1 < pts.size(); ++k) {
      const Eigen::Vector2d a = pts[k].cwiseMin(pts[k + 1]), b = pts[k].cwiseMax(pts[k + 1]);
      for (int j = Cy(a.y()); j <= Cy(b.y()); ++j)
        for (int i = Cx(a.x()); i <= Cx(b.x()); ++i) cells_[static_cast<size_t>(j) * nx_ + i].push_back(static_cast<int>(k));
    }
  }

  struct Hit {
    double s, lateral, distance, edge_distance;  // edge distance < 0 on the tread
    bool beyond_end;
  };
  // Nearest centreline point within `radius` of p.
  std::optional<Hit> Nearest(const Eigen::Vector2d& p, double radius) const {
    const auto& pts = trail_.points();
    double best = radius * radius;
    int best_k = -1;
    double best_t = 0;
    const int i0 = Cx(p.x() - radius), i1 = Cx(p.x() + radius), j0 = Cy(p.y() - radius), j1 = Cy(p.y() + radius);
    if (p.x() + radius < lo_.x() || p.x() - radius > hi_.x() || p.y() + radius < lo_.y() || p.y() - radius > hi_.y())
      return std::nullopt;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        for (int k : cells_[static_cast<size_t>(j) * nx_ + i]) {
          const Eigen::Vector2d a = pts[k], d = pts[k + 1] - a;
          const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
          const double dist2 = (a + t * d - p).squaredNorm();
          if (dist2 < best || (dist2 == best && best_k >= 0 && k < best_k)) {
            best = dist2;
            best_k = k;
            best_t = t;
          }
        }
    if (best_k < 0) return std::nullopt;
    const Eigen::Vector2d a = pts[best_k], d = pts[best_k + 1] - a;
    Hit hit;
    hit.s = (best_k + best_t) * trail_.spacing();
    const Eigen::Vector2d r = p - (a + best_t * d);
    const double cross = d.x() * r.y() - d.y() * r.x();
    hit.distance = std::sqrt(best);
    hit.lateral = cross >= 0 ? hit.distance : -hit.distance;
    const double along = r.dot(d) / d.norm();
    hit.beyond_end = (best_k == 0 && best_t == 0 && along < -1e-9) ||
                     (best_k + 2 == static_cast<int>(pts.size()) && best_t == 1 && along > 1e-9);
    const auto [left, right] = trail_.EdgesAt(hit.s);
    hit.edge_distance = hit.beyond_end ? hit.distance : hit.distance - (cross >= 0 ? left : right);
    return hit;
  }

 private:
  int Cx(double x) const { return std::clamp(static_cast<int>((x - lo_.x()) / cell_), 0, nx_ - 1); }
  int Cy(double y) const { return std::clamp(static_cast<int>((y - lo_.y()) / cell_), 0, ny_ - 1); }
  const Trail& trail_;
  double cell_;
  Eigen::Vector2d lo_, hi_;
  int nx_{0}, ny_{0};
  std::vector<std::vector<int>> cells_;
};

Eigen::Vector2d Normal(double heading) { return {-std::sin(heading), std::cos(heading)}; }

}  // namespace

// ------------------------------------------------------------------ catalogue

std::span<const AssetInfo> BuiltinAssets() { return kAssets; }

std::optional<int> FindBuiltinAsset(std::string_view name) {
  for (size_t i = 0; i < std::size(kAssets); ++i)
    if (kAssets[i].name == name) return static_cast<int>(i);
  return std::nullopt;
}

std::string_view Name(ObstacleType type) {
  switch (type) {
    case ObstacleType::kRock: return "rock";
    case ObstacleType::kLog: return "log";
    case ObstacleType::kBranch: return "branch";
    case ObstacleType::kSplitLog: return "split_log";
  }
  return "?";
}

std::optional<ObstacleType> ParseObstacleType(std::string_view name) {
  for (ObstacleType t : kObstacleTypes)
    if (Name(t) == name) return t;
  return std::nullopt;
}

template <>
std::string AllowedNames<ObstacleType>() {
  std::string out;
  for (ObstacleType t : kObstacleTypes) out += (out.empty() ? "" : ", ") + std::string(Name(t));
  return out;
}

std::string_view Name(Surface surface) {
  switch (surface) {
    case Surface::kDirt: return "dirt";
    case Surface::kGravel: return "gravel";
    case Surface::kAsphalt: return "asphalt";
    case Surface::kLeafLitter: return "leaf_litter";
    case Surface::kSnow: return "snow";
    case Surface::kGrass: return "grass";
    case Surface::kMud: return "mud";
    case Surface::kWood: return "wood";
    case Surface::kWetWood: return "wet_wood";
  }
  return "?";
}

SurfaceFriction FrictionOf(Surface surface) {
  switch (surface) {
    case Surface::kAsphalt: return {0.9, 0.015, 0.8};
    case Surface::kGravel: return {0.6, 0.03, 0.9};
    case Surface::kDirt: return {0.65, 0.04, 0.9};
    case Surface::kGrass: return {0.45, 0.06, 1.05};
    case Surface::kLeafLitter: return {0.45, 0.06, 1.0};
    case Surface::kMud: return {0.3, 0.12, 1.1};
    case Surface::kSnow: return {0.25, 0.05, 0.95};
    case Surface::kWood: return {0.6, 0.02, 0.8};
    case Surface::kWetWood: return {0.35, 0.02, 0.8};
  }
  return {0.6, 0.04, 1.0};
}

const VegetationSpec& VegetationSpecs::For(SectionType type) const {
  switch (type) {
    case SectionType::kField: return field;
    case SectionType::kMixed: return mixed;
    case SectionType::kForest: return forest;
    case SectionType::kCampus: return campus;
    case SectionType::kPark: return park;
  }
  return field;
}

// --------------------------------------------------------------------- solids

std::optional<std::pair<double, double>> Solid::ColumnAt(double x, double y) const {
  const Eigen::Vector2d r(x - centre.x(), y - centre.y());
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double u = c * r.x() + s * r.y(), v = -s * r.x() + c * r.y();
  double half = 0;
  switch (shape) {
    case Shape::kCylinderZ:
      if (r.squaredNorm() > half_extents.x() * half_extents.x()) return std::nullopt;
      half = half_extents.z();
      break;
    case Shape::kCylinderX:
      if (std::abs(u) > half_extents.x() || std::abs(v) > half_extents.y()) return std::nullopt;
      half = std::sqrt(half_extents.y() * half_extents.y() - v * v);
      break;
    case Shape::kBox:
      if (std::abs(u) > half_extents.x() || std::abs(v) > half_extents.y()) return std::nullopt;
      half = half_extents.z();
      break;
    case Shape::kSphere:
      if (r.squaredNorm() > half_extents.x() * half_extents.x()) return std::nullopt;
      half = std::sqrt(half_extents.x() * half_extents.x() - r.squaredNorm());
      break;
  }
  return std::make_pair(centre.z() - half, centre.z() + half);
}

bool Solid::Contains(const Eigen::Vector3d& p) const {
  const auto column = ColumnAt(p.x(), p.y());
  return column && p.z() >= column->first && p.z() <= column->second;
}

double TreadPatch::CoverAt(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d r = p - centre;
  const double c = std::cos(heading), sn = std::sin(heading);
  const double u = (c * r.x() + sn * r.y()) / radius_along_m, v = (-sn * r.x() + c * r.y()) / radius_across_m;
  const double d2 = u * u + v * v;
  if (d2 > 2.0) return 0.0;
  // An irregular outline: the radius wobbles by +-18 % around the ellipse.
  const double angle = std::atan2(v, u);
  const double edge = 1.0 + 0.12 * std::sin(3 * angle + phase) + 0.06 * std::sin(5 * angle + 2 * phase);
  const double t = std::clamp((edge - std::sqrt(d2)) / 0.25 + 0.5, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

double Bridge::DeckHeightAt(double s) const {
  const double u = std::clamp((s - s_begin) / (s_end - s_begin), 0.0, 1.0);
  return deck_z_begin + u * (deck_z_end - deck_z_begin);
}

// ------------------------------------------------------------------ placement

class ObjectPlacer {
 public:
  explicit ObjectPlacer(World& world) : w_(world), spec_(world.spec_), index_(world.trail_, 8.0) {}

  void Run() {
    w_.asset_names_.clear();
    for (const auto& a : kAssets) w_.asset_names_.emplace_back(a.name);
    for (const auto& prop : spec_.props) w_.asset_names_.push_back(prop.mesh);
    w_.instances_.clear();
    w_.solids_.clear();
    w_.obstacles_.clear();
    w_.patches_.clear();
    Patches();
    TurnTrees();
    BridgeParts();
    Obstacles();
    Props();
    if (spec_.vegetation.enabled) {
      TallGrass();
      Hedges();
      Scatter();
    }
  }

 private:
  // Adds an instance at (x, y) on the ground (+ dz), returns its index.
  int Add(int asset, const Eigen::Vector2d& p, double dz, double yaw, const Eigen::Vector3d& scale, double tint) {
    Instance in;
    in.asset = static_cast<std::uint16_t>(asset);
    in.position = Eigen::Vector3f(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                  static_cast<float>(w_.terrain_.HeightAt(p.x(), p.y()) + dz));
    in.yaw = static_cast<float>(yaw);
    in.scale = scale.cast<float>();
    in.tint = static_cast<float>(tint);
    w_.instances_.push_back(in);
    return static_cast<int>(w_.instances_.size()) - 1;
  }

  int AddSolid(Solid solid) {
    w_.solids_.push_back(solid);
    return static_cast<int>(w_.solids_.size()) - 1;
  }

  Eigen::Vector2d AtTrail(double s, double lateral) const {
    return w_.trail_.PointAt(s) + lateral * Normal(w_.trail_.HeadingAt(s));
  }

  bool OnBridge(double s, double margin) const {
    return w_.bridge_ && s > w_.bridge_->s_begin - margin && s < w_.bridge_->s_end + margin;
  }

  // A tree with its trunk as an upright cylinder up to 60 % of its height.
  int AddTree(int asset, const Eigen::Vector2d& p, double yaw, double scale, double tint) {
    const AssetInfo& a = kAssets[asset];
    const double z_scale = scale;
    const int inst = Add(asset, p, 0.0, yaw, {scale, scale, z_scale}, tint);
    Solid trunk;
    trunk.shape = Solid::Shape::kCylinderZ;
    const double height = 0.6 * a.height_m * z_scale;
    trunk.centre = w_.instances_[inst].position.cast<double>() + Eigen::Vector3d(0, 0, 0.5 * height - 0.2);
    trunk.half_extents = {a.solid_radius_m * scale, a.solid_radius_m * scale, 0.5 * height + 0.2};
    trunk.instance = inst;
    AddSolid(trunk);
    tree_cells_[TreeCell(p)].push_back({p, a.solid_radius_m * scale});
    return inst;
  }

  // Puddles and mud patches on the tread, never on asphalt, snow or the bridge.
  void Patches() {
    common::Rng rng(common::StreamSeed(spec_.seed, "tread_patches"));
    const double length = w_.trail_.length();
    for (int kind = 0; kind < 2; ++kind) {
      const double per_km = kind == 0 ? spec_.trail.puddles_per_km : spec_.trail.mud_patches_per_km;
      const int n = Poisson(rng, per_km * length / 1000.0);
      for (int k = 0; k < n; ++k) {
        TreadPatch patch;
        patch.kind = kind == 0 ? TreadPatch::Kind::kPuddle : TreadPatch::Kind::kMud;
        patch.s = rng.Uniform(std::min(length, spec_.trail.straight_start_m + 5), std::max(0.0, length - 5));
        const double width = w_.trail_.WidthAt(patch.s);
        const double lateral = rng.Uniform(-0.3, 0.3) * width;
        patch.radius_along_m = rng.Uniform(0.4, 1.6);
        patch.radius_across_m = std::min(patch.radius_along_m, rng.Uniform(0.25, 0.55) * width);
        patch.phase = rng.Uniform(0, 2 * kPi);
        const Material m = w_.SectionAt(patch.s).material;
        if (m == Material::kAsphalt || m == Material::kSnow || OnBridge(patch.s, 3)) continue;
        patch.centre = AtTrail(patch.s, lateral);
        patch.heading = w_.trail_.HeadingAt(patch.s);
        w_.patches_.push_back(patch);
      }
    }
    std::sort(w_.patches_.begin(), w_.patches_.end(), [](const TreadPatch& a, const TreadPatch& b) { return a.s < b.s; });
  }

  // The tree each sharp turn winds around, on its inside at the apex: a
  // spruce in the woods (a beech where they have no conifers).
  void TurnTrees() {
    common::Rng rng(common::StreamSeed(spec_.seed, "turn_trees"));
    for (SharpTurn& turn : w_.turns_) {
      const double s = 0.5 * (turn.s_begin + turn.s_end);
      const SectionType type = w_.SectionAt(s).type;
      const bool woods = type == SectionType::kForest || type == SectionType::kMixed;
      const int asset =
          Asset(woods && spec_.vegetation.For(type).conifer_fraction > 0 ? "spruce_large" : "beech_large");
      const double scale = rng.Uniform(0.8, 1.1);
      const auto [left, right] = w_.trail_.EdgesAt(s);
      const double side = turn.curvature > 0 ? 1.0 : -1.0;
      const double offset = (side > 0 ? left : right) + 0.5 + kAssets[asset].solid_radius_m * scale;
      turn.tree_instance = AddTree(asset, AtTrail(s, side * offset), rng.Uniform(0, 2 * kPi), scale, rng.Uniform(0.85, 1.15));
    }
  }

  // Deck pieces, posts either side every post_spacing_m, a top and a middle
  // rail between them (both above the SICK plane, which sees only the posts,
  // as in Rasmussen et al. 2011's forest 4890).
  void BridgeParts() {
    if (!w_.bridge_) return;
    const Bridge& b = *w_.bridge_;
    const BridgeSpec& bs = spec_.bridge;
    const double length = b.s_end - b.s_begin;
    const double heading = w_.trail_.HeadingAt(0.5 * (b.s_begin + b.s_end));
    const Eigen::Vector2d dir(std::cos(heading), std::sin(heading)), normal = Normal(heading);
    const Eigen::Vector2d p0 = w_.trail_.PointAt(b.s_begin);
    auto place = [&](int asset, double u, double lateral, double top, const Eigen::Vector3d& scale) {
      Instance in;
      in.asset = static_cast<std::uint16_t>(asset);
      const Eigen::Vector2d p = p0 + u * dir + lateral * normal;
      in.position = Eigen::Vector3f(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(top));
      in.yaw = static_cast<float>(heading);
      in.scale = scale.cast<float>();
      w_.instances_.push_back(in);
      return static_cast<int>(w_.instances_.size()) - 1;
    };
    auto box = [&](int inst, double u, double lateral, double z, const Eigen::Vector3d& half) {
      Solid solid;
      solid.shape = Solid::Shape::kBox;
      const Eigen::Vector2d p = p0 + u * dir + lateral * normal;
      solid.centre = {p.x(), p.y(), z};
      solid.half_extents = half;
      solid.yaw = heading;
      solid.instance = inst;
      solid.bridge = true;
      AddSolid(solid);
    };
    const int deck = Asset("bridge_deck"), post = Asset("bridge_post"), rail = Asset("bridge_rail");
    const int pieces = std::max(1, static_cast<int>(std::ceil(length / 2.0)));
    const double piece = length / pieces;
    for (int k = 0; k < pieces; ++k) {
      const double u = (k + 0.5) * piece;
      const double top = b.DeckHeightAt(b.s_begin + u);
      const int inst = place(deck, u, 0, top, {piece / 2.0, b.width_m / 1.8, 1.0});
      box(inst, u, 0, top - 0.04, {0.5 * piece, 0.5 * b.width_m, 0.04});
    }
    const int posts = std::max(1, static_cast<int>(std::round(length / bs.post_spacing_m)));
    const double spacing = length / posts;
    const double h = bs.railing_height_m;
    for (double side : {-1.0, 1.0}) {
      const double lateral = side * (0.5 * b.width_m + 0.05);
      for (int k = 0; k <= posts; ++k) {
        const double u = k * spacing;
        const double top = b.DeckHeightAt(b.s_begin + u);
        const int inst = place(post, u, lateral, top, {1, 1, h});
        // The post reaches down to the gully floor (3 m at scale 1).
        box(inst, u, lateral, top + 0.5 * (h - 3.0 * h), {0.05, 0.05, 0.5 * (h + 3.0 * h)});
        if (k == posts) continue;
        for (double level : {1.0, 0.6}) {
          const double uc = u + 0.5 * spacing;
          const double z = b.DeckHeightAt(b.s_begin + uc) + level * h - 0.04;
          const int r = place(rail, uc, lateral, z, {spacing / 2.0, 1, 1});
          box(r, uc, lateral, z, {0.5 * spacing, 0.03, 0.04});
        }
      }
    }
  }

  // One obstacle: its instance, its solid, its record.
  void AddObstacle(ObstacleType type, double s, double lateral, double yaw_rel, double height, double scale,
                   bool placed, common::Rng& rng) {
    const double heading = w_.trail_.HeadingAt(s);
    const double yaw = heading + yaw_rel;
    const Eigen::Vector2d p = AtTrail(s, lateral);
    const double tint = rng.Uniform(0.85, 1.15);
    Solid solid;
    solid.yaw = yaw;
    Obstacle ob;
    ob.type = type;
    ob.s = s;
    ob.lateral = lateral;
    ob.placed = placed;
    const double ground = w_.terrain_.HeightAt(p.x(), p.y());
    int asset = 0;
    switch (type) {
      case ObstacleType::kRock: {
        // Placed rocks are the large mesh at their scale; scattered small
        // ones use the other mesh (0.3 m radius for 0.7 m) for variety.
        const bool large = placed || scale > 0.7;
        asset = Asset(large ? "rock_large" : "rock_small");
        const AssetInfo& a = kAssets[asset];
        const double sc = large ? scale : scale * (0.7 / 0.3);
        // A sphere of the rock's radius whose top is at the rock's height.
        solid.shape = Solid::Shape::kSphere;
        const double r = a.solid_radius_m * sc;
        const double bottom = std::max(0.0, height);
        solid.centre = {p.x(), p.y(), ground + bottom + a.height_m * sc - r};
        solid.half_extents = {r, r, r};
        ob.instance = Add(asset, p, bottom, yaw, {sc, sc, sc}, tint);
        ob.bottom_m = bottom;
        ob.top_m = bottom + a.height_m * sc;
        break;
      }
      case ObstacleType::kLog:
      case ObstacleType::kBranch: {
        asset = Asset(type == ObstacleType::kLog ? "log" : "branch");
        const AssetInfo& a = kAssets[asset];
        const double r = a.solid_radius_m * scale;
        const double bottom = height >= 0 ? height : (type == ObstacleType::kBranch ? 0.3 : 0.0);
        solid.shape = Solid::Shape::kCylinderX;
        solid.centre = {p.x(), p.y(), ground + bottom + r};
        solid.half_extents = {0.5 * a.length_m * scale, r, r};
        ob.instance = Add(asset, p, bottom + r, yaw, {scale, scale, scale}, tint);
        ob.bottom_m = bottom;
        ob.top_m = bottom + 2 * r;
        break;
      }
      case ObstacleType::kSplitLog: {
        asset = Asset("split_log");
        const AssetInfo& a = kAssets[asset];
        const double bottom = std::max(0.0, height);
        solid.shape = Solid::Shape::kBox;
        solid.centre = {p.x(), p.y(), ground + bottom + 0.5 * a.height_m * scale};
        solid.half_extents = {0.5 * a.length_m * scale, a.solid_radius_m * scale, 0.5 * a.height_m * scale};
        ob.instance = Add(asset, p, bottom, yaw, {scale, scale, scale}, tint);
        ob.bottom_m = bottom;
        ob.top_m = bottom + a.height_m * scale;
        break;
      }
    }
    solid.instance = ob.instance;
    ob.solid = AddSolid(solid);
    // On the trail when any point of its footprint's outline or axis is.
    const Solid& so = w_.solids_[ob.solid];
    const double c = std::cos(so.yaw), sn = std::sin(so.yaw);
    for (int iu = -4; iu <= 4 && !ob.on_trail; ++iu)
      for (int iv = -1; iv <= 1 && !ob.on_trail; ++iv) {
        const double u = so.half_extents.x() * iu / 4.0, v = so.half_extents.y() * iv;
        const Eigen::Vector2d q(so.centre.x() + c * u - sn * v, so.centre.y() + sn * u + c * v);
        const auto hit = index_.Nearest(q, 3.0);
        ob.on_trail = hit && hit->edge_distance <= 0;
      }
    w_.obstacles_.push_back(ob);
  }

  void Obstacles() {
    common::Rng rng(common::StreamSeed(spec_.seed, "obstacles"));
    for (const ObstacleSpec& o : spec_.obstacles)
      AddObstacle(o.type, o.s_m, o.lateral_m, o.yaw_deg * kPi / 180.0, o.height_m, o.scale, true, rng);
    const ObstacleScatterSpec& sc = spec_.obstacle_scatter;
    const double length = w_.trail_.length();
    const int n = Poisson(rng, sc.per_km * length / 1000.0);
    for (int k = 0; k < n; ++k) {
      const std::array<double, 3> weights{0.55, 0.3, 0.15};
      const int kind = Pick(rng, weights);
      const ObstacleType type = kind == 0 ? ObstacleType::kRock : kind == 1 ? ObstacleType::kLog : ObstacleType::kSplitLog;
      const double s = rng.Uniform(0, length);
      const double side = rng.Uniform() < 0.5 ? -1.0 : 1.0;
      const double scale = type == ObstacleType::kRock ? rng.Uniform(0.3, 1.2) : rng.Uniform(0.6, 1.2);
      // Logs lie roughly along the trail beside it; rocks anyhow.
      const double yaw = type == ObstacleType::kRock ? rng.Uniform(0, 2 * kPi) : rng.Uniform(-0.4, 0.4);
      const double offset = rng.Uniform(sc.min_offset_m, sc.max_offset_m);
      if (OnBridge(s, 4)) continue;
      const auto [left, right] = w_.trail_.EdgesAt(s);
      // Keep the whole footprint outside the edge: half a log's length
      // lying at up to 0.4 rad reaches ~0.4 x its length sideways... plus
      // the cross-section's radius.
      double reach = 0.7 * scale;
      if (type == ObstacleType::kLog) reach = 0.5 * 4.0 * scale * std::sin(std::abs(yaw)) + 0.18 * scale;
      if (type == ObstacleType::kSplitLog) reach = 0.6 * scale * std::sin(std::abs(yaw)) + 0.2 * scale;
      const double lateral = side * ((side > 0 ? left : right) + offset + reach);
      // Not where the trail passes again (a bend folding back).
      const auto hit = index_.Nearest(AtTrail(s, lateral), reach + sc.min_offset_m + 4.0 * scale);
      if (hit && hit->edge_distance < reach + sc.min_offset_m - 1e-9) continue;
      AddObstacle(type, s, lateral, yaw, 0.0, scale, false, rng);
    }
  }

  void Props() {
    for (size_t k = 0; k < spec_.props.size(); ++k) {
      const PropSpec& prop = spec_.props[k];
      const int asset = static_cast<int>(std::size(kAssets) + k);
      const double yaw = w_.trail_.HeadingAt(prop.s_m) + prop.yaw_deg * kPi / 180.0;
      const Eigen::Vector2d p = AtTrail(prop.s_m, prop.lateral_m);
      const int inst = Add(asset, p, 0.0, yaw, Eigen::Vector3d::Constant(prop.scale), 1.0);
      Solid solid;
      solid.instance = inst;
      if (prop.solid_box_m.minCoeff() > 0) {
        solid.shape = Solid::Shape::kBox;
        solid.centre = w_.instances_[inst].position.cast<double>() + Eigen::Vector3d(0, 0, 0.5 * prop.solid_box_m.z());
        solid.half_extents = 0.5 * prop.solid_box_m;
        solid.yaw = yaw;
        AddSolid(solid);
        continue;
      }
      if (prop.solid_radius_m <= 0) continue;
      solid.shape = Solid::Shape::kCylinderZ;
      solid.centre = w_.instances_[inst].position.cast<double>() + Eigen::Vector3d(0, 0, 0.5 * prop.solid_height_m);
      solid.half_extents = {prop.solid_radius_m, prop.solid_radius_m, 0.5 * prop.solid_height_m};
      AddSolid(solid);
    }
  }

  // Tall yellow grass right beside the tread, both sides.
  void TallGrass() {
    common::Rng rng(common::StreamSeed(spec_.seed, "tall_grass"));
    const int asset = Asset("tall_grass");
    const double ds = 1.0, length = w_.trail_.length();
    for (double s0 = 0; s0 < length; s0 += ds) {
      const VegetationSpec& v = spec_.vegetation.For(w_.SectionAt(s0).type);
      for (double side : {-1.0, 1.0}) {
        const int n = Poisson(rng, v.tall_grass_per_m * ds);
        for (int k = 0; k < n; ++k) {
          const double s = std::min(length, s0 + rng.Uniform() * ds);
          const double offset = rng.Uniform(0.03, 0.6);
          const double scale = rng.Uniform(0.6, 1.3), yaw = rng.Uniform(0, 2 * kPi), tint = rng.Uniform(0.85, 1.15);
          if (OnBridge(s, 1)) continue;
          const auto [left, right] = w_.trail_.EdgesAt(s);
          const Eigen::Vector2d p = AtTrail(s, side * ((side > 0 ? left : right) + offset));
          const auto hit = index_.Nearest(p, 3.0);
          if (!hit || hit->edge_distance < 0.02) continue;
          Add(asset, p, 0.0, yaw, {scale, scale, scale}, tint);
        }
      }
    }
  }

  // Hedges (VegetationSpec::hedge_fraction): the trail cut into stretches
  // of 30-90 m, each a hedge on one side with the section's share (taken
  // where the stretch begins), from a stream of their own (worlds without
  // hedges are as they were). Along a hedge, every 0.7-1.3 m a bush 1-3 m
  // tall 0.4-1.6 m behind its near side, and one time in eight a tree
  // (beech or birch, hedgerow sizes) up to 3 m behind it; the other side is
  // kept open by Scatter.
  struct HedgeStretch {
    double s0, s1, side;  // side +1: left of the trail
  };
  std::vector<HedgeStretch> hedges_;

  // The side (+1 left, -1 right) kept open at s, or 0 where no hedge runs.
  double OpenSideAt(double s) const {
    const auto it = std::upper_bound(hedges_.begin(), hedges_.end(), s,
                                     [](double v, const HedgeStretch& h) { return v < h.s0; });
    if (it == hedges_.begin()) return 0;
    const HedgeStretch& h = *std::prev(it);
    return s < h.s1 ? -h.side : 0;
  }

  void Hedges() {
    const VegetationSpecs& veg = spec_.vegetation;
    const double length = w_.trail_.length();
    bool any = false;
    for (SectionType t : {SectionType::kField, SectionType::kMixed, SectionType::kForest, SectionType::kCampus,
                          SectionType::kPark})
      any = any || veg.For(t).hedge_fraction > 0;
    if (!any) return;
    common::Rng rng(common::StreamSeed(spec_.seed, "hedges"));
    for (double s0 = 0; s0 < length;) {
      const double run = rng.Uniform(30, 90);
      const bool on = rng.Uniform() < veg.For(w_.SectionAt(s0).type).hedge_fraction;
      const double side = rng.Uniform() < 0.5 ? 1.0 : -1.0;
      if (on) hedges_.push_back({s0, std::min(length, s0 + run), side});
      s0 += run;
    }
    const int bushes[2] = {Asset("bush_round"), Asset("bush_wide")};
    const int trees[3] = {Asset("beech_small"), Asset("beech_large"), Asset("birch")};
    for (const HedgeStretch& h : hedges_) {
      const double offset = veg.For(w_.SectionAt(h.s0).type).hedge_offset_m;
      for (double s = h.s0 + rng.Uniform(0, 1); s < h.s1; s += rng.Uniform(0.7, 1.3)) {
        const double depth = rng.Uniform(0.4, 1.6), scale = rng.Uniform(1.2, 2.3), yaw = rng.Uniform(0, 2 * kPi);
        const double tint = rng.Uniform(0.85, 1.15);
        const int pick = rng.Uniform() < 0.6 ? 0 : 1;
        const bool tree = rng.Uniform() < 0.125;
        const double tree_depth = rng.Uniform(0.5, 3.0), tree_scale = rng.Uniform(0.6, 1.0);
        const int tree_pick = Pick(rng, std::array<double, 3>{0.45, 0.2, 0.35});
        if (OnBridge(s, 3)) continue;
        const auto [left, right] = w_.trail_.EdgesAt(s);
        const double edge = h.side > 0 ? left : right;
        // Not where the trail comes back near (a hairpin): the hedge keeps
        // its distance from every part of it.
        auto clear_of_trail = [&](const Eigen::Vector2d& p, double need) {
          const auto hit = index_.Nearest(p, need + 5.0);
          return !hit || hit->edge_distance >= need;
        };
        const Eigen::Vector2d p = AtTrail(s, h.side * (edge + offset + depth));
        if (clear_of_trail(p, offset) && !NearTree(p, 0.4)) Add(bushes[pick], p, 0.0, yaw, {scale, scale, scale}, tint);
        if (!tree) continue;
        const Eigen::Vector2d q = AtTrail(s, h.side * (edge + offset + tree_depth));
        const double r = kAssets[trees[tree_pick]].solid_radius_m * tree_scale;
        if (clear_of_trail(q, offset + r) && !NearTree(q, r + 1.0)) AddTree(trees[tree_pick], q, yaw, tree_scale, tint);
      }
    }
  }

  // Trunks on a 4 m grid; `gap` (m) must stay below 4 m minus a trunk radius.
  static std::int64_t TreeCell(const Eigen::Vector2d& p, int di = 0, int dj = 0) {
    const auto i = static_cast<std::int64_t>(std::floor(p.x() / 4.0)) + di;
    const auto j = static_cast<std::int64_t>(std::floor(p.y() / 4.0)) + dj;
    return i * 1000003 + j;
  }
  bool NearTree(const Eigen::Vector2d& p, double gap) const {
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const auto it = tree_cells_.find(TreeCell(p, di, dj));
        if (it == tree_cells_.end()) continue;
        for (const auto& [q, r] : it->second)
          if ((q - p).squaredNorm() < (r + gap) * (r + gap)) return true;
      }
    return false;
  }

  // Trees, bushes and grass over the ground near the trail, in 4 m blocks,
  // each block with its own random stream (so a block's plants do not
  // depend on the order of the others).
  void Scatter() {
    const VegetationSpecs& veg = spec_.vegetation;
    const std::uint64_t seed = common::StreamSeed(spec_.seed, "vegetation");
    const Heightfield& hf = w_.terrain_;
    constexpr double kBlock = 4.0;
    const int bx = static_cast<int>((hf.nx() - 1) * hf.cell() / kBlock);
    const int by = static_cast<int>((hf.ny() - 1) * hf.cell() / kBlock);
    const int grass = Asset("grass_tuft");
    const int bushes[2] = {Asset("bush_round"), Asset("bush_wide")};
    const int trees[5] = {Asset("spruce_small"), Asset("spruce_large"), Asset("beech_small"), Asset("beech_large"),
                          Asset("birch")};
    // Species mix per section type: spruce small/large, beech small/large,
    // birch; its conifers rescaled to the section's conifer_fraction (the
    // type's own share leaves the mix as it is).
    auto species = [](SectionType t, double conifer) -> std::array<double, 5> {
      std::array<double, 5> w{0.2, 0.2, 0.2, 0.2, 0.2};
      switch (t) {
        case SectionType::kForest: w = {0.2, 0.45, 0.1, 0.2, 0.05}; break;
        case SectionType::kMixed: w = {0.25, 0.05, 0.35, 0.1, 0.25}; break;
        case SectionType::kField: w = {0.05, 0.15, 0.1, 0.4, 0.3}; break;
        case SectionType::kCampus: w = {0, 0, 0.1, 0.5, 0.4}; break;
        case SectionType::kPark: w = {0.1, 0.3, 0.1, 0.3, 0.2}; break;
      }
      const double own = w[0] + w[1];
      if (std::abs(conifer - own) < 1e-9) return w;
      // A type without conifers of its own gets small and large spruce
      // about as the forest has them (0.3 / 0.7).
      const double small = own > 0 ? w[0] / own : 0.3;
      w[0] = conifer * small;
      w[1] = conifer * (1 - small);
      const double broad = w[2] + w[3] + w[4];
      for (int i = 2; i < 5; ++i) w[static_cast<size_t>(i)] *= (1 - conifer) / broad;
      return w;
    };
    std::vector<std::pair<Eigen::Vector2d, int>> bush_spots;
    for (int j = 0; j < by; ++j) {
      for (int i = 0; i < bx; ++i) {
        const Eigen::Vector2d corner = hf.origin() + Eigen::Vector2d(i * kBlock, j * kBlock);
        const Eigen::Vector2d centre = corner + Eigen::Vector2d::Constant(0.5 * kBlock);
        const auto near = index_.Nearest(centre, veg.tree_band_m + kBlock);
        if (!near) continue;
        common::Rng rng(common::StreamSeed(seed ^ (static_cast<std::uint64_t>(j) << 32 | static_cast<std::uint32_t>(i)), "block"));
        const SectionType type = w_.SectionAt(near->s).type;
        VegetationSpec v = veg.For(type);
        // Sun to shade near the bridge (Rasmussen et al. 2011's park): past its far end
        // the park is wooded like a forest.
        if (type == SectionType::kPark && w_.bridge_ && near->s > w_.bridge_->s_end)
          v.trees_per_ha = std::max(v.trees_per_ha, veg.forest.trees_per_ha);
        const double area = kBlock * kBlock;
        auto candidate = [&](double band, double clearance) -> std::optional<std::pair<Eigen::Vector2d, TrailIndex::Hit>> {
          const Eigen::Vector2d p = corner + Eigen::Vector2d(rng.Uniform(0, kBlock), rng.Uniform(0, kBlock));
          const auto hit = index_.Nearest(p, band);
          if (!hit || hit->edge_distance < clearance ||
              (OnBridge(hit->s, 2.0) && hit->distance < 0.5 * w_.bridge_->width_m + 1.5))
            return std::nullopt;
          return std::make_pair(p, *hit);
        };
        const int n_trees = Poisson(rng, v.trees_per_ha * area / 1e4);
        for (int k = 0; k < n_trees; ++k) {
          const auto c = candidate(veg.tree_band_m, v.tree_clearance_m);
          const int pick = Pick(rng, species(type, v.conifer_fraction));
          const double scale = rng.Uniform(0.75, 1.25), yaw = rng.Uniform(0, 2 * kPi), tint = rng.Uniform(0.85, 1.15);
          if (!c || (!hedges_.empty() && c->second.lateral * OpenSideAt(c->second.s) > 0)) continue;
          const double r = kAssets[trees[pick]].solid_radius_m * scale;
          if (c->second.edge_distance < v.tree_clearance_m + r || NearTree(c->first, r + 1.0)) continue;
          AddTree(trees[pick], c->first, yaw, scale, tint);
        }
        const int n_bushes = Poisson(rng, v.bushes_per_ha * area / 1e4);
        for (int k = 0; k < n_bushes; ++k) {
          const auto c = candidate(veg.tree_band_m, v.bush_clearance_m);
          const int pick = rng.Uniform() < 0.5 ? 0 : 1;
          const double scale = rng.Uniform(0.6, 1.4), yaw = rng.Uniform(0, 2 * kPi), tint = rng.Uniform(0.85, 1.15);
          if (!c || NearTree(c->first, 0.4) || (!hedges_.empty() && c->second.lateral * OpenSideAt(c->second.s) > 0)) continue;
          Add(bushes[pick], c->first, 0.0, yaw, {scale, scale, scale}, tint);
        }
        if (near->distance > veg.grass_band_m + kBlock) continue;
        const int n_grass = Poisson(rng, v.grass_tufts_per_m2 * area);
        for (int k = 0; k < n_grass; ++k) {
          const auto c = candidate(veg.grass_band_m, 0.05);
          const double scale = rng.Uniform(0.6, 1.5), yaw = rng.Uniform(0, 2 * kPi), tint = rng.Uniform(0.8, 1.2);
          if (!c) continue;
          Add(grass, c->first, 0.0, yaw, {scale, scale, scale}, tint);
        }
      }
    }
  }

  World& w_;
  const WorldSpec& spec_;
  TrailIndex index_;
  std::map<std::int64_t, std::vector<std::pair<Eigen::Vector2d, double>>> tree_cells_;  // trunks and radii
};

void World::PlaceObjects() {
  ObjectPlacer(*this).Run();
  IndexSolids();
  IndexFoliage();
}

namespace {
// Where a tree's crown begins, as a fraction of its height: spruce branches
// reach almost to the ground, beech and birch are clear-stemmed.
double CrownBase(std::string_view name) { return name.rfind("spruce", 0) == 0 ? 0.15 : name == "birch" ? 0.35 : 0.3; }
}  // namespace

void World::IndexFoliage() {
  foliage_.clear();
  for (const auto& in : instances_) {
    if (in.asset >= std::size(kAssets)) continue;
    const AssetInfo& a = kAssets[in.asset];
    const Eigen::Vector3d base = in.position.cast<double>();
    const double sx = in.scale.x(), sz = in.scale.z();
    if (a.asset_class == AssetClass::kTree) {
      // Leaf area of broadleaf crowns and needles: ~0.6 per metre of chord
      // (a 5 m crown passes ~5 % of the sun: deep, dappled shade).
      const double b = CrownBase(a.name) * a.height_m * sz, top = a.height_m * sz;
      foliage_.push_back({base + Eigen::Vector3d(0, 0, 0.5 * (b + top)),
                          Eigen::Vector3d(0.85 * a.radius_m * sx, 0.85 * a.radius_m * sx, 0.5 * (top - b)), 0.6});
    } else if (a.asset_class == AssetClass::kBush) {
      foliage_.push_back({base + Eigen::Vector3d(0, 0, 0.5 * a.height_m * sz),
                          Eigen::Vector3d(0.8 * a.radius_m * sx, 0.8 * a.radius_m * sx, 0.5 * a.height_m * sz), 1.0});
    }
  }
  foliage_cells_.assign(static_cast<size_t>(solid_nx_) * solid_ny_, {});
  for (size_t k = 0; k < foliage_.size(); ++k) {
    const Foliage& f = foliage_[k];
    const int i0 = std::clamp(static_cast<int>((f.centre.x() - f.radii.x() - solid_origin_.x()) / kSolidCell), 0, solid_nx_ - 1);
    const int i1 = std::clamp(static_cast<int>((f.centre.x() + f.radii.x() - solid_origin_.x()) / kSolidCell), 0, solid_nx_ - 1);
    const int j0 = std::clamp(static_cast<int>((f.centre.y() - f.radii.y() - solid_origin_.y()) / kSolidCell), 0, solid_ny_ - 1);
    const int j1 = std::clamp(static_cast<int>((f.centre.y() + f.radii.y() - solid_origin_.y()) / kSolidCell), 0, solid_ny_ - 1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) foliage_cells_[static_cast<size_t>(j) * solid_nx_ + i].push_back(static_cast<int>(k));
  }
}

namespace {
// Whether the ray p + t d (t > 5 cm, so a surface does not shadow itself)
// meets the solid: analytic for upright cylinders and spheres, a slab test in
// the solid's yawed frame for boxes and lying cylinders (taken as their box).
bool RayHitsSolid(const Solid& s, const Eigen::Vector3d& p, const Eigen::Vector3d& d) {
  constexpr double kFrom = 0.05;
  const Eigen::Vector3d o = p - s.centre;
  if (s.shape == Solid::Shape::kSphere) {
    const double r = s.half_extents.x();
    const double b = o.dot(d), c = o.squaredNorm() - r * r, disc = b * b - c;
    return disc > 0 && -b + std::sqrt(disc) > kFrom;
  }
  if (s.shape == Solid::Shape::kCylinderZ) {
    const double r = s.half_extents.x(), h = s.half_extents.z();
    const double a = d.head<2>().squaredNorm(), b = o.head<2>().dot(d.head<2>()), c = o.head<2>().squaredNorm() - r * r;
    double t0 = -1e30, t1 = 1e30;
    if (a < 1e-12) {
      if (c > 0) return false;
    } else {
      const double disc = b * b - a * c;
      if (disc <= 0) return false;
      t0 = (-b - std::sqrt(disc)) / a;
      t1 = (-b + std::sqrt(disc)) / a;
    }
    // Clip to the cylinder's height.
    const double z0 = (-h - o.z()) / d.z(), z1 = (h - o.z()) / d.z();
    t0 = std::max(t0, std::min(z0, z1));
    t1 = std::min(t1, std::max(z0, z1));
    return t1 > std::max(t0, kFrom);
  }
  const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
  const Eigen::Vector3d lo(c * o.x() + sn * o.y(), -sn * o.x() + c * o.y(), o.z());
  const Eigen::Vector3d ld(c * d.x() + sn * d.y(), -sn * d.x() + c * d.y(), d.z());
  double t0 = kFrom, t1 = 1e30;
  for (int k = 0; k < 3; ++k) {
    const double h = s.half_extents[k];
    if (std::abs(ld[k]) < 1e-12) {
      if (std::abs(lo[k]) > h) return false;
      continue;
    }
    const double a = (-h - lo[k]) / ld[k], b = (h - lo[k]) / ld[k];
    t0 = std::max(t0, std::min(a, b));
    t1 = std::min(t1, std::max(a, b));
    if (t1 <= t0) return false;
  }
  return true;
}
}  // namespace

double World::LightTransmittance(const Eigen::Vector3d& p, const Eigen::Vector3d& to_light, int own,
                                 double* without_mapped) const {
  if (without_mapped) *without_mapped = 1.0;
  if (solid_cells_.empty() || to_light.z() <= 0) return 1.0;
  // Nothing stands higher than ~25 m: walk the ray's ground track cell by
  // cell (half-cell steps) until it is that high, gathering what it meets.
  constexpr double kTop = 26.0;
  const double reach = std::max(0.0, (kTop - p.z())) / to_light.z();
  const Eigen::Vector2d d = to_light.head<2>();
  const double horizontal = d.norm() * reach;
  const int steps = std::max(1, static_cast<int>(std::ceil(horizontal / (0.5 * kSolidCell)))) + 1;
  double optical = 0;
  // A solid in the way that a renderer's shadow map holds (trunks, logs,
  // the bridge, props); rocks darken both answers.
  bool mapped_hit = false;
  const auto builtin = BuiltinAssets();
  // Each occluder once: marks of those already taken, stamped with this
  // call's number (the thread's own, kept between calls and worlds: a
  // renderer asks this for every vertex it builds).
  thread_local std::vector<std::uint32_t> solid_seen, foliage_seen;
  thread_local std::uint32_t call = 0;
  if (++call == 0) {  // the stamps wrapped: forget them all
    std::fill(solid_seen.begin(), solid_seen.end(), 0u);
    std::fill(foliage_seen.begin(), foliage_seen.end(), 0u);
    call = 1;
  }
  if (solid_seen.size() < solids_.size()) solid_seen.resize(solids_.size(), 0u);
  if (foliage_seen.size() < foliage_.size()) foliage_seen.resize(foliage_.size(), 0u);
  // The half-cell steps meet most cells twice in a row (a ray straight up
  // stays in one): what a cell holds is taken at the first visit.
  size_t last_cell = std::numeric_limits<size_t>::max();
  for (int k = 0; k <= steps; ++k) {
    const Eigen::Vector2d q = p.head<2>() + d * (reach * k / steps);
    const int i = static_cast<int>(std::floor((q.x() - solid_origin_.x()) / kSolidCell));
    const int j = static_cast<int>(std::floor((q.y() - solid_origin_.y()) / kSolidCell));
    if (i < 0 || j < 0 || i >= solid_nx_ || j >= solid_ny_) continue;
    const size_t cell = static_cast<size_t>(j) * solid_nx_ + i;
    if (cell == last_cell) continue;
    last_cell = cell;
    for (int id : solid_cells_[cell]) {
      if (solid_seen[static_cast<size_t>(id)] == call) continue;
      solid_seen[static_cast<size_t>(id)] = call;
      const Solid& solid = solids_[id];
      if (solid.instance == own) continue;
      const bool rock = solid.instance >= 0 && instances_[static_cast<size_t>(solid.instance)].asset < builtin.size() &&
                        builtin[instances_[static_cast<size_t>(solid.instance)].asset].asset_class == AssetClass::kRock;
      if (mapped_hit && !rock) continue;  // the full answer is dark already
      if (!RayHitsSolid(solid, p, to_light)) continue;
      if (rock || !without_mapped) {
        if (without_mapped) *without_mapped = 0.0;
        return 0.0;
      }
      mapped_hit = true;
    }
    for (int id : foliage_cells_[cell]) {
      if (foliage_seen[static_cast<size_t>(id)] == call) continue;
      foliage_seen[static_cast<size_t>(id)] = call;
      // Chord of the ray through the ellipsoid (in its unit-sphere frame).
      const Foliage& f = foliage_[id];
      const Eigen::Vector3d o = (p - f.centre).cwiseQuotient(f.radii), v = to_light.cwiseQuotient(f.radii);
      const double a = v.squaredNorm(), b = o.dot(v), c = o.squaredNorm() - 1.0;
      const double disc = b * b - a * c;
      if (disc <= 0) continue;
      const double root = std::sqrt(disc);
      const double t0 = std::max(0.0, (-b - root) / a), t1 = (-b + root) / a;
      if (t1 > t0) optical += f.density * (t1 - t0);
    }
  }
  const double soft = std::exp(-optical);
  if (without_mapped) *without_mapped = soft;
  return mapped_hit ? 0.0 : soft;
}

void World::IndexSolids() {
  const Heightfield& hf = terrain_;
  solid_origin_ = hf.origin();
  solid_nx_ = static_cast<int>((hf.nx() - 1) * hf.cell() / kSolidCell) + 1;
  solid_ny_ = static_cast<int>((hf.ny() - 1) * hf.cell() / kSolidCell) + 1;
  solid_cells_.assign(static_cast<size_t>(solid_nx_) * solid_ny_, {});
  for (size_t k = 0; k < solids_.size(); ++k) {
    const Solid& s = solids_[k];
    const double reach = s.shape == Solid::Shape::kCylinderZ || s.shape == Solid::Shape::kSphere
                             ? s.half_extents.x()
                             : std::hypot(s.half_extents.x(), s.half_extents.y());
    const int i0 = std::clamp(static_cast<int>((s.centre.x() - reach - solid_origin_.x()) / kSolidCell), 0, solid_nx_ - 1);
    const int i1 = std::clamp(static_cast<int>((s.centre.x() + reach - solid_origin_.x()) / kSolidCell), 0, solid_nx_ - 1);
    const int j0 = std::clamp(static_cast<int>((s.centre.y() - reach - solid_origin_.y()) / kSolidCell), 0, solid_ny_ - 1);
    const int j1 = std::clamp(static_cast<int>((s.centre.y() + reach - solid_origin_.y()) / kSolidCell), 0, solid_ny_ - 1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) solid_cells_[static_cast<size_t>(j) * solid_nx_ + i].push_back(static_cast<int>(k));
  }
}

std::vector<int> World::SolidsNear(const Eigen::Vector2d& p, double radius) const {
  std::vector<int> out;
  if (solid_cells_.empty()) return out;
  const int i0 = std::clamp(static_cast<int>((p.x() - radius - solid_origin_.x()) / kSolidCell), 0, solid_nx_ - 1);
  const int i1 = std::clamp(static_cast<int>((p.x() + radius - solid_origin_.x()) / kSolidCell), 0, solid_nx_ - 1);
  const int j0 = std::clamp(static_cast<int>((p.y() - radius - solid_origin_.y()) / kSolidCell), 0, solid_ny_ - 1);
  const int j1 = std::clamp(static_cast<int>((p.y() + radius - solid_origin_.y()) / kSolidCell), 0, solid_ny_ - 1);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i)
      for (int k : solid_cells_[static_cast<size_t>(j) * solid_nx_ + i]) {
        const Solid& s = solids_[k];
        const double reach = s.shape == Solid::Shape::kCylinderZ || s.shape == Solid::Shape::kSphere
                                 ? s.half_extents.x()
                                 : std::hypot(s.half_extents.x(), s.half_extents.y());
        if ((s.centre.head<2>() - p).norm() <= reach + radius) out.push_back(k);
      }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

double World::SurfaceHeightAt(double x, double y) const {
  double top = -std::numeric_limits<double>::infinity();
  bool over_bridge = false;
  for (int k : SolidsNear({x, y}, 0.0)) {
    const auto column = solids_[k].ColumnAt(x, y);
    if (!column) continue;
    top = std::max(top, column->second);
    over_bridge = over_bridge || solids_[k].bridge;
  }
  const double ground = terrain_.HeightAt(x, y);
  return over_bridge ? top : std::max(ground, top);
}

bool World::IsOccupied(double x, double y, double z_lo, double z_hi) const {
  for (int k : SolidsNear({x, y}, 0.0)) {
    const auto column = solids_[k].ColumnAt(x, y);
    if (column && column->first <= z_hi && column->second >= z_lo) return true;
  }
  return false;
}

void World::AddTreadPatch(const TreadPatch& patch) {
  // MudAndPuddleAt looks 3.5 m either side along the trail; CoverAt's edge
  // reaches 1.31 semi-axes out (wobble and soft edge), 3.3 m for 2.5 m.
  for (const auto& [name, v] : {std::pair{"radius_along_m", patch.radius_along_m},
                                std::pair{"radius_across_m", patch.radius_across_m}})
    if (!(v > 0 && v <= 2.5))
      throw std::invalid_argument("tread patch: " + std::string(name) + " = " + std::to_string(v) + " not in (0, 2.5]");
  const auto at = std::upper_bound(patches_.begin(), patches_.end(), patch.s,
                                   [](double v, const TreadPatch& b) { return v < b.s; });
  patches_.insert(at, patch);
}

std::pair<double, double> World::MudAndPuddleAt(const Eigen::Vector2d& p, double s) const {
  double mud = 0, puddle = 0;
  auto it = std::lower_bound(patches_.begin(), patches_.end(), s - 3.5,
                             [](const TreadPatch& a, double v) { return a.s < v; });
  for (; it != patches_.end() && it->s <= s + 3.5; ++it) {
    const double cover = it->CoverAt(p);
    if (it->kind == TreadPatch::Kind::kMud)
      mud = std::max(mud, cover);
    else
      puddle = std::max(puddle, cover);
  }
  return {mud, puddle};
}

Surface World::SurfaceAt(const Eigen::Vector2d& p, double s_hint, double* s_found) const {
  for (int k : SolidsNear(p, 0.0)) {
    const Solid& solid = solids_[k];
    // The deck (the bridge's widest, flattest boxes) under p.
    if (solid.bridge && solid.half_extents.z() < 0.05 && solid.ColumnAt(p.x(), p.y()))
      return spec_.season == Season::kWinter ? Surface::kWetWood : Surface::kWood;
  }
  const TrailPoint tp = s_hint >= 0 ? trail_.Nearest(p, s_hint - 10, s_hint + 10) : trail_.Nearest(p);
  if (s_found) *s_found = tp.s;
  const bool on_tread = tp.lateral >= 0 ? tp.lateral <= tp.left_edge : -tp.lateral <= tp.right_edge;
  const SectionRun& section = SectionAt(tp.s);
  if (on_tread && tp.s > 0 && tp.s < trail_.length()) {
    const auto [mud, puddle] = MudAndPuddleAt(p, tp.s);
    if (std::max(mud, puddle) > 0.5) return Surface::kMud;
    switch (section.material) {
      case Material::kDirt: return Surface::kDirt;
      case Material::kGravel: return Surface::kGravel;
      case Material::kAsphalt: return Surface::kAsphalt;
      case Material::kLeafLitter: return Surface::kLeafLitter;
      case Material::kSnow: return Surface::kSnow;
      case Material::kSand: return Surface::kDirt;  // loam and grit: a dirt track's grip
    }
  }
  return section.type == SectionType::kForest ? Surface::kLeafLitter : Surface::kGrass;
}

std::vector<std::pair<std::string, int>> World::InstanceCounts() const {
  std::vector<int> counts(asset_names_.size(), 0);
  for (const auto& in : instances_) ++counts[in.asset];
  std::vector<std::pair<std::string, int>> out;
  for (size_t k = 0; k < counts.size(); ++k)
    if (counts[k] > 0) out.emplace_back(asset_names_[k], counts[k]);
  return out;
}

}  // namespace trail::worlds
