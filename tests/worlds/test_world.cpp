#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <numbers>

#include "trail/common/validation.hpp"
#include "trail/worlds/world.hpp"

namespace trail::worlds {
namespace {

TEST(World, SameSeedSameWorldOtherSeedOtherWorld) {
  WorldSpec spec;
  spec.trail.length_m = 80;
  const World a = World::Generate(spec), b = World::Generate(spec);
  EXPECT_EQ(a.Hash(), b.Hash());
  spec.seed = 2;
  EXPECT_NE(World::Generate(spec).Hash(), a.Hash());
}

TEST(World, GeneratedTrailRespectsItsSpec) {
  WorldSpec spec;
  spec.trail.length_m = 300;
  const World w = World::Generate(spec);
  const Trail& t = w.trail();
  EXPECT_NEAR(t.length(), 300, 1e-9);
  double max_kappa = 0;
  for (size_t i = 1; i + 1 < t.points().size(); ++i) {
    const double h0 = std::atan2((t.points()[i] - t.points()[i - 1]).y(), (t.points()[i] - t.points()[i - 1]).x());
    const double h1 = std::atan2((t.points()[i + 1] - t.points()[i]).y(), (t.points()[i + 1] - t.points()[i]).x());
    const double s = static_cast<double>(i) * t.spacing();
    bool in_turn = false;
    for (const auto& turn : w.sharp_turns()) in_turn = in_turn || (s > turn.s_begin - 1.5 && s < turn.s_end + 1.5);
    if (in_turn) continue;  // sharp turns are sharper than the process's maximum on purpose
    max_kappa = std::max(max_kappa, std::abs(std::remainder(h1 - h0, 2 * std::numbers::pi)) / t.spacing());
  }
  EXPECT_LE(max_kappa, spec.trail.curvature_max_per_m * 1.01);
  EXPECT_GT(max_kappa, 0.3 * spec.trail.curvature_max_per_m);  // it does curve
  for (double wdt : t.widths()) {
    EXPECT_GE(wdt, spec.trail.width_min_m);
    EXPECT_LE(wdt, spec.trail.width_max_m);
  }
  // The terrain covers the trail with its margin, and is gentle.
  const auto& hf = w.terrain();
  for (const auto& p : t.points()) {
    EXPECT_GT(p.x() - hf.origin().x(), spec.terrain.margin_m - 1);
    EXPECT_GT(p.y() - hf.origin().y(), spec.terrain.margin_m - 1);
  }
  double max_grade = 0;
  for (int j = 0; j + 1 < hf.ny(); j += 3)
    for (int i = 0; i + 1 < hf.nx(); i += 3)
      max_grade = std::max(max_grade, std::abs(hf.at(i + 1, j) - hf.at(i, j)) / hf.cell());
  EXPECT_LT(max_grade, 0.25);
}

// A hand-made trail: straight along +x from (0, 0) to (10, 0), 2 m wide.
World StraightWorld() {
  std::vector<Eigen::Vector2d> pts;
  std::vector<double> widths;
  for (int i = 0; i <= 10; ++i) {
    pts.emplace_back(i, 0);
    widths.push_back(2.0);
  }
  Heightfield hf({-5, -5}, 0.5, 41, 21);
  for (int j = 0; j < hf.ny(); ++j)
    for (int i = 0; i < hf.nx(); ++i) hf.at(i, j) = static_cast<float>(0.1 * i);  // 0.2 rise per m in x
  return World(WorldSpec{}, hf, Trail(pts, widths, 1.0));
}

TEST(Trail, GroundTruthQueriesOnAHandMadeTrail) {
  const World w = StraightWorld();
  const Trail& t = w.trail();
  const TrailPoint p = t.Nearest({3.25, 0.6});
  EXPECT_NEAR(p.s, 3.25, 1e-12);
  EXPECT_NEAR(p.lateral, 0.6, 1e-12);  // left of the direction of travel
  EXPECT_NEAR(p.heading, 0.0, 1e-12);
  EXPECT_NEAR(p.width, 2.0, 1e-12);
  EXPECT_NEAR(t.Nearest({7.0, -0.4}).lateral, -0.4, 1e-12);
  EXPECT_TRUE(t.IsOnTrail({5, 0.99}));
  EXPECT_FALSE(t.IsOnTrail({5, 1.01}));
  EXPECT_FALSE(t.IsOnTrail({-0.5, 0}));   // before the start
  EXPECT_FALSE(t.IsOnTrail({10.5, 0}));   // past the end
  EXPECT_NEAR((t.PointAt(4.5) - Eigen::Vector2d(4.5, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR(t.HeadingAt(4.5), 0.0, 1e-12);
}

TEST(Trail, PolygonOverAnArcLengthRange) {
  const World w = StraightWorld();
  const auto poly = w.trail().Polygon(2.0, 7.0, 0.5);
  ASSERT_GE(poly.size(), 4u);
  // Shoelace area: 5 m long, 2 m wide, counter-clockwise.
  double area = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  EXPECT_NEAR(0.5 * area, 10.0, 1e-9);
  EXPECT_NEAR(poly.front().y(), -1.0, 1e-12);  // starts on the right border
  EXPECT_TRUE(w.trail().Polygon(5.0, 5.0).empty());
}

TEST(Heightfield, HeightAndNormalOfThePlanarSurface) {
  const World w = StraightWorld();
  // h = 0.1 * i = 0.2 (x + 5) on a 0.5 m grid.
  EXPECT_NEAR(w.terrain().HeightAt(2.3, 1.7), 0.2 * (2.3 + 5), 1e-6);
  const Eigen::Vector3d n = w.terrain().NormalAt(2.3, 1.7);
  EXPECT_NEAR(n.x(), -0.2 / std::sqrt(1.04), 1e-6);
  EXPECT_NEAR(n.z(), 1.0 / std::sqrt(1.04), 1e-6);
}

TEST(Heightfield, SplitsCellsAlongTheBulletDiagonal) {
  // One raised vertex (i+1, j+1): the triangle (i,j),(i+1,j),(i,j+1) below
  // the (i+1,j)-(i,j+1) diagonal must stay flat.
  Heightfield hf({0, 0}, 1.0, 2, 2);
  hf.at(1, 1) = 1.0f;
  EXPECT_DOUBLE_EQ(hf.HeightAt(0.3, 0.3), 0.0);
  EXPECT_NEAR(hf.HeightAt(0.8, 0.8), 0.6, 1e-12);
}

TEST(World, TrailFieldMatchesIsOnTrail) {
  WorldSpec spec;
  spec.trail.length_m = 60;
  const World w = World::Generate(spec);
  const auto field = w.ComputeTrailField(6.0);
  const auto& hf = w.terrain();
  int checked = 0;
  for (int j = 0; j < hf.ny(); j += 2)
    for (int i = 0; i < hf.nx(); i += 2) {
      const float d = field.edge_distance_m[static_cast<size_t>(j) * hf.nx() + i];
      if (std::abs(d) < 0.02f) continue;  // too close to the edge to call
      const Eigen::Vector2d p = hf.Vertex(i, j).head<2>();
      ASSERT_EQ(d < 0, w.trail().IsOnTrail(p)) << "at " << p.transpose();
      ++checked;
    }
  EXPECT_GT(checked, 1000);
}

TEST(WorldSpec, ValidationNamesTheKey) {
  WorldSpec spec;
  spec.trail.width_mean_m = -1;
  try {
    spec.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("trail.width_mean_m"), std::string::npos);
  }
}

}  // namespace
}  // namespace trail::worlds

namespace trail::worlds {
namespace {

// A section's width_m narrows the trail there: its widths and borders'
// raggedness are the same world's without it, scaled by width_m / the
// trail's mean, blended over section_blend_m; the other sections keep
// theirs to the bit; a width outside [0.2, trail.width_mean_m] is an error
// naming the section's key.
TEST(Sections, ASectionsWidthNarrowsTheTrailThere) {
  WorldSpec spec;
  spec.trail.length_m = 300;
  spec.sections = {{SectionType::kField, 100, std::nullopt, std::nullopt},
                   {SectionType::kMixed, 100, std::nullopt, std::nullopt},
                   {SectionType::kForest, 100, std::nullopt, std::nullopt}};
  const World wide = World::Generate(spec);
  spec.sections[1].width_m = 0.4;
  const World narrow = World::Generate(spec);
  const double k = 0.4 / spec.trail.width_mean_m;
  const double blend = spec.appearance.section_blend_m;
  std::vector<double> inside;
  for (double s = 0; s <= 300; s += 0.5) {
    const double w0 = wide.trail().WidthAt(s), w1 = narrow.trail().WidthAt(s);
    const auto [l0, r0] = wide.trail().EdgesAt(s);
    const auto [l1, r1] = narrow.trail().EdgesAt(s);
    if (s < 100 - blend / 2 || s > 200 + blend / 2) {
      EXPECT_EQ(w1, w0) << "s = " << s;
      EXPECT_EQ(l1, l0) << "s = " << s;
      EXPECT_EQ(r1, r0) << "s = " << s;
    } else if (s > 100 + blend / 2 && s < 200 - blend / 2) {
      EXPECT_NEAR(w1, k * w0, 1e-9) << "s = " << s;
      EXPECT_NEAR(l1, k * l0, 1e-9) << "s = " << s;
      EXPECT_NEAR(r1, k * r0, 1e-9) << "s = " << s;
      inside.push_back(w1);
    } else {
      EXPECT_LT(w1, w0 + 1e-12) << "s = " << s;
      EXPECT_GT(w1, k * w0 - 1e-12) << "s = " << s;
    }
  }
  ASSERT_FALSE(inside.empty());
  const double mean = std::accumulate(inside.begin(), inside.end(), 0.0) / static_cast<double>(inside.size());
  EXPECT_NEAR(mean, 0.4, 0.1);
  // What is on the trail follows: a point 0.3 m off the centreline
  // mid-section is on the wide trail (at least 0.8 m wide) and off the
  // narrowed one (at most 1.6 k).
  const Eigen::Vector2d p = wide.trail().PointAt(150);
  const double h = wide.trail().HeadingAt(150);
  const Eigen::Vector2d off = p + 0.3 * Eigen::Vector2d(-std::sin(h), std::cos(h));
  EXPECT_TRUE(wide.trail().IsOnTrail(off));
  EXPECT_FALSE(narrow.trail().IsOnTrail(off));
  for (const double bad : {0.1, spec.trail.width_mean_m + 0.1}) {
    spec.sections[1].width_m = bad;
    try {
      spec.Validate();
      ADD_FAILURE() << "width_m " << bad << " accepted";
    } catch (const common::ValidationError& e) {
      EXPECT_EQ(e.key(), "sections[1].width_m");
    }
  }
}

TEST(Sections, ExplicitSectionsAndDefaultMaterials) {
  WorldSpec spec;
  spec.trail.length_m = 200;
  spec.sections = {{SectionType::kField, 40, std::nullopt, std::nullopt},
                   {SectionType::kCampus, 40, std::nullopt, std::nullopt},
                   {SectionType::kPark, 40, Material::kSnow, std::nullopt},
                   {SectionType::kForest, 1, std::nullopt, std::nullopt}};  // the last runs to the end
  const World w = World::Generate(spec);
  ASSERT_EQ(w.sections().size(), 4u);
  EXPECT_EQ(w.SectionAt(10).type, SectionType::kField);
  EXPECT_EQ(w.SectionAt(10).material, Material::kDirt);
  EXPECT_EQ(w.SectionAt(50).material, Material::kAsphalt);  // campus default
  EXPECT_EQ(w.SectionAt(100).material, Material::kSnow);    // given
  EXPECT_EQ(w.SectionAt(199).type, SectionType::kForest);
  EXPECT_DOUBLE_EQ(w.sections().back().s_end, w.trail().length());
  // Albedos follow the sections and blend across a boundary.
  EXPECT_TRUE(w.TreadAlbedoAt(60).isApprox(MaterialAlbedo(Material::kAsphalt)));
  const Eigen::Vector3d mid = w.TreadAlbedoAt(40);
  EXPECT_TRUE(mid.isApprox(0.5 * (MaterialAlbedo(Material::kDirt) + MaterialAlbedo(Material::kAsphalt))));
  // So do the materials' textures: the dirt's stones fade into the asphalt's
  // even grain.
  EXPECT_DOUBLE_EQ(w.TreadTextureAt(60).stones, TextureOf(Material::kAsphalt).stones);
  EXPECT_DOUBLE_EQ(w.TreadTextureAt(60).amplitude, TextureOf(Material::kAsphalt).amplitude);
  EXPECT_NEAR(w.TreadTextureAt(40).stones, 0.5 * (TextureOf(Material::kDirt).stones + TextureOf(Material::kAsphalt).stones), 1e-12);
}

TEST(Sections, GeneratedSequenceCoversTheTrailWithEveryKind) {
  WorldSpec spec;
  spec.trail.length_m = 1000;
  spec.terrain.margin_m = 10;
  const World w = World::Generate(spec);
  double covered = 0;
  bool seen[3] = {false, false, false};
  for (size_t i = 0; i < w.sections().size(); ++i) {
    const SectionRun& r = w.sections()[i];
    covered += r.s_end - r.s_begin;
    if (i > 0) {
      EXPECT_DOUBLE_EQ(r.s_begin, w.sections()[i - 1].s_end);
      EXPECT_NE(r.type, w.sections()[i - 1].type);
    }
    ASSERT_LE(static_cast<int>(r.type), 2);  // field, mixed or forest
    seen[static_cast<int>(r.type)] = true;
  }
  EXPECT_NEAR(covered, 1000, 1e-9);
  EXPECT_TRUE(seen[0] && seen[1] && seen[2]);
}

TEST(Seasons, WinterBordersContrastLessWithDirt) {
  for (SectionType t : {SectionType::kField, SectionType::kMixed, SectionType::kForest}) {
    const Eigen::Vector3d dirt = MaterialAlbedo(Material::kDirt);
    const double summer = (BorderAlbedo(t, Season::kSummer) - dirt).norm();
    const double winter = (BorderAlbedo(t, Season::kWinter) - dirt).norm();
    EXPECT_LT(winter, summer) << Name(t);
  }
  EXPECT_EQ(DefaultMaterial(SectionType::kForest, Season::kWinter), Material::kLeafLitter);
}

// The unit vector to the trail's left at s.
Eigen::Vector2d LeftOfTrail(const World& w, double s) {
  const double h = w.trail().HeadingAt(s);
  return {-std::sin(h), std::cos(h)};
}

TEST(Seasons, SpringGrassIsDormantOliveWithNewGreenInPatches) {
  // Early spring: the open ground last year's grass, olive (red and green
  // above blue, darker than winter's straw), new green through it in
  // patches of a few metres that take part of the ground, from the
  // world's seed; the forest's floor and tread last autumn's leaves.
  for (SectionType t : {SectionType::kField, SectionType::kPark, SectionType::kMixed}) {
    const Eigen::Vector3d spring = BorderAlbedo(t, Season::kSpring), winter = BorderAlbedo(t, Season::kWinter);
    EXPECT_GT(spring.y(), 2.5 * spring.z()) << Name(t);
    EXPECT_GT(spring.x(), spring.y()) << Name(t);
    EXPECT_LT(spring.sum(), winter.sum()) << Name(t);
  }
  WorldSpec spec;
  spec.seed = 9;
  spec.season = Season::kSpring;
  spec.trail.length_m = 120;
  spec.terrain.margin_m = 10;
  spec.sections = {{SectionType::kField, 80, std::nullopt, std::nullopt}, {SectionType::kForest, 40, std::nullopt, std::nullopt}};
  spec.appearance.section_blend_m = 0;
  const World w = World::Generate(spec);
  const Eigen::Vector3d dormant = BorderAlbedo(SectionType::kField, Season::kSpring);
  const Eigen::Vector3d green = BorderAlbedo(SectionType::kField, Season::kSummer);
  int points = 0, greener = 0;
  for (double s = 5; s < 75; s += 0.7)
    for (double lateral : {2.0, 4.0, 7.0}) {
      const Eigen::Vector2d p = w.trail().PointAt(s) + lateral * LeftOfTrail(w, s);
      const Eigen::Vector3d a = w.GroundAlbedoAt(s, lateral - 1.0, p);
      // Between the dormant grass and summer's green, never beyond.
      const double u = (a - dormant).dot(green - dormant) / (green - dormant).squaredNorm();
      EXPECT_GE(u, -1e-9);
      EXPECT_LE(u, 0.6 + 1e-9);
      EXPECT_LT((a - (dormant + u * (green - dormant))).norm(), 1e-9);
      ++points;
      greener += u > 0.1;
    }
  EXPECT_GT(greener, points / 8) << greener << " of " << points;
  EXPECT_LT(greener, points * 2 / 3) << greener << " of " << points;
  // The forest's floor has no patches; another seed has them elsewhere.
  const Eigen::Vector2d in_forest = w.trail().PointAt(100) + 3.0 * LeftOfTrail(w, 100);
  EXPECT_EQ(w.GroundAlbedoAt(100, 2.0, in_forest), w.GroundAlbedoAt(100, 2.0));
  spec.seed = 10;
  const World other = World::Generate(spec);
  int differ = 0;
  for (double s = 5; s < 75; s += 2) {
    const Eigen::Vector2d p = w.trail().PointAt(s) + 4.0 * LeftOfTrail(w, s);
    differ += (w.GroundAlbedoAt(s, 3.0, p) - other.GroundAlbedoAt(s, 3.0, p)).norm() > 1e-3;
  }
  EXPECT_GT(differ, 5);
  const Eigen::Vector3d floor = BorderAlbedo(SectionType::kForest, Season::kSpring);
  EXPECT_GT(floor.x(), floor.y());
  EXPECT_EQ(DefaultMaterial(SectionType::kForest, Season::kSpring), Material::kLeafLitter);
  EXPECT_EQ(DefaultMaterial(SectionType::kField, Season::kSpring), Material::kDirt);
}

TEST(Seasons, AVergeOfYellowGrassBesideTheTreadSharesTheDirtsColour) {
  // A field with a verge 1 m wide on average: right beside the tread the
  // ground is about the tread's colour, beyond the verge the field's green;
  // its width wanders between 0.6 and 1.4 m along the trail, and a field
  // without one is its border everywhere.
  WorldSpec spec;
  spec.seed = 5;
  spec.trail.length_m = 200;
  spec.terrain.margin_m = 10;
  spec.sections = {{SectionType::kField, 200, std::nullopt, std::nullopt}};
  spec.vegetation.field.verge_width_m = 1.0;
  const World w = World::Generate(spec);
  double narrowest = 10, widest = 0;
  for (double s = 10; s < 190; s += 0.5) {
    const Eigen::Vector3d tread = w.TreadAlbedoAt(s), border = w.BorderAlbedoAt(s);
    EXPECT_LT((w.GroundAlbedoAt(s, 0.05) - tread).norm(), 0.3 * (border - tread).norm()) << s;
    EXPECT_EQ(w.GroundAlbedoAt(s, 1.5), border) << s;
    EXPECT_EQ(w.GroundAlbedoAt(s, -0.1), border) << s;  // on the tread: not the ground's to say
    // Where the verge ends: the first 5 cm step at which the ground is the border.
    double d = 0;
    while (d < 2 && w.GroundAlbedoAt(s, d) != border) d += 0.05;
    narrowest = std::min(narrowest, d);
    widest = std::max(widest, d);
  }
  EXPECT_GT(narrowest, 0.55);
  EXPECT_LT(narrowest, 0.8);
  EXPECT_GT(widest, 1.2);
  EXPECT_LT(widest, 1.45);
  spec.vegetation.field.verge_width_m = 0;
  const World plain = World::Generate(spec);
  for (double s = 10; s < 190; s += 7) EXPECT_EQ(plain.GroundAlbedoAt(s, 0.1), plain.BorderAlbedoAt(s));
}

TEST(Seasons, ASummerForestFloorUnderLeafLitterInPatchesOfItsShare) {
  // leaf_litter_fraction: about that share of the ground beside the trail
  // is last autumn's leaves (the spring forest floor's brown), the rest the
  // season's own floor, in patches of a few metres from the world's seed;
  // the other sections and a world without it unchanged.
  const Eigen::Vector3d leaves = BorderAlbedo(SectionType::kForest, Season::kSpring);
  const Eigen::Vector3d herbs = BorderAlbedo(SectionType::kForest, Season::kSummer);
  WorldSpec spec;
  spec.seed = 12;
  spec.trail.length_m = 300;
  spec.terrain.margin_m = 10;
  spec.sections = {{SectionType::kField, 40, std::nullopt, std::nullopt},
                   {SectionType::kForest, 260, std::nullopt, std::nullopt}};
  spec.appearance.section_blend_m = 0;
  const World plain = World::Generate(spec);
  for (double share : {0.3, 0.7}) {
    spec.vegetation.forest.leaf_litter_fraction = share;
    const World w = World::Generate(spec);
    int points = 0, litter = 0;
    for (double s = 45; s < 295; s += 0.9)
      for (double lateral : {1.5, 3.0, 6.0}) {
        const Eigen::Vector2d p = w.trail().PointAt(s) + lateral * LeftOfTrail(w, s);
        const Eigen::Vector3d a = w.GroundAlbedoAt(s, lateral - 0.6, p);
        // Between the herbs and the leaves, never beyond.
        const double u = (a - herbs).dot(leaves - herbs) / (leaves - herbs).squaredNorm();
        EXPECT_GE(u, -1e-9);
        EXPECT_LE(u, 1 + 1e-9);
        EXPECT_LT((a - (herbs + u * (leaves - herbs))).norm(), 1e-9);
        ++points;
        litter += u > 0.5;
      }
    EXPECT_NEAR(static_cast<double>(litter) / points, share, 0.15) << litter << " of " << points;
    // The field keeps its ground.
    for (double s = 3; s < 37; s += 3.3) {
      const Eigen::Vector2d p = w.trail().PointAt(s) + 2.0 * LeftOfTrail(w, s);
      EXPECT_EQ(w.GroundAlbedoAt(s, 1.4, p), plain.GroundAlbedoAt(s, 1.4, p)) << s;
    }
  }
  spec.vegetation.forest.leaf_litter_fraction = 1;
  const World all = World::Generate(spec);
  const Eigen::Vector2d p = all.trail().PointAt(200) + 2.0 * LeftOfTrail(all, 200);
  EXPECT_LT((all.GroundAlbedoAt(200, 1.4, p) - leaves).norm(), 1e-12);
  EXPECT_EQ(plain.GroundAlbedoAt(200, 1.4, p), herbs);
}

TEST(Seasons, TheFloorsLeavesReachOntoTheTreadsEdgesWhereTheFloorIsUnderLeaves) {
  // tread_litter_m: within that depth of the tread's edge its albedo goes
  // toward the leaves, linearly from all of the floor's cover at the edge
  // to none at that depth; deeper in, off the tread, or where the floor is
  // bare beside it, the tread is its own.
  const Eigen::Vector3d leaves = BorderAlbedo(SectionType::kForest, Season::kSpring);
  WorldSpec spec;
  spec.seed = 13;
  spec.trail.length_m = 200;
  spec.terrain.margin_m = 10;
  spec.sections = {{SectionType::kForest, 200, std::nullopt, std::nullopt}};
  spec.vegetation.forest.leaf_litter_fraction = 1;
  spec.vegetation.forest.tread_litter_m = 0.4;
  const World w = World::Generate(spec);
  for (double s = 10; s < 190; s += 13.7) {
    const Eigen::Vector2d p = w.trail().PointAt(s);
    const Eigen::Vector3d own = w.TreadAlbedoAt(s, p);
    EXPECT_LT((w.TreadAlbedoAt(s, -0.1, p) - (own + 0.75 * (leaves - own))).norm(), 1e-12) << s;
    EXPECT_LT((w.TreadAlbedoAt(s, -0.3, p) - (own + 0.25 * (leaves - own))).norm(), 1e-12) << s;
    EXPECT_EQ(w.TreadAlbedoAt(s, -0.5, p), own) << s;
    EXPECT_EQ(w.TreadAlbedoAt(s, 0.2, p), own) << s;
  }
  // Half the floor under leaves: the spill follows its patches.
  spec.vegetation.forest.leaf_litter_fraction = 0.5;
  const World half = World::Generate(spec);
  int clean = 0, covered = 0;
  for (double s = 5; s < 195; s += 0.7) {
    const Eigen::Vector2d p = half.trail().PointAt(s);
    const Eigen::Vector3d own = half.TreadAlbedoAt(s, p), edge = half.TreadAlbedoAt(s, -0.05, p);
    const double litter = half.LeafLitterAt(s, p);
    EXPECT_LT((edge - (own + (1 - 0.05 / 0.4) * litter * (leaves - own))).norm(), 1e-12) << s;
    clean += litter == 0;
    covered += litter == 1;
  }
  EXPECT_GT(clean, 30);
  EXPECT_GT(covered, 30);
  // No leaves on the floor, none on the tread.
  spec.vegetation.forest.leaf_litter_fraction = 0;
  const World bare = World::Generate(spec);
  const Eigen::Vector2d p = bare.trail().PointAt(100);
  EXPECT_EQ(bare.TreadAlbedoAt(100, -0.05, p), bare.TreadAlbedoAt(100, p));
}

TEST(Materials, ASandyTrackIsOchreWithGreyGritInPatches) {
  // Sand: red over blue several times (ochre loam); grey grit (a warm grey
  // of the loam's luminance) in patches covering about the material's
  // share of the tread; other materials have none and their tread is
  // their albedo everywhere.
  const Eigen::Vector3d sand = MaterialAlbedo(Material::kSand);
  EXPECT_GT(sand.x(), 4 * sand.z());
  const double share = TextureOf(Material::kSand).grit;
  EXPECT_GT(share, 0.1);
  WorldSpec spec;
  spec.seed = 4;
  spec.trail.length_m = 200;
  spec.terrain.margin_m = 10;
  spec.sections = {{SectionType::kField, 100, Material::kSand, std::nullopt}, {SectionType::kField, 100, Material::kDirt, std::nullopt}};
  spec.appearance.section_blend_m = 0;
  const World w = World::Generate(spec);
  const double luma = sand.dot(Eigen::Vector3d(0.2126, 0.7152, 0.0722));
  int points = 0, grey = 0;
  for (double s = 3; s < 97; s += 0.13) {
    const Eigen::Vector2d p = w.trail().PointAt(s) + 0.3 * std::sin(7 * s) * LeftOfTrail(w, s);
    const Eigen::Vector3d a = w.TreadAlbedoAt(s, p);
    ++points;
    grey += a.x() < 2 * a.z();
    EXPECT_NEAR(a.dot(Eigen::Vector3d(0.2126, 0.7152, 0.0722)), luma, 0.2 * luma);
  }
  EXPECT_NEAR(static_cast<double>(grey) / points, share, 0.15) << grey << " of " << points;
  for (double s = 105; s < 195; s += 3.1) {
    const Eigen::Vector2d p = w.trail().PointAt(s);
    EXPECT_EQ(w.TreadAlbedoAt(s, p), w.TreadAlbedoAt(s)) << s;
  }
  EXPECT_EQ(TextureOf(Material::kDirt).grit, 0.0);
  EXPECT_EQ(ParseMaterial("sand"), Material::kSand);
}

TEST(Names, RoundTripAndListAllowedValues) {
  for (const char* n : {"field", "mixed", "forest", "campus", "park"})
    EXPECT_EQ(Name(*ParseSectionType(n)), n);
  for (const char* n : {"dirt", "gravel", "asphalt", "leaf_litter", "snow"}) EXPECT_EQ(Name(*ParseMaterial(n)), n);
  EXPECT_FALSE(ParseMaterial("lava").has_value());
  EXPECT_EQ(AllowedNames<Season>(), "summer, winter, spring");
  for (const char* n : {"summer", "winter", "spring"}) EXPECT_EQ(Name(*ParseSeason(n)), n);
}

TEST(Trail, TroughLowersTheTreadByItsDepth) {
  WorldSpec flat;
  flat.trail.length_m = 60;
  flat.terrain.roughness_amplitude_m = 0;
  WorldSpec sunk = flat;
  flat.trail.trough_depth_m = 0;
  sunk.trail.trough_depth_m = 0.05;
  const World a = World::Generate(flat), b = World::Generate(sunk);
  for (double s : {10.0, 30.0, 50.0}) {
    const Eigen::Vector2d c = a.trail().PointAt(s);
    const double h = a.trail().HeadingAt(s);
    const Eigen::Vector2d n(-std::sin(h), std::cos(h));
    EXPECT_NEAR(a.GroundAt(c).z() - b.GroundAt(c).z(), 0.05, 1e-4);             // centre: full depth
    EXPECT_NEAR(a.GroundAt(c + 2.0 * n).z() - b.GroundAt(c + 2.0 * n).z(), 0.0, 1e-6);  // 2 m aside: none
  }
}

TEST(Trail, BorderRoughnessBumpsTheGroundBesideTheTreadNotTheTread) {
  // Zero-mean bumps beside a smooth tread: the tread's heights unchanged,
  // the borders as high on average, but rough.
  WorldSpec smooth;
  smooth.trail.length_m = 120;
  smooth.terrain.roughness_amplitude_m = 0;
  WorldSpec rough = smooth;
  rough.trail.border_roughness_m = 0.05;
  const World a = World::Generate(smooth), b = World::Generate(rough);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (double s = 5; s < 115; s += 0.37) {
    const Eigen::Vector2d c = a.trail().PointAt(s);
    const double h = a.trail().HeadingAt(s);
    const Eigen::Vector2d side(-std::sin(h), std::cos(h));
    const auto [left, right] = a.trail().EdgesAt(s);
    // The centreline: every grid vertex around it on the tread (or, on
    // the narrowest trail, within millimetres of its edge, where the bumps
    // fade to nothing).
    EXPECT_NEAR(a.GroundAt(c).z(), b.GroundAt(c).z(), 1e-4) << s;
    for (double off : {0.4, 0.9, 1.6, 2.5}) {
      for (double sign : {-1.0, 1.0}) {
        const Eigen::Vector2d p = c + sign * ((sign > 0 ? left : right) + off) * side;
        const double d = b.GroundAt(p).z() - a.GroundAt(p).z();
        sum += d;
        sum2 += d * d;
        ++n;
      }
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_LT(std::abs(mean), 0.005);  // as high as before
  EXPECT_GT(sd, 0.01);               // but bumpy
  EXPECT_LT(sd, 0.05);
}

TEST(Trail, RaggedBordersStayWithinTheirAmplitude) {
  WorldSpec spec;
  spec.trail.length_m = 300;
  spec.trail.border_raggedness_m = 0.08;
  const World w = World::Generate(spec);
  double max_dev = 0, sum_dev = 0;
  int n = 0;
  for (double s = 0; s < 300; s += 0.1, ++n) {
    const auto [left, right] = w.trail().EdgesAt(s);
    const double half = 0.5 * w.trail().WidthAt(s);
    max_dev = std::max({max_dev, std::abs(left - half), std::abs(right - half)});
    sum_dev += std::abs(left - half);
  }
  EXPECT_LE(max_dev, 0.08 + 1e-12);
  EXPECT_GT(sum_dev / n, 0.005);  // they are ragged, not straight
}

TEST(World, OneKilometreMatchesItsSpec) {
  WorldSpec spec;
  spec.trail.length_m = 1000;
  spec.terrain.margin_m = 10;
  const World w = World::Generate(spec);
  const Trail& t = w.trail();
  double sum_w = 0, max_k = 0, sum_abs_k = 0;
  const size_t n = t.points().size();
  for (size_t i = 0; i < n; ++i) sum_w += t.widths()[i];
  for (size_t i = 1; i + 1 < n; ++i) {
    const Eigen::Vector2d a = t.points()[i] - t.points()[i - 1], b = t.points()[i + 1] - t.points()[i];
    const double k = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)) / t.spacing();
    const double s = static_cast<double>(i) * t.spacing();
    const SharpTurn* turn = nullptr;
    for (const auto& st : w.sharp_turns())
      if (s > st.s_begin - 1.5 && s < st.s_end + 1.5) turn = &st;
    if (turn) {
      // Inside a sharp turn the curvature is the turn's.
      if (s > turn->s_begin + 1 && s < turn->s_end - 1) {
        EXPECT_NEAR(k, turn->curvature, 1e-6);
      }
      continue;
    }
    max_k = std::max(max_k, std::abs(k));
    sum_abs_k += std::abs(k);
  }
  EXPECT_NEAR(sum_w / static_cast<double>(n), spec.trail.width_mean_m, 0.15);
  EXPECT_LE(max_k, spec.trail.curvature_max_per_m * 1.01);
  EXPECT_GT(sum_abs_k / static_cast<double>(n), 0.2 * spec.trail.curvature_max_per_m);
  // Sharp turns: about sharp_turns_per_km of them, each through its angle.
  EXPECT_GE(w.sharp_turns().size(), 1u);
  EXPECT_LE(w.sharp_turns().size(), 5u);
  for (const auto& st : w.sharp_turns()) {
    EXPECT_NEAR(std::abs(st.curvature), 1.0 / spec.trail.sharp_turn_radius_m, 1e-12);
    EXPECT_NEAR((st.s_end - st.s_begin) * std::abs(st.curvature), spec.trail.sharp_turn_angle_deg * std::numbers::pi / 180,
                1e-9);
  }
}

TEST(WorldSpec, BadSectionsAndTrailKeysNameKeyAndValue) {
  WorldSpec spec;
  spec.sections = {{SectionType::kField, -3, std::nullopt, std::nullopt}};
  try {
    spec.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sections[0].length_m = -3"), std::string::npos) << e.what();
  }
  spec = {};
  spec.trail.border_raggedness_m = 0.4;  // more than a quarter of the narrowest width
  EXPECT_THROW(spec.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace trail::worlds

namespace trail::worlds {
namespace {

WorldSpec PlainSpec() {
  WorldSpec spec;
  spec.trail.length_m = 400;
  spec.terrain.margin_m = 15;
  spec.terrain.crests_per_km = 0;
  spec.terrain.side_slope_max = 0;
  spec.terrain.dropoff_depth_m = 0;
  spec.trail.trough_depth_m = 0;
  return spec;
}

double GradeOver4m(const World& w, double s) {
  const Eigen::Vector2d a = w.trail().PointAt(s), b = w.trail().PointAt(s + 4);
  return (w.GroundAt(b).z() - w.GroundAt(a).z()) / 4.0;
}

TEST(Terrain, AlongTrailGradeIsLimited) {
  WorldSpec spec = PlainSpec();
  spec.terrain.undulation_amplitude_m = 8;  // far too steep unless scaled
  spec.terrain.max_grade = 0.06;
  const World w = World::Generate(spec);
  double steepest = 0;
  for (double s = 0; s + 4 <= w.trail().length(); s += 0.5) steepest = std::max(steepest, std::abs(GradeOver4m(w, s)));
  EXPECT_LE(steepest, 0.06 * 1.05);
  EXPECT_GT(steepest, 0.03);  // scaled to the limit, not flattened
}

TEST(Terrain, CrestsGiveGroundstrikesForALidarHalfAMetreUp) {
  WorldSpec spec = PlainSpec();
  spec.terrain.undulation_amplitude_m = 0;
  spec.terrain.roughness_amplitude_m = 0;
  spec.terrain.crests_per_km = 10;
  spec.terrain.crest_height_m = 0.8;
  const World w = World::Generate(spec);
  // A level beam 0.5 m above the trail, looking 8 m ahead along it, hits the
  // ground somewhere: the incline before a crest.
  int strikes = 0;
  for (double s = 0; s + 8 < w.trail().length(); s += 1.0) {
    const double beam = w.GroundAt(w.trail().PointAt(s)).z() + 0.5;
    for (double d = 1; d <= 8; d += 0.25)
      if (w.GroundAt(w.trail().PointAt(s + d)).z() > beam) {
        ++strikes;
        break;
      }
  }
  EXPECT_GT(strikes, 5);
  // And on flat ground without crests there is none.
  spec.terrain.crests_per_km = 0;
  const World flat = World::Generate(spec);
  EXPECT_NEAR(flat.GroundAt(flat.trail().PointAt(100)).z(), flat.GroundAt(flat.trail().PointAt(300)).z(), 1e-6);
}

TEST(Terrain, SideSlopesAndDropOffsBesideTheTrail) {
  WorldSpec spec = PlainSpec();
  spec.terrain.undulation_amplitude_m = 0;
  spec.terrain.roughness_amplitude_m = 0;
  spec.terrain.side_slope_max = 0.1;
  spec.terrain.dropoff_depth_m = 1.0;
  spec.terrain.dropoff_fraction = 1.0;
  const World w = World::Generate(spec);
  double max_cross = 0, max_drop = 0;
  for (double s = 30; s < 370; s += 2) {
    const Eigen::Vector2d c = w.trail().PointAt(s);
    const double h = w.trail().HeadingAt(s);
    const Eigen::Vector2d left(-std::sin(h), std::cos(h));
    const double zl = w.GroundAt(c + 1.0 * left).z(), zr = w.GroundAt(c - 1.0 * left).z();
    max_cross = std::max(max_cross, std::abs(zl - zr) / 2.0);
    // The ditch: 3.5 m to the right is lower than 1.5 m to the right.
    max_drop = std::max(max_drop, w.GroundAt(c - 1.5 * left).z() - w.GroundAt(c - 3.5 * left).z());
    EXPECT_TRUE(w.trail().IsOnTrail(c));
  }
  EXPECT_GT(max_cross, 0.05);
  EXPECT_LE(max_cross, 0.1 + 1e-6);
  EXPECT_GT(max_drop, 0.8);
}

}  // namespace
}  // namespace trail::worlds
