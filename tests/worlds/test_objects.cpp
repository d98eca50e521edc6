// Objects of a world: vegetation rules, obstacles, the bridge, sharp turns,
// puddles and mud, and the height/occupancy queries.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>

#include "trail/worlds/world.hpp"

namespace trail::worlds {
namespace {

constexpr double kPi = std::numbers::pi;

WorldSpec Tour() {
  WorldSpec spec;
  spec.seed = 7;
  spec.trail.length_m = 600;
  spec.terrain.margin_m = 20;
  spec.sections = {{SectionType::kField, 120, std::nullopt, std::nullopt},  {SectionType::kMixed, 120, std::nullopt, std::nullopt},
                   {SectionType::kForest, 120, std::nullopt, std::nullopt}, {SectionType::kPark, 120, std::nullopt, std::nullopt},
                   {SectionType::kCampus, 120, std::nullopt, std::nullopt}};
  return spec;
}

const World& TourWorld() {
  static const World w = World::Generate(Tour());
  return w;
}

int Count(const World& w, std::string_view name) {
  for (const auto& [n, c] : w.InstanceCounts())
    if (n == name) return c;
  return 0;
}

AssetClass ClassOf(const Instance& in) { return BuiltinAssets()[in.asset].asset_class; }

TEST(Objects, SameSpecSameObjectsOtherSeedOthers) {
  WorldSpec spec = Tour();
  spec.trail.length_m = 200;
  const World a = World::Generate(spec), b = World::Generate(spec);
  ASSERT_EQ(a.instances().size(), b.instances().size());
  EXPECT_EQ(a.Hash(), b.Hash());
  for (size_t k = 0; k < a.instances().size(); k += 97) {
    EXPECT_EQ(a.instances()[k].asset, b.instances()[k].asset);
    EXPECT_EQ(a.instances()[k].position, b.instances()[k].position);
  }
  // Vegetation alone changes the hash: the objects are part of the world.
  spec.vegetation.field.trees_per_ha = 50;
  EXPECT_NE(World::Generate(spec).Hash(), a.Hash());
  spec = Tour();
  spec.trail.length_m = 200;
  spec.seed = 8;
  EXPECT_NE(World::Generate(spec).Hash(), a.Hash());
}

TEST(Objects, NoVegetationOnTheTrailAndTreesKeepTheirClearance) {
  const World& w = TourWorld();
  const WorldSpec& spec = w.spec();
  int trees = 0, bushes = 0, grass = 0;
  for (const auto& in : w.instances()) {
    const AssetClass c = ClassOf(in);
    if (c != AssetClass::kTree && c != AssetClass::kBush && c != AssetClass::kGrass) continue;
    const Eigen::Vector2d p = in.position.head<2>().cast<double>();
    ASSERT_FALSE(w.trail().IsOnTrail(p)) << w.asset_names()[in.asset] << " at " << p.transpose();
    const TrailPoint tp = w.trail().Nearest(p);
    const double edge = std::abs(tp.lateral) - (tp.lateral >= 0 ? tp.left_edge : tp.right_edge);
    // Past the trail's ends plants may grow anywhere off the tread.
    const bool beyond_an_end = tp.s <= 0 || tp.s >= w.trail().length();
    const VegetationSpec& v = spec.vegetation.For(w.SectionAt(tp.s).type);
    bool turn_tree = false;
    for (const auto& t : w.sharp_turns()) turn_tree = turn_tree || &w.instances()[t.tree_instance] == &in;
    if (c == AssetClass::kTree) {
      ++trees;
      // The sharp turns' trees stand 0.5 m from the edge on purpose; the
      // park's woods past the bridge use the forest's density, not its rules.
      if (!turn_tree && !beyond_an_end) {
        EXPECT_GE(edge, std::min(v.tree_clearance_m, spec.vegetation.park.tree_clearance_m) - 1e-6);
      }
    } else if (c == AssetClass::kBush) {
      ++bushes;
      if (!beyond_an_end) {
        EXPECT_GE(edge, v.bush_clearance_m - 1e-6);
      }
    } else {
      ++grass;
      if (!beyond_an_end) {
        EXPECT_GT(edge, 0.0);
      }
    }
  }
  EXPECT_GT(trees, 500);
  EXPECT_GT(bushes, 500);
  EXPECT_GT(grass, 5000);
}

TEST(Objects, DensitiesFollowTheSectionRules) {
  const World& w = TourWorld();
  // Trees per hectare within 20 m of the trail, per section type.
  std::map<SectionType, int> trees, tall;
  for (const auto& in : w.instances()) {
    const TrailPoint tp = w.trail().Nearest(in.position.head<2>().cast<double>());
    if (tp.s < 5 || tp.s > w.trail().length() - 5) continue;
    const SectionType t = w.SectionAt(tp.s).type;
    if (ClassOf(in) == AssetClass::kTree && std::abs(tp.lateral) < 20) ++trees[t];
    if (w.asset_names()[in.asset] == "tall_grass") ++tall[t];
  }
  // Forest is far denser than field and campus; tall yellow grass grows
  // along field trails, not in forest or on campus.
  EXPECT_GT(trees[SectionType::kForest], 5 * std::max(1, trees[SectionType::kField]));
  EXPECT_GT(trees[SectionType::kForest], 5 * std::max(1, trees[SectionType::kCampus]));
  EXPECT_GT(tall[SectionType::kField], 800);  // ~5 per m per side over 120 m
  EXPECT_EQ(tall[SectionType::kForest], 0);
  EXPECT_EQ(tall[SectionType::kCampus], 0);
  // Forest: about trees_per_ha over the band (0.5 x 120 m x 40 m minus the
  // corridor), within the Poisson and hard-core spacing's reach.
  const double area_ha = 120.0 * 2 * 19.0 / 1e4;
  EXPECT_NEAR(trees[SectionType::kForest] / area_ha, w.spec().vegetation.forest.trees_per_ha,
              0.35 * w.spec().vegetation.forest.trees_per_ha);
}

// vegetation.<type>.conifer_fraction: about that share of a section's trees
// are spruces, the rest beech and birch; by default each type's own mix
// (the forest's 0.65, the field's 0.2); none, and no spruce at a sharp
// turn, where it is 0.
TEST(Objects, ASectionsConiferShareIsItsConiferFraction) {
  WorldSpec spec;
  spec.seed = 11;
  spec.trail.length_m = 300;
  spec.terrain.margin_m = 20;
  spec.sections = {{SectionType::kForest, 150, std::nullopt, std::nullopt},
                   {SectionType::kField, 150, std::nullopt, std::nullopt}};
  spec.vegetation.field.trees_per_ha = 300;  // enough field trees to count
  spec.trail.sharp_turns_per_km = 15;          // turns in the forest too
  std::map<double, double> forest_share;
  for (const double fraction : {-1.0, 0.0, 0.5, 1.0}) {  // -1: the default
    SCOPED_TRACE(fraction);
    if (fraction >= 0) spec.vegetation.forest.conifer_fraction = fraction;
    const World w = World::Generate(spec);
    std::map<SectionType, int> trees, spruces;
    for (const auto& in : w.instances()) {
      if (ClassOf(in) != AssetClass::kTree) continue;
      const TrailPoint tp = w.trail().Nearest(in.position.head<2>().cast<double>());
      if (tp.s < 5 || tp.s > w.trail().length() - 5 || std::abs(tp.s - 150) < 10) continue;
      const SectionType t = w.SectionAt(tp.s).type;
      ++trees[t];
      if (w.asset_names()[in.asset].rfind("spruce", 0) == 0) ++spruces[t];
    }
    ASSERT_GT(trees[SectionType::kForest], 300);
    ASSERT_GT(trees[SectionType::kField], 100);
    forest_share[fraction] = static_cast<double>(spruces[SectionType::kForest]) / trees[SectionType::kForest];
    // A forest's sharp turn winds around a spruce unless it has no conifers.
    int forest_turns = 0;
    for (const SharpTurn& turn : w.sharp_turns()) {
      if (w.SectionAt(0.5 * (turn.s_begin + turn.s_end)).type != SectionType::kForest) continue;
      ++forest_turns;
      const std::string& tree = w.asset_names()[w.instances()[static_cast<size_t>(turn.tree_instance)].asset];
      EXPECT_EQ(tree, fraction == 0 ? "beech_large" : "spruce_large");
    }
    EXPECT_GT(forest_turns, 0);
    // The other section keeps its own mix.
    EXPECT_NEAR(static_cast<double>(spruces[SectionType::kField]) / trees[SectionType::kField], 0.2, 0.08);
  }
  EXPECT_NEAR(forest_share[-1], 0.65, 0.07);
  // A field tree near a winding trail can lie nearest the forest's part of
  // it: a stray one in a few hundred.
  EXPECT_LT(forest_share[0], 0.01);
  EXPECT_NEAR(forest_share[0.5], 0.5, 0.07);
  EXPECT_GT(forest_share[1], 0.99);
}

TEST(Objects, HedgesLineOneSideOfTheTrailAndLeaveTheOtherOpen) {
  // A mixed wood whose every stretch has a hedge (hedge_fraction 1: a
  // wood's edge), and a field where half of them have (its own bushes are
  // too few to look like one): per metre of trail, which side has bushes in
  // the hedge's band (1.5-3.5 m beyond the tread's edge) within a metre
  // along, and what stands on the other side.
  WorldSpec spec;
  spec.seed = 11;
  spec.trail.length_m = 1200;
  spec.terrain.margin_m = 20;
  spec.trail.sharp_turns_per_km = 0;
  for (const auto& [type, fraction] : {std::pair{SectionType::kMixed, 1.0}, std::pair{SectionType::kField, 0.5}}) {
    SCOPED_TRACE(fraction);
    spec.sections = {{type, 1200, std::nullopt, std::nullopt}};
    spec.vegetation.mixed.hedge_fraction = spec.vegetation.field.hedge_fraction = fraction;
    const World w = World::Generate(spec);
    const int n = static_cast<int>(w.trail().length());
    std::vector<int> hedge_left(static_cast<size_t>(n), 0), hedge_right(static_cast<size_t>(n), 0);
    std::vector<int> woody_left(static_cast<size_t>(n), 0), woody_right(static_cast<size_t>(n), 0);
    for (const auto& in : w.instances()) {
      const AssetClass c = ClassOf(in);
      if (c != AssetClass::kTree && c != AssetClass::kBush) continue;
      const TrailPoint tp = w.trail().Nearest(in.position.head<2>().cast<double>());
      const auto [left, right] = w.trail().EdgesAt(tp.s);
      const double beyond = std::abs(tp.lateral) - (tp.lateral > 0 ? left : right);
      for (int k = static_cast<int>(tp.s) - 1; k <= static_cast<int>(tp.s) + 1; ++k) {
        if (k < 0 || k >= n) continue;
        auto& hedge = tp.lateral > 0 ? hedge_left : hedge_right;
        auto& woody = tp.lateral > 0 ? woody_left : woody_right;
        if (c == AssetClass::kBush && beyond > 1.5 && beyond < 3.5) ++hedge[static_cast<size_t>(k)];
        if (beyond < 20) ++woody[static_cast<size_t>(k)];
      }
    }
    int hedged = 0, left_hedged = 0, open_side_woody = 0;
    for (int k = 10; k < n - 10; ++k) {
      const bool l = hedge_left[static_cast<size_t>(k)] >= 2, r = hedge_right[static_cast<size_t>(k)] >= 2;
      if (l == r) continue;  // no hedge here (or the trail's end)
      ++hedged;
      left_hedged += l;
      // Across the trail from a hedge nothing woody stands within 20 m.
      open_side_woody += (l ? woody_right : woody_left)[static_cast<size_t>(k)] > 0;
    }
    const double share = static_cast<double>(hedged) / (n - 20);
    if (fraction == 1.0) EXPECT_GT(share, 0.9);
    else EXPECT_NEAR(share, 0.5, 0.25);
    // Both sides take turns, and the open side is open.
    EXPECT_GT(left_hedged, 0.15 * hedged);
    EXPECT_LT(left_hedged, 0.85 * hedged);
    EXPECT_LT(open_side_woody, 0.05 * hedged);
  }
}

TEST(Objects, EveryVegetationKindAndAssetIsProduced) {
  const World& w = TourWorld();
  for (const char* name : {"spruce_small", "spruce_large", "beech_small", "beech_large", "birch", "bush_round",
                           "bush_wide", "grass_tuft", "tall_grass", "bridge_deck", "bridge_post", "bridge_rail"})
    EXPECT_GT(Count(w, name), 0) << name;
  EXPECT_EQ(Count(w, "rmp400"), 0);  // the robot is not part of the world
}

TEST(Objects, NoVegetationWhenDisabled) {
  WorldSpec spec = Tour();
  spec.trail.length_m = 150;
  spec.vegetation.enabled = false;
  const World w = World::Generate(spec);
  for (const auto& in : w.instances()) {
    const AssetClass c = ClassOf(in);
    EXPECT_TRUE(c != AssetClass::kGrass && c != AssetClass::kBush) << w.asset_names()[in.asset];
  }
}

TEST(Objects, PlacedObstaclesAreWhereAndWhatTheSpecSays) {
  WorldSpec spec;
  spec.trail.length_m = 120;
  spec.obstacle_scatter.per_km = 0;
  spec.obstacles = {{ObstacleType::kBranch, 40, 0, 90, -1, 1},
                    {ObstacleType::kLog, 60, 0, 90, -1, 1},
                    {ObstacleType::kSplitLog, 70, -1.5, 0, -1, 1},
                    {ObstacleType::kRock, 80, 3.0, 0, -1, 1}};
  const World w = World::Generate(spec);
  ASSERT_EQ(w.obstacles().size(), 4u);
  const Obstacle& branch = w.obstacles()[0];
  EXPECT_EQ(branch.type, ObstacleType::kBranch);
  EXPECT_TRUE(branch.placed);
  EXPECT_TRUE(branch.on_trail);
  // Below a SICK LMS 291's scan plane 0.5 m up: invisible to it (Rasmussen et al. 2011).
  EXPECT_NEAR(branch.bottom_m, 0.3, 1e-9);
  EXPECT_LT(branch.top_m, 0.5);
  const Eigen::Vector2d c = w.trail().PointAt(40);
  const double ground = w.terrain().HeightAt(c.x(), c.y());
  EXPECT_FALSE(w.IsOccupied(c.x(), c.y(), ground, ground + 0.25));  // room under it
  EXPECT_TRUE(w.IsOccupied(c.x(), c.y(), ground + 0.3, ground + 0.4));
  EXPECT_FALSE(w.IsOccupied(c.x(), c.y(), ground + 0.5, ground + 1.5));  // the lidar's plane is clear
  // The log lies across the trail on the ground, spanning it.
  const Obstacle& log = w.obstacles()[1];
  EXPECT_TRUE(log.on_trail);
  EXPECT_NEAR(log.bottom_m, 0.0, 1e-9);
  const auto [left, right] = w.trail().EdgesAt(60);
  const double h = w.trail().HeadingAt(60);
  const Eigen::Vector2d n(-std::sin(h), std::cos(h));
  for (double u : {-right + 0.05, 0.0, left - 0.05}) {
    const Eigen::Vector2d q = w.trail().PointAt(60) + u * n;
    EXPECT_GT(w.SurfaceHeightAt(q.x(), q.y()), w.terrain().HeightAt(q.x(), q.y()) + 0.2) << u;
  }
  // The split log lies along the trail beside it, the rock 3 m to the left.
  EXPECT_FALSE(w.obstacles()[2].on_trail);
  EXPECT_FALSE(w.obstacles()[3].on_trail);
  const Solid& rock = w.solids()[w.obstacles()[3].solid];
  EXPECT_NEAR((rock.centre.head<2>() - (w.trail().PointAt(80) + 3.0 * Eigen::Vector2d(-std::sin(w.trail().HeadingAt(80)),
                                                                                        std::cos(w.trail().HeadingAt(80)))))
                  .norm(),
              0.0, 1e-6);
}

TEST(Objects, ScatteredObstaclesLieBesideTheTrail) {
  WorldSpec spec;
  spec.trail.length_m = 1000;
  spec.terrain.margin_m = 10;
  spec.obstacle_scatter.per_km = 40;
  spec.vegetation.enabled = false;
  const World w = World::Generate(spec);
  EXPECT_GT(w.obstacles().size(), 20u);
  EXPECT_LT(w.obstacles().size(), 60u);
  std::set<ObstacleType> types;
  for (const auto& ob : w.obstacles()) {
    types.insert(ob.type);
    EXPECT_FALSE(ob.on_trail) << Name(ob.type) << " at s = " << ob.s;
    // Every solid point of it is off the tread.
    const Solid& solid = w.solids()[ob.solid];
    for (double du = -1; du <= 1; du += 0.25)
      for (double dv = -1; dv <= 1; dv += 0.5) {
        const double c = std::cos(solid.yaw), s = std::sin(solid.yaw);
        const Eigen::Vector2d q = solid.centre.head<2>() + Eigen::Vector2d(c * du * solid.half_extents.x() - s * dv * solid.half_extents.y(),
                                                                           s * du * solid.half_extents.x() + c * dv * solid.half_extents.y());
        if (solid.ColumnAt(q.x(), q.y())) {
          EXPECT_FALSE(w.trail().IsOnTrail(q));
        }
      }
  }
  EXPECT_EQ(types.size(), 3u);  // rocks, logs and split logs
}

TEST(Objects, ParkBridgeSpansAGullyWithRailingsOnPosts) {
  WorldSpec spec;
  spec.trail.length_m = 200;
  spec.sections = {{SectionType::kField, 40, std::nullopt, std::nullopt}, {SectionType::kPark, 160, std::nullopt, std::nullopt}};
  const World w = World::Generate(spec);
  ASSERT_TRUE(w.bridge().has_value());
  const Bridge& b = *w.bridge();
  EXPECT_NEAR(b.s_end - b.s_begin, 60.0, 1e-9);
  EXPECT_NEAR(0.5 * (b.s_begin + b.s_end), 120.0, 1e-9);  // centred in the park
  // The trail runs straight and deck-wide over it.
  EXPECT_NEAR(w.trail().HeadingAt(b.s_begin + 1), w.trail().HeadingAt(b.s_end - 1), 1e-9);
  EXPECT_NEAR(w.trail().WidthAt(0.5 * (b.s_begin + b.s_end)), spec.bridge.width_m, 1e-9);
  // Under the middle of the deck the ground has fallen away; on the deck a
  // wheel stands on the planks, joined to the tread at both ends.
  const double mid = 0.5 * (b.s_begin + b.s_end);
  const Eigen::Vector2d c = w.trail().PointAt(mid);
  EXPECT_LT(w.terrain().HeightAt(c.x(), c.y()), b.DeckHeightAt(mid) - 0.8 * spec.bridge.gully_depth_m);
  // (The deck is laid in level 2 m pieces: within a step of the slope.)
  EXPECT_NEAR(w.SurfaceHeightAt(c.x(), c.y()), b.DeckHeightAt(mid), 0.02);
  for (double s : {b.s_begin - 0.5, b.s_end + 0.5}) {
    const Eigen::Vector2d q = w.trail().PointAt(s);
    EXPECT_NEAR(w.SurfaceHeightAt(q.x(), q.y()), b.DeckHeightAt(s), 0.08) << s;
  }
  // Posts every 2 m on both sides, two rails between each pair; the SICK
  // plane (0.5 m) meets the posts but not the rails (Rasmussen et al. 2011, forest 4890).
  EXPECT_EQ(Count(w, "bridge_post"), 2 * 31);
  EXPECT_EQ(Count(w, "bridge_rail"), 2 * 2 * 30);
  // Between two posts (they stand every 2 m from the deck's start).
  const double between = mid + 1.0;
  const double h = w.trail().HeadingAt(between);
  const Eigen::Vector2d side =
      w.trail().PointAt(between) + (0.5 * b.width_m + 0.05) * Eigen::Vector2d(-std::sin(h), std::cos(h));
  const double deck = b.DeckHeightAt(between);
  EXPECT_TRUE(w.IsOccupied(side.x(), side.y(), deck + spec.bridge.railing_height_m - 0.05,
                           deck + spec.bridge.railing_height_m - 0.03));  // the top rail
  EXPECT_FALSE(w.IsOccupied(side.x(), side.y(), deck + 0.45, deck + 0.5));  // between rails, between posts
  // No park bridge when the park is too short for it.
  spec.sections = {{SectionType::kField, 150, std::nullopt, std::nullopt}, {SectionType::kPark, 50, std::nullopt, std::nullopt}};
  EXPECT_FALSE(World::Generate(spec).bridge().has_value());
}

TEST(Objects, SharpTurnsWindAroundATreeOnTheirInside) {
  WorldSpec spec;
  spec.trail.length_m = 1000;
  spec.terrain.margin_m = 10;
  spec.trail.sharp_turns_per_km = 4;
  spec.vegetation.enabled = false;
  const World w = World::Generate(spec);
  ASSERT_GE(w.sharp_turns().size(), 2u);
  for (const SharpTurn& t : w.sharp_turns()) {
    // The heading turns through the angle over the turn.
    // (Its curvature blends in over 1 m about each end, and the gentle
    // process adds at most curvature_max_per_m over the 2 m measured beyond.)
    const double turned = std::remainder(w.trail().HeadingAt(t.s_end + 1) - w.trail().HeadingAt(t.s_begin - 1), 2 * kPi);
    EXPECT_NEAR(std::abs(turned), spec.trail.sharp_turn_angle_deg * kPi / 180, 2 * spec.trail.curvature_max_per_m + 0.02);
    ASSERT_GE(t.tree_instance, 0);
    const Instance& tree = w.instances()[t.tree_instance];
    EXPECT_EQ(ClassOf(tree), AssetClass::kTree);
    const TrailPoint tp = w.trail().Nearest(tree.position.head<2>().cast<double>());
    EXPECT_GT(tp.lateral * t.curvature, 0.0);  // on the inside
    EXPECT_LT(std::abs(tp.lateral), 2.5);       // right beside the trail
    EXPECT_FALSE(w.trail().IsOnTrail(tree.position.head<2>().cast<double>()));
  }
}

TEST(Trail, StraightRunsAreStraight) {
  WorldSpec spec;
  spec.trail.length_m = 1000;
  spec.terrain.margin_m = 10;
  spec.vegetation.enabled = false;
  spec.trail.straight_runs_per_km = 4;
  spec.trail.straight_run_length_m = 30;
  const World w = World::Generate(spec);
  ASSERT_GE(w.straight_runs().size(), 2u);
  ASSERT_LE(w.straight_runs().size(), 8u);
  for (const auto& [s0, s1] : w.straight_runs()) {
    EXPECT_NEAR(s1 - s0, 30.0, 1e-9);
    // The heading does not change along the run.
    EXPECT_NEAR(std::remainder(w.trail().HeadingAt(s1 - 0.5) - w.trail().HeadingAt(s0 + 0.5), 2 * kPi), 0.0, 1e-9);
    for (const auto& t : w.sharp_turns()) EXPECT_TRUE(t.s_end < s0 || t.s_begin > s1);
  }
}

TEST(Objects, PuddlesAndMudOnlyOnSoftTreads) {
  WorldSpec spec;
  spec.trail.length_m = 1000;
  spec.terrain.margin_m = 10;
  spec.vegetation.enabled = false;
  spec.trail.puddles_per_km = 30;
  spec.trail.mud_patches_per_km = 30;
  spec.sections = {{SectionType::kField, 500, std::nullopt, std::nullopt}, {SectionType::kCampus, 500, std::nullopt, std::nullopt}};
  const World w = World::Generate(spec);
  int puddles = 0, mud = 0;
  for (const TreadPatch& p : w.tread_patches()) {
    EXPECT_NE(w.SectionAt(p.s).material, Material::kAsphalt);
    (p.kind == TreadPatch::Kind::kPuddle ? puddles : mud)++;
    EXPECT_TRUE(w.trail().IsOnTrail(p.centre));
    const auto [m, water] = w.MudAndPuddleAt(p.centre, p.s);
    EXPECT_GT(p.kind == TreadPatch::Kind::kPuddle ? water : m, 0.9);
    // Fades to nothing away from it.
    const Eigen::Vector2d far = p.centre + Eigen::Vector2d(3 * p.radius_along_m, 0).cwiseMax(Eigen::Vector2d(2.5, 0));
    EXPECT_EQ(p.CoverAt(far), 0.0);
  }
  EXPECT_GT(puddles, 5);  // ~15 expected on the field half
  EXPECT_GT(mud, 5);
}

TEST(Objects, AHandPlacedPatchIsMudWhereItLiesAndChecksItsSize) {
  WorldSpec spec;
  spec.trail.length_m = 60;
  spec.terrain.margin_m = 10;
  spec.vegetation.enabled = false;
  spec.trail.puddles_per_km = 0;
  spec.trail.mud_patches_per_km = 0;
  spec.sections = {{SectionType::kField, 60, Material::kDirt, std::nullopt}};
  World w = World::Generate(spec);
  const std::uint64_t bare = w.Hash();
  TreadPatch p;
  p.kind = TreadPatch::Kind::kMud;
  p.s = 30;
  p.centre = w.trail().PointAt(30);
  p.heading = w.trail().HeadingAt(30);
  p.radius_along_m = 1.5;
  p.radius_across_m = 0.4;
  EXPECT_EQ(w.SurfaceAt(p.centre), Surface::kDirt);
  w.AddTreadPatch(p);
  EXPECT_EQ(w.SurfaceAt(p.centre), Surface::kMud);
  EXPECT_EQ(w.SurfaceAt(w.trail().PointAt(34)), Surface::kDirt);
  EXPECT_NE(w.Hash(), bare);
  p.radius_across_m = 3.0;
  try {
    w.AddTreadPatch(p);
    ADD_FAILURE() << "a 3 m semi-axis was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("radius_across_m"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(0, 2.5]"), std::string::npos) << e.what();
  }
  EXPECT_EQ(w.tread_patches().size(), 1u);
}

TEST(Objects, SolidsAnswerHeightAndOccupancy) {
  Solid log;
  log.shape = Solid::Shape::kCylinderX;
  log.centre = {1, 2, 0.2};
  log.half_extents = {2, 0.2, 0.2};
  log.yaw = kPi / 2;  // along +y
  EXPECT_TRUE(log.Contains({1, 3.9, 0.2}));
  EXPECT_FALSE(log.Contains({1.3, 2, 0.2}));
  const auto column = log.ColumnAt(1, 2);
  ASSERT_TRUE(column.has_value());
  EXPECT_NEAR(column->first, 0.0, 1e-12);
  EXPECT_NEAR(column->second, 0.4, 1e-12);
  Solid rock;
  rock.shape = Solid::Shape::kSphere;
  rock.centre = {0, 0, 0};
  rock.half_extents = {0.5, 0.5, 0.5};
  EXPECT_NEAR(rock.ColumnAt(0.3, 0)->second, 0.4, 1e-12);
  EXPECT_FALSE(rock.ColumnAt(0.6, 0).has_value());
  // In a world: the trunk of a sharp turn's tree occupies its column.
  const World& w = TourWorld();
  ASSERT_FALSE(w.sharp_turns().empty());
  const Instance& tree = w.instances()[w.sharp_turns()[0].tree_instance];
  EXPECT_TRUE(w.IsOccupied(tree.position.x(), tree.position.y(), tree.position.z() + 0.5, tree.position.z() + 1.0));
  EXPECT_GT(w.SurfaceHeightAt(tree.position.x(), tree.position.y()), tree.position.z() + 3.0);
  EXPECT_FALSE(w.SolidsNear(tree.position.head<2>().cast<double>(), 0.1).empty());
}

TEST(WorldSpec, BadObjectKeysNameKeyAndValue) {
  auto message = [](const WorldSpec& spec) {
    try {
      spec.Validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  WorldSpec spec;
  spec.vegetation.forest.trees_per_ha = 1e5;  // one tree per 0.1 m^2: impossible
  EXPECT_NE(message(spec).find("vegetation.forest.trees_per_ha = 100000"), std::string::npos) << message(spec);
  EXPECT_NE(message(spec).find("at most one tree per 4 m^2"), std::string::npos);
  spec = {};
  spec.vegetation.mixed.conifer_fraction = 1.5;
  EXPECT_NE(message(spec).find("vegetation.mixed.conifer_fraction = 1.5"), std::string::npos) << message(spec);
  spec = {};
  spec.vegetation.field.grass_tufts_per_m2 = -1;
  EXPECT_NE(message(spec).find("vegetation.field.grass_tufts_per_m2 = -1"), std::string::npos);
  spec = {};
  spec.obstacles = {{ObstacleType::kLog, 400, 0, 90, -1, 1}};  // beyond the 250 m trail
  EXPECT_NE(message(spec).find("obstacles[0].s_m = 400"), std::string::npos) << message(spec);
  spec = {};
  spec.bridge.width_m = 0.2;
  EXPECT_NE(message(spec).find("bridge.width_m = 0.2"), std::string::npos);
  spec = {};
  spec.trail.sharp_turn_radius_m = 1;
  EXPECT_NE(message(spec).find("trail.sharp_turn_radius_m = 1"), std::string::npos);
  spec = {};
  spec.props = {PropSpec{}};
  EXPECT_NE(message(spec).find("props[0].mesh = '' is invalid: must name a mesh file"), std::string::npos);
  EXPECT_FALSE(ParseObstacleType("boulder").has_value());
  EXPECT_EQ(AllowedNames<ObstacleType>(), "rock, log, branch, split_log");
}

TEST(Assets, CatalogueNamesAreUniqueAndSizesSane) {
  std::set<std::string_view> names;
  for (const AssetInfo& a : BuiltinAssets()) {
    EXPECT_TRUE(names.insert(a.name).second) << a.name;
    EXPECT_EQ(FindBuiltinAsset(a.name), static_cast<int>(&a - BuiltinAssets().data()));
    EXPECT_GE(a.height_m, 0);
    EXPECT_GT(a.radius_m, 0);
    EXPECT_LE(a.solid_radius_m, a.radius_m);
  }
  EXPECT_FALSE(FindBuiltinAsset("unicorn").has_value());
}

}  // namespace
}  // namespace trail::worlds

namespace trail::worlds {
namespace {

TEST(Light, CrownsShadeTrunksBlockOpenGroundIsLit) {
  WorldSpec spec;
  spec.trail.length_m = 60;
  spec.vegetation.enabled = false;
  spec.obstacle_scatter.per_km = 0;
  spec.trail.sharp_turns_per_km = 0;
  // A 10 m pole 4 m left of the trail at s = 20 (a solid prop).
  spec.props = {PropSpec{"pole.obj", 20.0, 4.0, 0.0, 1.0, 0.3, 10.0}};
  const World w = World::Generate(spec);
  const Eigen::Vector3d sun = Eigen::Vector3d(-1, 0, 1).normalized();  // from the west, 45 degrees up
  const Eigen::Vector3d base = w.instances().back().position.cast<double>();
  // East of the pole, on the ground, the sun is behind it.
  const Eigen::Vector3d shaded = w.GroundAt(base.head<2>() + Eigen::Vector2d(3.0, 0)) + Eigen::Vector3d(0, 0, 0.03);
  EXPECT_EQ(w.LightTransmittance(shaded, sun), 0.0);
  // A metre aside, and on open ground, it is not; nor is the sky above.
  const Eigen::Vector3d lit = w.GroundAt(base.head<2>() + Eigen::Vector2d(3.0, 1.0)) + Eigen::Vector3d(0, 0, 0.03);
  EXPECT_EQ(w.LightTransmittance(lit, sun), 1.0);
  EXPECT_EQ(w.LightTransmittance(shaded, Eigen::Vector3d::UnitZ()), 1.0);
  // A point on the pole itself does not shade itself.
  const int pole = static_cast<int>(w.instances().size()) - 1;
  EXPECT_EQ(w.LightTransmittance(base + Eigen::Vector3d(0, 0, 1), sun, pole), 1.0);
  // Without the solids a renderer's shadow map holds (the pole is one), the
  // point behind it is lit; a rock's shadow stays in both answers.
  double unmapped = -1;
  EXPECT_EQ(w.LightTransmittance(shaded, sun, -1, &unmapped), 0.0);
  EXPECT_EQ(unmapped, 1.0);
  EXPECT_EQ(w.LightTransmittance(lit, sun, -1, &unmapped), 1.0);
  EXPECT_EQ(unmapped, 1.0);
  WorldSpec rocky = spec;
  rocky.props.clear();
  rocky.obstacles = {ObstacleSpec{ObstacleType::kRock, 20.0, 4.0, 0.0, -1.0, 2.0}};
  const World r = World::Generate(rocky);
  const Eigen::Vector3d rock = r.instances().back().position.cast<double>();
  const Eigen::Vector3d behind_rock = r.GroundAt(rock.head<2>() + Eigen::Vector2d(0.6, 0)) + Eigen::Vector3d(0, 0, 0.03);
  EXPECT_EQ(r.LightTransmittance(behind_rock, sun, -1, &unmapped), 0.0);
  EXPECT_EQ(unmapped, 0.0);
  // Under a forest's canopy the sky straight up is mostly hidden, and the
  // sun comes through in patches.
  WorldSpec forest;
  forest.trail.length_m = 120;
  forest.sections = {{SectionType::kForest, 120, std::nullopt, std::nullopt}};
  const World f = World::Generate(forest);
  double sky = 0, sun_sum = 0;
  int n = 0, dark = 0, bright = 0;
  for (double s = 20; s < 100; s += 1.0) {
    const Eigen::Vector2d c = f.trail().PointAt(s) + 6.0 * Eigen::Vector2d(-std::sin(f.trail().HeadingAt(s)), std::cos(f.trail().HeadingAt(s)));
    const Eigen::Vector3d p = f.GroundAt(c) + Eigen::Vector3d(0, 0, 0.03);
    const double t_sun = f.LightTransmittance(p, Eigen::Vector3d(0.5, 0.5, 0.707).normalized());
    sky += f.LightTransmittance(p, Eigen::Vector3d::UnitZ());
    sun_sum += t_sun;
    dark += t_sun < 0.1;
    bright += t_sun > 0.8;
    ++n;
  }
  EXPECT_LT(sun_sum / n, 0.6);
  EXPECT_LT(sky / n, 0.7);
  EXPECT_GT(dark, 5);    // shade
  EXPECT_GT(bright, 3);  // and sun flecks
}

}  // namespace
}  // namespace trail::worlds

namespace trail::worlds {
namespace {

TEST(Surfaces, WhatAWheelRollsOn) {
  WorldSpec spec;
  spec.trail.length_m = 200;
  spec.sections = {{SectionType::kForest, 60, std::nullopt, std::nullopt}, {SectionType::kPark, 140, std::nullopt, std::nullopt}};
  spec.bridge.s_m = 100;
  spec.bridge.length_m = 30;
  spec.trail.mud_patches_per_km = 40;
  spec.trail.puddles_per_km = 0;
  const World w = World::Generate(spec);
  auto beside = [&](double s, double lateral) {
    const double h = w.trail().HeadingAt(s);
    return Eigen::Vector2d(w.trail().PointAt(s) + lateral * Eigen::Vector2d(-std::sin(h), std::cos(h)));
  };
  EXPECT_EQ(w.SurfaceAt(beside(30, 4)), Surface::kLeafLitter);  // forest floor
  EXPECT_EQ(w.SurfaceAt(beside(80, 4)), Surface::kGrass);       // park lawn
  EXPECT_EQ(w.SurfaceAt(beside(80, 0)), Surface::kGravel);      // park path
  EXPECT_EQ(w.SurfaceAt(beside(115, 0)), Surface::kWood);       // the deck
  // A mud patch's centre is mud.
  int mud = 0;
  for (const auto& p : w.tread_patches()) {
    if (p.kind != TreadPatch::Kind::kMud) continue;
    EXPECT_EQ(w.SurfaceAt(p.centre), Surface::kMud);
    ++mud;
  }
  EXPECT_GT(mud, 0);
  // In winter the deck is wet.
  spec.season = Season::kWinter;
  EXPECT_EQ(World::Generate(spec).SurfaceAt(beside(115, 0)), Surface::kWetWood);
  // The same answer with a hint, and grip ordered as on real ground.
  double s_found = -1;
  EXPECT_EQ(w.SurfaceAt(beside(80, 0), 78.0, &s_found), Surface::kGravel);
  EXPECT_NEAR(s_found, 80.0, 0.3);
  EXPECT_GT(FrictionOf(Surface::kAsphalt).mu, FrictionOf(Surface::kGrass).mu);
  EXPECT_GT(FrictionOf(Surface::kGrass).mu, FrictionOf(Surface::kMud).mu);
  EXPECT_GT(FrictionOf(Surface::kWood).mu, FrictionOf(Surface::kWetWood).mu);
  EXPECT_GT(FrictionOf(Surface::kMud).rolling, FrictionOf(Surface::kAsphalt).rolling);
}

}  // namespace
}  // namespace trail::worlds
