#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "trail/physics/proprioception.hpp"
#include "trail/physics/robot.hpp"
#include "../helpers.hpp"

namespace trail::physics {
using namespace trail::specs;

namespace {

worlds::World FlatWorld() {
  std::vector<Eigen::Vector2d> pts;
  std::vector<double> widths;
  for (int i = 0; i <= 40; ++i) {
    pts.emplace_back(i, 0);
    widths.push_back(1.2);
  }
  worlds::Heightfield hf({-20, -20}, 0.25, 321, 161);  // flat, z = 0
  return worlds::World(worlds::WorldSpec{}, hf, worlds::Trail(pts, widths, 1.0));
}

TEST(Physics, StraightDriveHoldsTheCommandedSpeed) {
  const worlds::World world = FlatWorld();
  Physics physics(world, RobotSpec{}, {0, 0}, 0.0, 200);
  physics.SetCommand(0.75, 0.0);
  for (int i = 0; i < 200 * 4; ++i) physics.Step();  // accelerate and settle
  const Eigen::Vector3d p0 = physics.VehiclePose().translation();
  double min_v = 1e9, max_v = 0;
  for (int i = 0; i < 200 * 6; ++i) {
    physics.Step();
    const double v = physics.Velocity().head<2>().norm();
    min_v = std::min(min_v, v);
    max_v = std::max(max_v, v);
  }
  const Eigen::Vector3d p1 = physics.VehiclePose().translation();
  EXPECT_NEAR((p1 - p0).norm() / 6.0, 0.75, 0.05);
  EXPECT_GT(min_v, 0.70);
  EXPECT_LT(max_v, 0.80);
  EXPECT_NEAR(p1.y(), 0.0, 0.1);      // straight
  EXPECT_NEAR(p1.z(), 0.0, 0.03);     // vehicle origin on the ground
}

TEST(Physics, OppositeWheelSpeedsTurnInPlace) {
  const worlds::World world = FlatWorld();
  Physics physics(world, RobotSpec{}, {0, 0}, 0.0, 200);
  physics.SetWheelSpeeds(-0.5, 0.5);  // counter-clockwise
  double yaw = 0, last = 0;
  for (int i = 0; i < 200 * 5; ++i) {
    physics.Step();
    const Eigen::Vector3d x = physics.VehiclePose().linear().col(0);
    const double a = std::atan2(x.y(), x.x());
    yaw += std::remainder(a - last, 2 * M_PI);
    last = a;
  }
  EXPECT_GT(yaw, 1.0);  // turned left by more than a radian
  EXPECT_LT(physics.VehiclePose().translation().head<2>().norm(), 0.3);  // on the spot
}

TEST(Physics, AccelerationIsLimited) {
  const worlds::World world = FlatWorld();
  Physics physics(world, RobotSpec{}, {0, 0}, 0.0, 200);
  physics.SetCommand(4.0, 0.0);
  for (int i = 0; i < 100; ++i) physics.Step();  // 0.5 s at <= 2 m/s^2
  EXPECT_LT(physics.Velocity().norm(), 1.1);
  EXPECT_GT(physics.Velocity().norm(), 0.5);
}

TEST(Physics, SameInputsSameTrajectory) {
  const worlds::World world = FlatWorld();
  Physics a(world, RobotSpec{}, {0, 0}, 0.1, 200), b(world, RobotSpec{}, {0, 0}, 0.1, 200);
  for (int i = 0; i < 600; ++i) {
    const double w = 0.3 * std::sin(i * 0.01);
    a.SetCommand(0.8, w);
    b.SetCommand(0.8, w);
    a.Step();
    b.Step();
  }
  EXPECT_EQ(a.VehiclePose().matrix(), b.VehiclePose().matrix());
}

}  // namespace
}  // namespace trail::physics

namespace trail::physics {
using namespace trail::specs;
namespace {

TEST(Physics, DrivingIntoALogAcrossTheTrailIsACollision) {
  // Flat ground, a straight trail, a 0.36 m log lying across it 6 m ahead:
  // higher than the chassis' ground clearance, so the body hits it.
  worlds::WorldSpec spec = testing::FlatBareSpec();
  spec.obstacles = {{worlds::ObstacleType::kLog, 8.0, 0.0, 90, -1, 1.6}};
  const worlds::World world = worlds::World::Generate(spec);
  Physics physics(world, RobotSpec{}, world.trail().PointAt(2.0), world.trail().HeadingAt(2.0), 200);
  physics.SetCommand(0.75, 0.0);
  std::optional<int> hit;
  double x_at_hit = 0;
  for (int i = 0; i < 200 * 15 && !hit; ++i) {
    physics.Step();
    hit = physics.ChassisContact();
    x_at_hit = physics.VehiclePose().translation().x();
  }
  ASSERT_TRUE(hit.has_value()) << "drove through the log";
  EXPECT_EQ(*hit, world.obstacles()[0].solid);
  // Stopped by it: the front wheels (0.27 m radius, ahead of the centre) or
  // the chassis front at the log (0.29 m radius) 8 m along.
  const double centre = x_at_hit - world.trail().PointAt(0).x();
  EXPECT_GT(centre, 8.0 - 0.29 - 1.0);
  EXPECT_LT(centre, 8.0 - 0.29 - 0.3);
  // The same drive without the log goes on.
  spec.obstacles.clear();
  const worlds::World open = worlds::World::Generate(spec);
  Physics free_run(open, RobotSpec{}, open.trail().PointAt(2.0), open.trail().HeadingAt(2.0), 200);
  free_run.SetCommand(0.75, 0.0);
  for (int i = 0; i < 200 * 15; ++i) {
    free_run.Step();
    ASSERT_FALSE(free_run.ChassisContact().has_value());
  }
  EXPECT_GT(free_run.VehiclePose().translation().x() - open.trail().PointAt(0).x(), 10.0);
}

TEST(Physics, TheRobotCrossesTheBridgeOnItsDeck) {
  worlds::WorldSpec spec;
  spec.trail.length_m = 120;
  spec.sections = {{worlds::SectionType::kPark, 120, std::nullopt, std::nullopt}};
  spec.bridge.length_m = 30;
  spec.bridge.s_m = 20;
  spec.vegetation.enabled = false;
  spec.obstacle_scatter.per_km = 0;
  const worlds::World world = worlds::World::Generate(spec);
  ASSERT_TRUE(world.bridge().has_value());
  const double s0 = 24;
  Physics physics(world, RobotSpec{}, world.trail().PointAt(s0), world.trail().HeadingAt(s0), 200);
  physics.SetCommand(0.75, 0.0);
  for (int i = 0; i < 200 * 12; ++i) {
    physics.Step();
    ASSERT_FALSE(physics.ChassisContact().has_value());
  }
  // 9 m along the deck, on it (not down in the gully).
  const Eigen::Vector3d p = physics.VehiclePose().translation();
  const worlds::TrailPoint tp = world.trail().Nearest(p.head<2>());
  ASSERT_GT(tp.s, s0 + 5);
  ASSERT_LT(tp.s, world.bridge()->s_end);
  EXPECT_NEAR(p.z(), world.bridge()->DeckHeightAt(tp.s), 0.06);
  EXPECT_LT(world.terrain().HeightAt(p.x(), p.y()), p.z() - 1.0);
}

}  // namespace
}  // namespace trail::physics

namespace trail::physics {
using namespace trail::specs;
namespace {

// Test ground 80 m x 40 m (0.25 m cells) of height(x, y), a straight 40 m
// trail along +x from the origin, `width_m` wide, its tread of `material`.
template <class Height>
worlds::World TestGround(Height height, worlds::Material material, double width_m) {
  std::vector<Eigen::Vector2d> pts;
  std::vector<double> widths;
  for (int i = 0; i <= 40; ++i) {
    pts.emplace_back(i, 0);
    widths.push_back(width_m);
  }
  worlds::Heightfield hf({-20, -20}, 0.25, 321, 161);
  for (int j = 0; j < hf.ny(); ++j)
    for (int i = 0; i < hf.nx(); ++i) {
      const Eigen::Vector3d v = hf.Vertex(i, j);
      hf.at(i, j) = static_cast<float>(height(v.x(), v.y()));
    }
  return worlds::World(worlds::WorldSpec{}, hf, worlds::Trail(pts, widths, 1.0),
                       {{0.0, 40.0, worlds::SectionType::kField, material}});
}

// A plane rising along +x at `grade` (rise over run), the trail straight up
// it, its tread of `material`.
worlds::World Incline(double grade, worlds::Material material) {
  return TestGround([grade](double x, double) { return grade * x; }, material, 2.0);
}

double ClimbFor6s(const worlds::World& world) {
  Physics physics(world, RobotSpec{}, {2, 0}, 0.0, 200);
  physics.SetCommand(1.0, 0.0);
  for (int i = 0; i < 200 * 6; ++i) physics.Step();
  return physics.VehiclePose().translation().x() - 2.0;
}

TEST(Physics, WheelsReadTheSurfaceUnderThem) {
  const worlds::World world = Incline(0.0, worlds::Material::kAsphalt);
  Physics physics(world, RobotSpec{}, {5, 0}, 0.0, 200);
  for (const auto s : physics.WheelSurfaces()) EXPECT_EQ(s, worlds::Surface::kAsphalt);
  Physics beside(world, RobotSpec{}, {5, 4}, 0.0, 200);  // 4 m off the 2 m-wide trail
  for (const auto s : beside.WheelSurfaces()) EXPECT_EQ(s, worlds::Surface::kGrass);
}

TEST(Physics, TractionDependsOnTheSurface) {
  // 6 s at 1 m/s up a grade. At 12 % (6.8 degrees) asphalt (0.9) and snow
  // (0.25) both grip; at 20 % (11.3 degrees) snow leaves the robot
  // g (0.25 cos - sin) = 0.48 m/s^2 of its 2 m/s^2 ramp: 1 m/s after 2.1 s
  // instead of 0.5 s, ~0.8 m behind.
  const double asphalt_12 = ClimbFor6s(Incline(0.12, worlds::Material::kAsphalt));
  const double snow_12 = ClimbFor6s(Incline(0.12, worlds::Material::kSnow));
  EXPECT_GT(asphalt_12, 5.0);  // ~5.75 m: the 2 m/s^2 ramp, then 1 m/s
  EXPECT_NEAR(snow_12, asphalt_12, 0.5);
  const double asphalt_20 = ClimbFor6s(Incline(0.20, worlds::Material::kAsphalt));
  const double snow_20 = ClimbFor6s(Incline(0.20, worlds::Material::kSnow));
  EXPECT_GT(asphalt_20, 5.0);
  EXPECT_LT(snow_20, asphalt_20 - 0.5);
  EXPECT_GT(snow_20, asphalt_20 - 1.2);
  // It climbs a 15-degree dirt slope; on a 30-degree slope of leaf litter
  // (0.45 < tan 30) it cannot climb and slides.
  EXPECT_GT(ClimbFor6s(Incline(std::tan(15.0 * std::numbers::pi / 180), worlds::Material::kDirt)), 4.5);
  EXPECT_LT(ClimbFor6s(Incline(std::tan(30.0 * std::numbers::pi / 180), worlds::Material::kLeafLitter)), 0.0);
}

// `world` with a mud patch about (x, y) on its straight trail along +x.
worlds::World WithMud(worlds::World world, double x, double y, double radius_along_m, double radius_across_m) {
  worlds::TreadPatch mud;
  mud.kind = worlds::TreadPatch::Kind::kMud;
  mud.s = x;
  mud.centre = {x, y};
  mud.radius_along_m = radius_along_m;
  mud.radius_across_m = radius_across_m;
  world.AddTreadPatch(mud);
  return world;
}

// A mud patch across the whole tread from x ~3.5 m to ~8.5 m.
worlds::World WithMudAcross(worlds::World world) { return WithMud(std::move(world), 6.0, 0.0, 2.5, 1.5); }

// How far the robot gets in 6 s at 1 m/s on flat `material` with motors of
// `torque_nm` per wheel, stepped at `rate_hz`.
double DriveWithTorque(worlds::Material material, double torque_nm, double rate_hz) {
  RobotSpec spec;
  spec.max_wheel_torque_nm = torque_nm;
  const worlds::World world = Incline(0.0, material);
  Physics physics(world, spec, {2, 0}, 0.0, rate_hz);
  physics.SetCommand(1.0, 0.0);
  for (int i = 0; i < static_cast<int>(6 * rate_hz); ++i) physics.Step();
  return physics.VehiclePose().translation().x() - 2.0;
}

TEST(Physics, RollingResistanceIsATorqueTheMotorsMustOvercomeAtAnyStepRate) {
  // Rolling resistance c_rr N against each wheel's roll, N its share of the
  // weight: a motor weaker than c_rr r N cannot start the robot, one a
  // little stronger can, whatever the physics rate (with Bullet's own
  // rolling friction ~0.7 of it started it at 200 Hz, 1.1-1.4 was needed
  // at 800 Hz). The rear wheels carry ~5 % more than a quarter, so "a
  // little" is 1.4 times.
  const RobotSpec robot;
  const double quarter_weight = 9.81 * (robot.chassis_mass_kg + robot.payload_mass_kg + 4 * robot.wheel_mass_kg) / 4;
  const std::pair<worlds::Material, worlds::Surface> treads[] = {
      {worlds::Material::kAsphalt, worlds::Surface::kAsphalt},
      {worlds::Material::kDirt, worlds::Surface::kDirt},
      {worlds::Material::kLeafLitter, worlds::Surface::kLeafLitter}};
  for (const auto& [m, surface] : treads) {
    const double c_rr = worlds::FrictionOf(surface).rolling;
    const double needed = c_rr * robot.wheel_radius_m * quarter_weight;
    for (double rate : {100.0, 200.0, 800.0}) {
      const std::string what = std::string(worlds::Name(m)) + " at " + std::to_string(rate) + " Hz";
      // (Stalled: the solver lets it creep a few centimetres at 100 Hz.)
      EXPECT_LT(DriveWithTorque(m, 0.85 * needed, rate), 0.05) << what;
      EXPECT_GT(DriveWithTorque(m, 1.4 * needed, rate), 0.3) << what;
    }
  }
  // And the resistance costs speed where torque runs short: with 2 N m
  // per wheel, ahead on asphalt, stopped on dirt.
  EXPECT_GT(DriveWithTorque(worlds::Material::kAsphalt, 2.0, 200), 0.5);
  EXPECT_LT(DriveWithTorque(worlds::Material::kDirt, 2.0, 200), 0.03);
}

TEST(Physics, TheRobotSpinsItsWheelsInMudOnASlopeItClimbsOnDirt) {
  // 8 s at 1 m/s up 20 degrees of dirt (0.65 > tan 20 = 0.36) with a mud
  // patch (0.3 < tan 20) across the tread from x ~3.5 m: on dirt alone it
  // climbs ~6.9 m; with the mud it climbs on while its rear wheels grip and
  // stalls once all four are in, its wheels spinning (and slewing: it
  // slides back down and sideways, here off the tread onto grass).
  const double grade = std::tan(20.0 * std::numbers::pi / 180);
  struct Climb {
    double highest{0}, last{0}, wheel_travel{0};
    bool saw_mud{false};
  };
  auto climb = [](const worlds::World& world) {
    Physics physics(world, RobotSpec{}, {2, 0}, 0.0, 200);
    physics.SetCommand(1.0, 0.0);
    Climb c;
    std::array<double, 4> before = physics.WheelAngles();
    for (int i = 0; i < 200 * 8; ++i) {
      physics.Step();
      // Encoder angles wrap at +-pi: add up the steps' turns.
      const std::array<double, 4> now = physics.WheelAngles();
      for (int w = 0; w < 4; ++w)
        c.wheel_travel += 0.25 * RobotSpec{}.wheel_radius_m * std::remainder(now[w] - before[w], 2 * std::numbers::pi);
      before = now;
      c.last = physics.VehiclePose().translation().x() - 2.0;
      c.highest = std::max(c.highest, c.last);
      for (const worlds::Surface s : physics.WheelSurfaces()) c.saw_mud |= s == worlds::Surface::kMud;
    }
    return c;
  };
  const Climb dirt = climb(Incline(grade, worlds::Material::kDirt));
  const Climb mud = climb(WithMudAcross(Incline(grade, worlds::Material::kDirt)));
  EXPECT_GT(dirt.last, 6.5);
  EXPECT_FALSE(dirt.saw_mud);
  EXPECT_LT(dirt.wheel_travel, 1.15 * dirt.last);  // rolling, slipping ~10 % on the steep dirt
  EXPECT_TRUE(mud.saw_mud);
  EXPECT_GT(mud.highest, 1.5);  // into the patch (it begins 1.5 m ahead) ...
  EXPECT_LT(mud.highest, 3.5);  // ... and stuck in its first metres
  EXPECT_LT(mud.last, mud.highest);  // sliding back
  EXPECT_GT(mud.wheel_travel, mud.highest + 3.0);  // the wheels turned on
  // On the flat the same patch only slows the start a little: 0.3 g is more
  // than the 2 m/s^2 ramp needs.
  const double flat_dirt = ClimbFor6s(Incline(0.0, worlds::Material::kDirt));
  const double flat_mud = ClimbFor6s(WithMudAcross(Incline(0.0, worlds::Material::kDirt)));
  EXPECT_NEAR(flat_mud, flat_dirt, 0.3);
}

}  // namespace
}  // namespace trail::physics


namespace trail::physics {
using namespace trail::specs;
namespace {

// Drives (v, omega) for `seconds` on flat dirt; returns the odometry's
// position error (m) per metre driven.
double OdometryErrorPerMetre(double v, double omega, double seconds) {
  const worlds::World world = Incline(0.0, worlds::Material::kDirt);
  Physics physics(world, RobotSpec{}, {0, 0}, 0.0, 200);
  Odometry odometry(RobotSpec{}, ProprioceptionSpec{}, Pose2{0, 0, 0});
  physics.SetCommand(v, omega);
  for (int i = 0; i < static_cast<int>(200 * seconds); ++i) {
    physics.Step();
    odometry.Update(physics.WheelAngles());
  }
  const Eigen::Vector2d truth = physics.VehiclePose().translation().head<2>();
  return (truth - Eigen::Vector2d(odometry.pose().x, odometry.pose().y)).norm() / std::max(odometry.distance_m(), 1e-9);
}

TEST(Proprioception, OdometryDriftsMoreWhenTheRobotTurns) {
  const double straight = OdometryErrorPerMetre(0.75, 0.0, 10);
  const double turning = OdometryErrorPerMetre(0.6, 0.35, 10);
  EXPECT_LT(straight, 0.03);          // a few cm per metre straight ahead
  EXPECT_GT(turning, 2.0 * straight);  // skid steering slips in turns
}

TEST(Proprioception, GyroHasABiasAndNoiseFromItsOwnStream) {
  ProprioceptionSpec spec;
  Gyro a(spec, 7), b(spec, 7), c(spec, 8);
  EXPECT_EQ(a.bias_radps(), b.bias_radps());
  EXPECT_NE(a.bias_radps(), c.bias_radps());
  EXPECT_LE(std::abs(a.bias_radps()), spec.gyro_bias_max_radps);
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double r = a.Read(0.1);
    EXPECT_EQ(r, b.Read(0.1));
    sum += r;
    sum2 += r * r;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.1 + a.bias_radps(), 5 * spec.gyro_noise_radps / std::sqrt(n) + 1e-6);
  EXPECT_NEAR(sd, spec.gyro_noise_radps, 0.05 * spec.gyro_noise_radps);
  spec.encoder_counts_per_rev = 2;
  EXPECT_THROW(spec.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace trail::physics

namespace trail::physics {
using namespace trail::specs;
namespace {

// Effective track (m) on a surface: wheel speeds v -+ dv for 8 s, then
// (v_right - v_left) / achieved yaw rate over the last 4 s.
double EffectiveTrack(worlds::Material material, bool on_grass, bool in_mud = false) {
  // A tread 8 m wide: the robot's circles (~1.2 m radius) stay on it, or
  // on the grass when it starts 8 m to the side, or in a mud patch 2.5 m
  // about their centre.
  worlds::World world = TestGround([](double, double) { return 0.0; }, material, 8.0);
  if (in_mud) world = WithMud(std::move(world), 10.0, 1.2, 2.5, 2.5);
  Physics physics(world, RobotSpec{}, {10, on_grass ? 8.0 : 0.0}, 0.0, 200);
  const double v = 0.5, dv = 0.25;
  physics.SetWheelSpeeds(v - dv, v + dv);
  for (int i = 0; i < 200 * 4; ++i) physics.Step();
  const double yaw0 = std::atan2(physics.VehiclePose().linear()(1, 0), physics.VehiclePose().linear()(0, 0));
  double turned = 0, last = yaw0;
  for (int i = 0; i < 200 * 4; ++i) {
    physics.Step();
    const double yaw = std::atan2(physics.VehiclePose().linear()(1, 0), physics.VehiclePose().linear()(0, 0));
    turned += std::remainder(yaw - last, 2 * std::numbers::pi);
    last = yaw;
  }
  return 2 * dv / (turned / 4.0);
}

TEST(Physics, SkidSteeringTurnsWiderThanItsTrack) {
  // The instantaneous-centre-of-rotation literature (Mandow et al. 2007;
  // Kozlowski & Pazderski 2004) fits effective-track factors of about
  // 1.5-2 for skid-steer robots; so must the simulated RMP 400, on every
  // surface.
  const double track = RobotSpec{}.track_m;
  std::map<std::string, double> factor;
  for (auto m : {worlds::Material::kAsphalt, worlds::Material::kDirt, worlds::Material::kGravel,
                 worlds::Material::kLeafLitter, worlds::Material::kSnow}) {
    const std::string name(worlds::Name(m));
    factor[name] = EffectiveTrack(m, false) / track;
    EXPECT_GT(factor[name], 1.5) << name;
    EXPECT_LT(factor[name], 2.1) << name;
  }
  factor["grass"] = EffectiveTrack(worlds::Material::kDirt, true) / track;
  factor["mud"] = EffectiveTrack(worlds::Material::kDirt, false, true) / track;
  for (const char* soft : {"grass", "mud"}) {
    EXPECT_GT(factor[soft], 1.5) << soft;
    EXPECT_LT(factor[soft], 2.1) << soft;
  }
  // Soft ground resists a skidding wheel more sideways (worlds::FrictionOf's
  // lateral ratio): more slip in turns on grass, mud and leaf litter than on
  // dirt, on dirt than on asphalt. So a commanded turn (through
  // skid_track_factor 1.6) comes out wider on grass: 1.6 / factor of the
  // commanded rate.
  EXPECT_GT(factor["grass"], factor["dirt"] + 0.08);
  EXPECT_GT(factor["mud"], factor["dirt"] + 0.08);
  EXPECT_GT(factor["leaf_litter"], factor["dirt"] + 0.05);
  EXPECT_GT(factor["dirt"], factor["asphalt"] + 0.05);
}

}  // namespace
}  // namespace trail::physics

namespace trail::physics {
using namespace trail::specs;
namespace {

// A trail along x whose ground tilts across it ever more steeply: flat at
// x = 0, a side slope of `max_deg` from x = 10 m on (height tan(slope) y);
// all of it the material (no grass beside the tread to trip on).
worlds::World SideSlope(double max_deg, worlds::Material material) {
  const double g = std::tan(max_deg * std::numbers::pi / 180);
  return TestGround([g](double x, double y) { return g * std::clamp(x / 10.0, 0.0, 1.0) * y; }, material, 30.0);
}

struct SideSlopeRun {
  double min_up_z{1};  // the chassis' up axis, lowest z reached
  Eigen::Vector3d end;
};

SideSlopeRun DriveAcross(const worlds::World& world, const RobotSpec& spec, double seconds) {
  Physics physics(world, spec, {2, 0}, 0.0, 200);
  physics.SetCommand(1.0, 0.0);
  SideSlopeRun run;
  for (int i = 0; i < static_cast<int>(200 * seconds); ++i) {
    physics.Step();
    run.min_up_z = std::min(run.min_up_z, physics.VehiclePose().linear()(2, 2));
  }
  run.end = physics.VehiclePose().translation();
  return run;
}

// How far (m) the robot, commanded to stand, drifts in 10 s on dirt facing
// up an incline of `deg` degrees (or across it, the slope to its right),
// after 3 s to settle from its start.
double ParkedDrift(double deg, bool across) {
  const double g = std::tan(deg * std::numbers::pi / 180);
  const worlds::World world =
      across ? TestGround([g](double, double y) { return g * y; }, worlds::Material::kDirt, 30.0)
             : TestGround([g](double x, double) { return g * x; }, worlds::Material::kDirt, 30.0);
  Physics physics(world, RobotSpec{}, {10, 0}, 0.0, 200);
  physics.SetCommand(0.0, 0.0);
  for (int i = 0; i < 200 * 3; ++i) physics.Step();
  const Eigen::Vector3d settled = physics.VehiclePose().translation();
  for (int i = 0; i < 200 * 10; ++i) physics.Step();
  return (physics.VehiclePose().translation() - settled).norm();
}

TEST(Physics, ParkedOnASlopeItStaysPut) {
  // A skid-steer commanded to stand holds on any slope its tyres grip (dirt,
  // 0.65: up to 33 degrees): its motors hold the wheels, the tyres the
  // ground. Bullet vehicles are known to creep here (unconverged motor and
  // friction rows leave a little slip every step); this robot crept 0.26 m
  // in 10 s down a 10-degree incline and 0.16 m across one.
  for (const bool across : {false, true}) {
    EXPECT_LT(ParkedDrift(10, across), 0.035) << (across ? "across" : "up") << " a 10-degree slope";
    EXPECT_LT(ParkedDrift(20, across), 0.08) << (across ? "across" : "up") << " a 20-degree slope";
  }
}

TEST(Physics, TipsOverOnAnExcessiveSideSlopeAndSlidesWhereGripIsLow) {
  // The RMP 400 with its default payload has its centre of mass 6 cm above
  // the axles (0.32 m up) over a 0.62 m track: it tips at atan(0.31 / 0.32)
  // ~ 44 degrees of side slope, if the tyres hold it.
  // Tilts are against the vertical: standing on a slope of a degrees tilts
  // the chassis by a; tipping over adds to it.
  auto deg = [](double up_z) { return std::acos(std::clamp(up_z, -1.0, 1.0)) * 180 / std::numbers::pi; };
  // 25 degrees on asphalt: it drives on upright.
  const SideSlopeRun mild = DriveAcross(SideSlope(25, worlds::Material::kAsphalt), RobotSpec{}, 12);
  EXPECT_LT(deg(mild.min_up_z), 30);
  EXPECT_GT(mild.end.x(), 10.0);
  // 60 degrees with tyres that grip (1.8 on asphalt > tan 60): over it goes,
  // onto its side and beyond (the bed's tip_over_deg, 45, stops a run).
  RobotSpec grippy;
  grippy.wheel_friction = 2.0;
  const SideSlopeRun steep = DriveAcross(SideSlope(60, worlds::Material::kAsphalt), grippy, 12);
  EXPECT_GT(deg(steep.min_up_z), 60 + 45);
  // 40 degrees of snow (0.25 < tan 40): it slides down the slope instead,
  // tilted no more than the slope (6 s: before it leaves the 40 m field).
  const SideSlopeRun snow = DriveAcross(SideSlope(40, worlds::Material::kSnow), RobotSpec{}, 6);
  EXPECT_LT(deg(snow.min_up_z), 40 + 15);
  EXPECT_LT(snow.end.y(), -2.0) << "downhill is -y";
}

TEST(Physics, ThePayloadsHeightSetsTheSlopeItTipsOn) {
  // Statically a robot tips when its centre of mass passes over the
  // downhill wheels: at atan(track / 2 / height of the centre of mass).
  // Without payload the centre of mass is at axle height (48 degrees); 100
  // kg carried 0.9 m above the axles raises it by 0.45 m to 0.71 m (24
  // degrees). On a 35-degree slope (tyres that grip) the first drives on,
  // the second goes over.
  auto deg = [](double up_z) { return std::acos(std::clamp(up_z, -1.0, 1.0)) * 180 / std::numbers::pi; };
  RobotSpec light;
  light.wheel_friction = 2.0;
  light.payload_mass_kg = 0;
  RobotSpec heavy = light;
  heavy.payload_mass_kg = 100;
  heavy.payload_height_m = 0.9;
  const worlds::World slope = SideSlope(35, worlds::Material::kAsphalt);
  EXPECT_LT(deg(DriveAcross(slope, light, 12).min_up_z), 35 + 10);
  EXPECT_GT(deg(DriveAcross(slope, heavy, 12).min_up_z), 35 + 45);
  // And it starts upright on a slope whichever way it faces (its start
  // tilted as the ground is, no wheel in the ground).
  const worlds::World incline = Incline(std::tan(15.0 * std::numbers::pi / 180), worlds::Material::kDirt);
  for (double yaw : {0.0, std::numbers::pi / 2, std::numbers::pi}) {
    Physics physics(incline, heavy, {10, 0}, yaw, 200);
    double min_up_z = 1;
    for (int i = 0; i < 200; ++i) {
      physics.Step();
      min_up_z = std::min(min_up_z, physics.VehiclePose().linear()(2, 2));
    }
    EXPECT_LT(deg(min_up_z), 15 + 3) << "yaw " << yaw;
  }
}

}  // namespace
}  // namespace trail::physics

namespace trail::physics {
using namespace trail::specs;
namespace {

// The radius (m) the robot drives at when commanded (v, v / radius) on flat
// ground of `material` (or the grass beside it): its mean speed over its
// mean yaw rate, once settled.
double AchievedRadius(worlds::Material material, bool on_grass, double radius, double v) {
  const worlds::World world = TestGround([](double, double) { return 0.0; }, material, 16.0);
  Physics physics(world, RobotSpec{}, {10, on_grass ? 12.0 : 0.0}, 0.0, 200);
  physics.SetCommand(v, v / radius);
  for (int i = 0; i < 200 * 4; ++i) physics.Step();
  double yaw_rate = 0, speed = 0;
  for (int i = 0; i < 200 * 3; ++i) {
    physics.Step();
    yaw_rate += physics.YawRate();
    speed += physics.Velocity().head<2>().norm();
  }
  return speed / yaw_rate;
}

TEST(Physics, CommandedTurnsComeOutAsWideAsTheSkidFactorAllows) {
  // SetCommand turns (v, omega) into wheel speeds through an effective track
  // of 1.6 times the geometric one. What the robot then drives is the
  // commanded radius times (effective track factor / 1.6): from a tight
  // 0.75 m turn to a 6 m trail curve, at a walk and at 1 m/s, on hard and
  // soft ground, the achieved radius stays within 0.88-1.4 of the command,
  // i.e. factors of 1.4-2.25 (about the published 1.5-2, Mandow et al.
  // 2007). The factor falls as the curve opens (the tyres' side force
  // grows with slip angle, small in a gentle curve): measured 1.75-2.0 at
  // 0.75 m, 1.45-1.65 at 6 m. With Coulomb side friction at every slip
  // angle the gentle curves came out up to 1.47 times too wide.
  for (const auto& [material, on_grass, name] :
       {std::tuple{worlds::Material::kAsphalt, false, "asphalt"}, std::tuple{worlds::Material::kDirt, false, "dirt"},
        std::tuple{worlds::Material::kLeafLitter, false, "leaf litter"},
        std::tuple{worlds::Material::kDirt, true, "grass"}}) {
    for (double radius : {0.75, 1.5, 3.0, 6.0}) {
      for (double v : {0.5, 1.0}) {
        const double ratio = AchievedRadius(material, on_grass, radius, v) / radius;
        EXPECT_GT(ratio, 0.88) << name << ", " << radius << " m at " << v << " m/s";
        EXPECT_LT(ratio, 1.4) << name << ", " << radius << " m at " << v << " m/s";
      }
    }
  }
  // A tight turn slips more on grass than on asphalt.
  EXPECT_GT(AchievedRadius(worlds::Material::kDirt, true, 0.75, 0.5),
            1.08 * AchievedRadius(worlds::Material::kAsphalt, false, 0.75, 0.5));
}

}  // namespace
}  // namespace trail::physics
