#include <gtest/gtest.h>

#include <cmath>

#include "trail/sim/robot.hpp"

namespace trail::sim {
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
}  // namespace trail::sim
