#pragma once
// Shared pieces of the sim tests: flat bare worlds, the vehicle standing on
// the trail, small OBJ files written on the fly.

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "trail/worlds/world.hpp"

namespace trail::testing {

// Makes `spec` flat, bare ground along a straight trail: nothing but what
// a test adds.
inline void FlattenAndClear(worlds::WorldSpec& spec) {
  spec.trail.curvature_max_per_m = 0;
  spec.trail.sharp_turns_per_km = 0;
  spec.terrain.undulation_amplitude_m = 0;
  spec.terrain.roughness_amplitude_m = 0;
  spec.terrain.crests_per_km = 0;
  spec.terrain.side_slope_max = 0;
  spec.terrain.dropoff_depth_m = 0;
  spec.vegetation.enabled = false;
  spec.obstacle_scatter.per_km = 0;
}

inline worlds::WorldSpec FlatBareSpec(double length_m = 40) {
  worlds::WorldSpec spec;
  spec.trail.length_m = length_m;
  FlattenAndClear(spec);
  return spec;
}

// The vehicle frame standing on the terrain at arc length s, facing along the trail.
inline Eigen::Isometry3d VehicleOnTrail(const worlds::World& world, double s) {
  const Eigen::Vector2d p = world.trail().PointAt(s);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(p.x(), p.y(), world.terrain().HeightAt(p.x(), p.y()));
  X.linear() = Eigen::AngleAxisd(world.trail().HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

// An OBJ box of sizes (sx, sy, sz) standing on its origin.
inline void WriteBoxObj(const std::filesystem::path& path, double sx, double sy, double sz) {
  std::ofstream f(path);
  for (int k = 0; k < 8; ++k)
    f << "v " << ((k & 1) ? 0.5 : -0.5) * sx << " " << ((k & 2) ? 0.5 : -0.5) * sy << " " << ((k & 4) ? sz : 0.0) << "\n";
  const int q[6][4] = {{1, 3, 4, 2}, {5, 6, 8, 7}, {1, 2, 6, 5}, {3, 7, 8, 4}, {1, 5, 7, 3}, {2, 4, 8, 6}};
  for (const auto& face : q) f << "f " << face[0] << " " << face[1] << " " << face[2] << " " << face[3] << "\n";
}

// An OBJ red sphere of radius r floating `height` above its origin (with its .mtl).
inline void WriteMarkerObj(const std::filesystem::path& path, double r, double height) {
  std::ofstream mtl(path.string() + ".mtl");
  mtl << "newmtl marker\nKd 0.9 0.02 0.02\n";
  std::ofstream f(path);
  f << "mtllib " << path.filename().string() << ".mtl\nusemtl marker\n";
  const int n = 12, m = 24;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j < m; ++j) {
      const double a = std::numbers::pi * i / n, b = 2 * std::numbers::pi * j / m;
      f << "v " << r * std::sin(a) * std::cos(b) << " " << r * std::sin(a) * std::sin(b) << " " << height + r * std::cos(a)
        << "\n";
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const int a = i * m + j + 1, b = i * m + (j + 1) % m + 1, c = a + m, d = b + m;
      f << "f " << a << " " << c << " " << d << " " << b << "\n";
    }
}

}  // namespace trail::testing
