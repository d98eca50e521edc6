// The committed meshes of assets/meshes: each loads with assimp, has unit
// normals and the size the worlds' catalogue gives it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "trail/render/mesh_library.hpp"
#include "trail/worlds/objects.hpp"

namespace trail::render {

namespace {

namespace fs = std::filesystem;

TEST(Meshes, EveryCommittedMeshLoadsWithNormalsAndASaneBox) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(BuiltinMeshDirectory())) {
    if (entry.path().extension() != ".obj") continue;
    ++files;
    const MeshData mesh = LoadMesh(entry.path().string());
    SCOPED_TRACE(entry.path().filename().string());
    EXPECT_GT(mesh.triangles(), 0u);
    ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
    for (const auto& n : mesh.normals) ASSERT_NEAR(n.norm(), 1.0f, 1e-3f);
    for (const auto& a : mesh.albedos) {
      // Natural and man-made surfaces: linear albedo between 2 % and 70 %.
      EXPECT_GE(a.minCoeff(), 0.02f);
      EXPECT_LE(a.maxCoeff(), 0.70f);
    }
    const Eigen::Vector3f size = mesh.bounds.sizes();
    EXPECT_GT(size.minCoeff(), 0.0f);
    EXPECT_LT(size.maxCoeff(), 25.0f);
    for (std::uint32_t i : mesh.indices) ASSERT_LT(i, mesh.positions.size());
  }
  EXPECT_GE(files, static_cast<int>(worlds::BuiltinAssets().size()));
}

TEST(Meshes, SizesMatchTheCatalogue) {
  for (const worlds::AssetInfo& a : worlds::BuiltinAssets()) {
    SCOPED_TRACE(std::string(a.name));
    const MeshData mesh = LoadMesh(BuiltinMeshDirectory() + "/" + std::string(a.name) + ".obj");
    const Eigen::AlignedBox3f& box = mesh.bounds;
    if (a.asset_class == worlds::AssetClass::kTree || a.asset_class == worlds::AssetClass::kBush ||
        a.asset_class == worlds::AssetClass::kRock || a.asset_class == worlds::AssetClass::kGrass) {
      // Standing on the ground at its origin, as tall as the catalogue says.
      EXPECT_NEAR(box.max().z(), a.height_m, 0.2 * a.height_m);
      EXPECT_LE(box.min().z(), 0.05f);
      EXPECT_NEAR(0.5 * std::max(box.sizes().x(), box.sizes().y()), a.radius_m, 0.35 * a.radius_m);
    }
    if (a.length_m > 0 && a.asset_class != worlds::AssetClass::kRobot) {
      EXPECT_NEAR(box.sizes().x(), a.length_m, 0.05 * a.length_m + 0.6);
    }
    // Every level of detail keeps the full mesh's extent.
    for (int l = 1; l < 3; ++l) {
      const std::string path = BuiltinMeshDirectory() + "/" + std::string(a.name) + "_lod" + std::to_string(l) + ".obj";
      if (!fs::exists(path)) continue;
      const MeshData coarse = LoadMesh(path);
      EXPECT_LT(coarse.triangles(), mesh.triangles());
      EXPECT_NEAR(coarse.bounds.max().z(), box.max().z(), 0.25f * box.sizes().z() + 0.05f);
    }
  }
}

TEST(Meshes, BadFilesAreClearErrors) {
  const fs::path dir = fs::path(TRAIL_BINARY_DIR) / "test_out" / "trailbed_test_meshes";
  fs::create_directories(dir);
  auto expect_error = [](const std::string& path, const std::string& part) {
    try {
      LoadMesh(path);
      ADD_FAILURE() << path << " loaded";
    } catch (const MeshError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  expect_error((dir / "missing.obj").string(), "not found");
  std::ofstream(dir / "garbage.obj") << "this is not a mesh\n";
  expect_error((dir / "garbage.obj").string(), "");
  std::ofstream(dir / "points.obj") << "v 0 0 0\nv 1 0 0\np 1\n";
  expect_error((dir / "points.obj").string(), "");
  // A user's own mesh without normals gets smooth ones.
  std::ofstream(dir / "tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const MeshData tri = LoadMesh((dir / "tri.obj").string());
  EXPECT_EQ(tri.triangles(), 1u);
  EXPECT_NEAR(tri.normals[0].z(), 1.0f, 1e-5f);
  // A PLY file under another name reaches assimp's PLY reader too, which
  // loops on a malformed header (fuzz_mesh's input, as .gltf): refused first.
  {
    std::ofstream ply(dir / "ply_named.gltf", std::ios::binary);
    ply << "ply\nformat ascii 1.0\nelement verteEx 3\nproperty float x\nelement fac";
    ply.put('\0');
    ply << "\ne 0rty list uchar int vertex_indices\n";
  }
  expect_error((dir / "ply_named.gltf").string(), "PLY header");
  // A face of no indices passes assimp's validation and then makes its
  // triangulation assert (abort): refused before post-processing.
  std::ofstream(dir / "empty_face.ply")
      << "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
         "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 6\n";
  expect_error((dir / "empty_face.ply").string(), "has no vertices");
  // Text that merely contains "ply" is not taken for PLY.
  std::ofstream(dir / "simply.obj") << "# simply a triangle\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  EXPECT_EQ(LoadMesh((dir / "simply.obj").string()).triangles(), 1u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace trail::render
