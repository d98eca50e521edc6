#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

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
    EXPECT_NE(std::string(e.what()).find("world.trail.width_mean_m"), std::string::npos);
  }
}

}  // namespace
}  // namespace trail::worlds
