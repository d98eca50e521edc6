#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <string>

#include "trail/sensors/lidar.hpp"
#include "trail/tracker/lidar_obstacles.hpp"
#include "trail/render/mesh_library.hpp"
#include "trail/sensors/ray_scene.hpp"
#include "trail/physics/robot.hpp"
#include "../helpers.hpp"

namespace trail::sensors {
using namespace trail::specs;
using namespace trail::render;
using namespace trail::physics;

namespace {

namespace fs = std::filesystem;

using testing::VehicleOnTrail;
using testing::WriteBoxObj;

worlds::WorldSpec FlatSpec() { return testing::FlatBareSpec(); }

LidarSpec Exact(LidarSpec s) {
  s.noise_sigma_m = 0;
  s.noise_fraction = 0;
  s.resolution_m = 0;
  s.beam_divergence_mrad = 0;
  return s;
}

// An OBJ upright cylinder of `sides` facets whose flats touch radius r.
void WriteCylinder(const fs::path& path, double r, double h, int sides) {
  std::ofstream f(path);
  const double rv = r / std::cos(std::numbers::pi / sides);  // vertices outside, flats at r
  for (int k = 0; k < sides; ++k) {
    const double a = 2 * std::numbers::pi * (k + 0.5) / sides;
    f << "v " << rv * std::cos(a) << " " << rv * std::sin(a) << " 0\n";
    f << "v " << rv * std::cos(a) << " " << rv * std::sin(a) << " " << h << "\n";
  }
  for (int k = 0; k < sides; ++k) {
    const int a = 2 * k + 1, b = 2 * ((k + 1) % sides) + 1;
    f << "f " << a << " " << b << " " << b + 1 << " " << a + 1 << "\n";
  }
}

// Distance along the ray to an upright cylinder, or infinity.
double RayCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const worlds::Solid& c) {
  const Eigen::Vector2d oc = (o - c.centre).head<2>(), dd = d.head<2>();
  const double r = c.half_extents.x();
  const double a = dd.squaredNorm(), b = 2 * oc.dot(dd), cc = oc.squaredNorm() - r * r;
  const double disc = b * b - 4 * a * cc;
  if (disc < 0 || a == 0) return INFINITY;
  const double t = (-b - std::sqrt(disc)) / (2 * a);
  const double z = o.z() + t * d.z();
  if (t < 0 || std::abs(z - c.centre.z()) > c.half_extents.z()) return INFINITY;
  return t;
}

// Distance along the ray to a yawed box (slabs), or infinity.
double RayBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const worlds::Solid& b) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d lo = R.transpose() * (o - b.centre), ld = R.transpose() * d;
  double t0 = 0, t1 = INFINITY;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(ld[a]) < 1e-12) {
      if (std::abs(lo[a]) > b.half_extents[a]) return INFINITY;
      continue;
    }
    double ta = (-b.half_extents[a] - lo[a]) / ld[a], tb = (b.half_extents[a] - lo[a]) / ld[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return INFINITY;
  }
  return t0;
}

class LidarGeometry : public ::testing::Test {
 protected:
  void SetUp() override {
    // A directory of each test's own: ctest runs these tests in parallel
    // processes, and one rewriting a file another is reading broke its mesh.
    dir_ = fs::path(::testing::TempDir()) /
           ("trailbed_lidar_props_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
    WriteBoxObj(dir_ / "crate.obj", 0.6, 0.4, 1.0);
    WriteCylinder(dir_ / "drum.obj", 0.3, 1.2, 180);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(LidarGeometry, RangesToABoxAndACylinderMatchAnalyticAndBullet) {
  worlds::WorldSpec spec = FlatSpec();
  worlds::PropSpec crate{(dir_ / "crate.obj").string(), 9.0, 1.0, 20.0, 1.0};
  crate.solid_box_m = {0.6, 0.4, 1.0};
  const worlds::PropSpec drum{(dir_ / "drum.obj").string(), 8.0, -1.3, 0.0, 1.0, 0.3, 1.2};
  spec.props = {crate, drum};
  const worlds::World world = worlds::World::Generate(spec);
  ASSERT_EQ(world.solids().size(), 2u);
  const worlds::Solid& box = world.solids()[0];
  const worlds::Solid& cylinder = world.solids()[1];
  ASSERT_EQ(box.shape, worlds::Solid::Shape::kBox);
  ASSERT_EQ(cylinder.shape, worlds::Solid::Shape::kCylinderZ);

  RayScene scene(world);
  const LidarSpec spec_sick = Exact(SickLms291());
  Lidar sick(spec_sick, 1);
  const Eigen::Isometry3d X_WV = testing::VehicleOnTrail(world, 5.0);
  const LaserScan scan = sick.Scan(scene, X_WV, 0.0);
  ASSERT_EQ(static_cast<int>(scan.ranges.size()), 181);
  const Physics physics(world, RobotSpec{}, world.trail().PointAt(1.0), world.trail().HeadingAt(1.0), 200);

  const Eigen::Isometry3d X_WS = X_WV * sick.mount();
  int on_box = 0, on_cylinder = 0, grazing = 0;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    const Eigen::Vector3d o = X_WS.translation(), d = X_WS.linear() * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
    const double tb = RayBox(o, d, box), tc = RayCylinder(o, d, cylinder);
    const double t = std::min(tb, tc);
    if (!std::isfinite(t) || t > spec_sick.max_range_m) {
      EXPECT_EQ(scan.ranges[i], scan.range_max_m) << "beam " << i;  // nothing else on flat, bare ground
      continue;
    }
    EXPECT_NEAR(scan.ranges[i], t, 0.01) << "beam " << i;
    EXPECT_EQ(scan.truth_kind[i], HitKind::kObstacle);
    // Bullet's convex ray cast rounds shapes' edges by its collision
    // margin: compare where the beam meets the surface at no more than
    // 70 degrees from its normal (a grazing hit's range is 3x as sensitive).
    const Eigen::Vector3d hit = o + t * d;
    const Eigen::Vector3d radial = (hit - cylinder.centre).cwiseProduct(Eigen::Vector3d(1, 1, 0)).normalized();
    if (tc < tb && std::abs(radial.dot(d)) < std::cos(70.0 * std::numbers::pi / 180.0)) {
      ++grazing;
    } else {
      const auto bullet = physics.CastRay(o, o + spec_sick.max_range_m * d);
      ASSERT_TRUE(bullet.has_value()) << "beam " << i;
      EXPECT_NEAR(scan.ranges[i], *bullet, 0.01) << "beam " << i;
    }
    (tb < tc ? on_box : on_cylinder) += 1;
  }
  // The box (0.6 m wide at ~4 m) and the drum (0.6 m at ~3.3 m) each span several beams.
  EXPECT_GE(on_box, 5);
  EXPECT_GE(on_cylinder, 6);
  EXPECT_LE(grazing, 2);
}

TEST_F(LidarGeometry, NoiseHasTheConfiguredSpreadAndItsOwnStream) {
  worlds::WorldSpec spec = FlatSpec();
  worlds::PropSpec wall{(dir_ / "crate.obj").string(), 8.0, 0.0, 0.0, 1.0};
  wall.solid_box_m = {0.6, 0.4, 1.0};
  spec.props = {wall};
  const worlds::World world = worlds::World::Generate(spec);
  RayScene scene(world);
  LidarSpec s = SickLms291();
  s.resolution_m = 0;
  s.beam_divergence_mrad = 0;
  Lidar a(s, 7), b(s, 7), c(s, 8);
  const Eigen::Isometry3d X_WV = testing::VehicleOnTrail(world, 5.0);
  double sum = 0, sum2 = 0;
  int n = 0;
  bool differs = false;
  for (int k = 0; k < 200; ++k) {
    const LaserScan sa = a.Scan(scene, X_WV, k), sb = b.Scan(scene, X_WV, k), sc = c.Scan(scene, X_WV, k);
    ASSERT_EQ(sa.ranges, sb.ranges);  // same seed, same scans
    differs = differs || sa.ranges != sc.ranges;
    for (size_t i = 0; i < sa.ranges.size(); ++i) {
      if (sa.truth_kind[i] != HitKind::kObstacle) continue;
      const double e = sa.ranges[i] - sa.truth_range[i];
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  EXPECT_TRUE(differs);
  ASSERT_GT(n, 500);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(sd, s.noise_sigma_m, 0.1 * s.noise_sigma_m);
}

// Flat to x = 5 m, then rising at `grade`.
// Level ground rising at `grade` from x = start_m on.
worlds::World InclineAhead(double grade, double start_m = 5.0) {
  std::vector<Eigen::Vector2d> pts;
  std::vector<double> widths;
  for (int i = 0; i <= 30; ++i) {
    pts.emplace_back(i, 0);
    widths.push_back(1.2);
  }
  worlds::Heightfield hf({-20, -20}, 0.25, 241, 161);
  for (int j = 0; j < hf.ny(); ++j)
    for (int i = 0; i < hf.nx(); ++i)
      hf.at(i, j) = static_cast<float>(grade * std::max(0.0, hf.Vertex(i, j).x() - start_m));
  return worlds::World(worlds::WorldSpec{}, hf, worlds::Trail(pts, widths, 1.0));
}

TEST(Lidar, AHorizontalScanBeforeAnInclineStrikesTheGround) {
  const LidarSpec s = Exact(SickLms291());
  const auto forward_beam = static_cast<size_t>(s.beams() / 2);
  Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
  {
    const worlds::World flat = InclineAhead(0.0);
    RayScene scene(flat);
    Lidar sick(s, 1);
    const LaserScan scan = sick.Scan(scene, X_WV, 0);
    for (size_t i = 0; i < scan.ranges.size(); ++i) EXPECT_EQ(scan.truth_kind[i], HitKind::kNone) << i;
  }
  const double grade = 0.2;
  const worlds::World world = InclineAhead(grade);
  RayScene scene(world);
  Lidar sick(s, 1);
  const LaserScan scan = sick.Scan(scene, X_WV, 0);
  // Straight ahead the beam 0.5 m up meets the slope where it has risen 0.5 m.
  ASSERT_EQ(scan.truth_kind[forward_beam], HitKind::kGround);
  const double x_hit = 5.0 + s.position_m.z() / grade;
  EXPECT_NEAR(scan.ranges[forward_beam], x_hit - s.position_m.x(), 0.01);
  int strikes = 0;
  for (HitKind k : scan.truth_kind) strikes += k == HitKind::kGround;
  EXPECT_GT(strikes, 20);  // an arc of groundstrikes across the incline
}

TEST(Lidar, TheSagittalHokuyoSeesTheGroundProfile) {
  const worlds::World world = InclineAhead(0.0);
  RayScene scene(world);
  const LidarSpec s = Exact(HokuyoUrg04lx());
  Lidar hokuyo(s, 1);
  ASSERT_EQ(s.beams(), 667);
  const LaserScan scan = hokuyo.Scan(scene, Eigen::Isometry3d::Identity(), 0);
  int checked = 0;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    if (a > -0.1) {
      EXPECT_NE(scan.truth_kind[i], HitKind::kGround) << "beam " << i << " at " << a;  // level or upwards
      continue;
    }
    const double expected = s.position_m.z() / std::sin(-a);
    if (expected > s.max_range_m - 0.05) continue;
    // Beams further back than straight down would meet the ground behind.
    EXPECT_NEAR(scan.ranges[i], expected, 0.01) << "beam " << i;
    ++checked;
  }
  EXPECT_GT(checked, 300);
}

TEST(Lidar, GrassAndBushesReturnHits) {
  worlds::WorldSpec spec;
  spec.trail.length_m = 120;
  spec.sections = {{worlds::SectionType::kMixed, 120, std::nullopt, std::nullopt}};
  const worlds::World world = worlds::World::Generate(spec);
  RayScene scene(world);
  Lidar sick(Exact(SickLms291()), 1);
  int vegetation = 0, beams = 0;
  std::map<int, Eigen::AlignedBox3f> bounds;
  std::set<worlds::AssetClass> kinds;
  for (double s = 10; s < 110; s += 5) {
    const LaserScan scan = sick.Scan(scene, testing::VehicleOnTrail(world, s), s);
    const Eigen::Isometry3d X_WS = testing::VehicleOnTrail(world, s) * sick.mount();
    for (size_t i = 0; i < scan.ranges.size(); ++i) {
      ++beams;
      if (scan.truth_kind[i] != HitKind::kVegetation) continue;
      ++vegetation;
      EXPECT_LT(scan.ranges[i], scan.range_max_m);
      // The return lies on the plant's mesh, within its bounds.
      const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
      const Eigen::Vector3d p = X_WS * (scan.truth_range[i] * Eigen::Vector3d(std::cos(a), std::sin(a), 0));
      const int k = scan.truth_instance[i];
      ASSERT_GE(k, 0);
      const worlds::Instance& in = world.instances()[static_cast<size_t>(k)];
      auto it = bounds.find(in.asset);
      if (it == bounds.end())
        it = bounds.emplace(in.asset, LoadMesh(BuiltinMeshDirectory() + "/" + world.asset_names()[in.asset] + ".obj").bounds)
                 .first;
      const Eigen::Vector3f local =
          (Eigen::AngleAxisf(-in.yaw, Eigen::Vector3f::UnitZ()) * (p.cast<float>() - in.position)).cwiseQuotient(in.scale);
      EXPECT_TRUE(it->second.exteriorDistance(local) < 0.01f)
          << world.asset_names()[in.asset] << " return at " << p.transpose() << " outside its mesh's bounds";
      kinds.insert(worlds::BuiltinAssets()[in.asset].asset_class);
    }
  }
  EXPECT_GT(vegetation, beams / 50) << vegetation << " of " << beams;
  EXPECT_TRUE(kinds.count(worlds::AssetClass::kGrass)) << "no grass return";
  EXPECT_TRUE(kinds.count(worlds::AssetClass::kBush)) << "no bush return";
  EXPECT_GT(scene.rebuilds(), 1);  // the window moved along
}

TEST(RayScene, RaysTracedTogetherFindWhatEachFindsAlone) {
  // The lidar traces its beams in packets; each ray's hit must be the one a
  // ray of its own finds (same surface, same range to float rounding), in
  // grass, bushes, trees and over the ground, rays ending early included.
  worlds::WorldSpec spec;
  spec.trail.length_m = 120;
  spec.sections = {{worlds::SectionType::kField, 40, std::nullopt, std::nullopt}, {worlds::SectionType::kMixed, 40, std::nullopt, std::nullopt},
                   {worlds::SectionType::kForest, 40, std::nullopt, std::nullopt}};
  spec.vegetation.field.grass_tufts_per_m2 = 6;
  const worlds::World world = worlds::World::Generate(spec);
  RayScene scene(world);
  common::Rng rng(7);
  long rays = 0, hits = 0, same = 0;
  double worst = 0;
  for (double s = 5; s < 115; s += 2.5) {
    const Eigen::Isometry3d X = testing::VehicleOnTrail(world, s);
    const Eigen::Vector3d o = X * Eigen::Vector3d(0.55, 0, 0.2 + 0.6 * rng.Uniform());
    scene.Prepare(o, 8.5);
    std::vector<Ray> batch;
    for (int i = 0; i < 181; ++i) {
      const double a = (i - 90) * std::numbers::pi / 180 + 0.002 * rng.Normal();
      const double tilt = 0.05 * rng.Normal();
      const Eigen::Vector3d d = (X.linear() * Eigen::Vector3d(std::cos(a), std::sin(a), tilt)).normalized();
      batch.push_back({o, d, 0.0, i % 3 == 0 ? 8.0 : 2.0 + 6.0 * rng.Uniform()});
    }
    std::vector<RayHit> together;
    scene.Cast(batch, together);
    ASSERT_EQ(together.size(), batch.size());
    for (size_t k = 0; k < batch.size(); ++k) {
      const RayHit alone = scene.Cast(batch[k].origin, batch[k].dir, batch[k].t_min, batch[k].t_max);
      ++rays;
      hits += alone.kind != HitKind::kNone;
      if (alone.kind == together[k].kind && alone.instance == together[k].instance) ++same;
      if (alone.kind != HitKind::kNone && together[k].kind != HitKind::kNone)
        worst = std::max(worst, static_cast<double>(std::abs(alone.range - together[k].range)));
    }
  }
  EXPECT_GT(hits, rays / 4);
  EXPECT_GE(same, rays - rays / 1000) << same << " of " << rays;
  EXPECT_LT(worst, 1e-4);
  RecordProperty("same", std::to_string(same) + " of " + std::to_string(rays) + ", worst " + std::to_string(worst));
}

tracker::PlanarScan Planar(const LaserScan& s) {
  return {s.angle_min_rad, s.angle_increment_rad, s.range_min_m, s.range_max_m, s.ranges};
}

TEST_F(LidarGeometry, TheGroundstrikeFilterRemovesAnInclineAndKeepsAnObstacleAtTheSameRange) {
  // Rasmussen et al. 2009 III on the bed's own SICK and Hokuyo (their noise on). An
  // incline rising 0.25 from 1 m ahead meets the SICK's plane (0.5 m up) at
  // x ~3 m: the Hokuyo's profile, fitted by RANSAC, predicts it, and the
  // SICK's hits there go as ground.
  const double grade = 0.25;
  const worlds::World incline = InclineAhead(grade, 1.0);
  Lidar sick(SickLms291(), 3), hokuyo(HokuyoUrg04lx(), 4);
  const tracker::GroundstrikeOptions options;
  {
    RayScene scene(incline);
    const LaserScan s = sick.Scan(scene, Eigen::Isometry3d::Identity(), 0);
    const LaserScan h = hokuyo.Scan(scene, Eigen::Isometry3d::Identity(), 0);
    int ground_hits = 0;
    for (size_t i = 0; i < s.ranges.size(); ++i) ground_hits += s.truth_kind[i] == HitKind::kGround;
    ASSERT_GT(ground_hits, 20);  // the SICK does strike the incline
    const auto line = tracker::FitGroundProfile(Planar(h), hokuyo.mount(), options);
    ASSERT_TRUE(line.has_value());
    EXPECT_NEAR(line->slope, grade, 0.03);
    const auto strike = tracker::GroundstrikeDistance(*line, sick.mount().translation().z(), options.min_slope);
    ASSERT_TRUE(strike.has_value());
    EXPECT_NEAR(*strike, 3.0, 0.2);
    EXPECT_TRUE(tracker::SickObstacles(Planar(s), sick.mount(), strike, options.margin_m).empty());
    // Unfiltered, every one of those hits would be an obstacle.
    EXPECT_GE(tracker::SickObstacles(Planar(s), sick.mount(), std::nullopt, 0).size(), static_cast<size_t>(ground_hits));
  }
  // Flat ground, a crate on the trail 3 m ahead (where the incline was
  // struck): the profile is level, there is no groundstrike, its hits stay.
  worlds::WorldSpec spec = FlatSpec();
  worlds::PropSpec crate{(dir_ / "crate.obj").string(), 5.0 + 3.0 + 0.2, 0.0, 0.0, 1.0};
  crate.solid_box_m = {0.6, 0.4, 1.0};
  spec.props = {crate};
  const worlds::World flat = worlds::World::Generate(spec);
  RayScene scene(flat);
  const Eigen::Isometry3d X_WV = testing::VehicleOnTrail(flat, 5.0);
  const LaserScan s = sick.Scan(scene, X_WV, 0);
  const LaserScan h = hokuyo.Scan(scene, X_WV, 0);
  const auto line = tracker::FitGroundProfile(Planar(h), hokuyo.mount(), options);
  ASSERT_TRUE(line.has_value());
  EXPECT_NEAR(line->slope, 0.0, 0.02);
  const auto strike = tracker::GroundstrikeDistance(*line, sick.mount().translation().z(), options.min_slope);
  EXPECT_FALSE(strike.has_value());
  const auto obstacles = tracker::SickObstacles(Planar(s), sick.mount(), strike, options.margin_m);
  int on_crate = 0;
  for (const Eigen::Vector2d& o : obstacles) on_crate += std::abs(o.x() - 2.9) < 0.15 && std::abs(o.y()) < 0.35;
  EXPECT_GE(on_crate, 5);
}

TEST(Lidar, BadSpecsNameTheField) {
  LidarSpec s = SickLms291();
  s.max_range_m = 0;
  try {
    s.Validate();
    FAIL() << "accepted max_range_m = 0";
  } catch (const common::ValidationError& e) {
    EXPECT_EQ(e.key(), "max_range_m") << e.what();
  }
  s = SickLms291();
  s.step_deg = 0;
  EXPECT_THROW(s.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace trail::sensors
