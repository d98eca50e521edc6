#pragma once
/// Meshes read with assimp: the built-in assets (assets/meshes/*.obj, made by
/// assets/generator) and a user's own glTF/OBJ/... files, flattened into one
/// indexed triangle list with per-vertex normal and albedo.

#include <Eigen/Geometry>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "trail/common/validation.hpp"

namespace trail::render {

/// How the renderer treats a surface, from its material's name prefix.
enum class SurfaceRole : std::uint8_t {
  kPlain = 0,
  kFoliageBroadleaf = 1,  ///< foliage_* (not conifer): dormant brown in winter
  kFoliageConifer = 2,    ///< foliage_conifer: evergreen, darker in winter
  kGrass = 3,             ///< grass_*: straw-coloured in winter
  kTread = 4,             ///< deck_*: part of the trail (ground-truth mask)
};

/// One mesh, all its parts merged, in the asset's frame (x forward, z up).
struct MeshData {
  std::string path;
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Vector3f> albedos;  ///< linear RGB per vertex
  std::vector<SurfaceRole> roles;        ///< per vertex
  std::vector<std::uint32_t> indices;    ///< triangles
  Eigen::AlignedBox3f bounds;
  size_t triangles() const { return indices.size() / 3; }
};

/// A mesh file that cannot be used: the message names the file and why.
class MeshError : public common::InputError {
 public:
  using common::InputError::InputError;
};

/// What a mesh file may hold: a prop is one object beside a trail, and the
/// limits keep a run's memory bounded (about 0.2 GB for the largest mesh).
inline constexpr std::uintmax_t kMaxMeshFileBytes = std::uintmax_t{256} << 20;
inline constexpr size_t kMaxMeshVertices = 2'000'000;
inline constexpr size_t kMaxMeshTriangles = 4'000'000;

/// Reads `path` (any format assimp reads; glTF files are turned from +y up
/// to +z up). Triangulates, makes normals where the file has none, and
/// takes each part's colour from its material's diffuse (or glTF base)
/// colour. Throws MeshError for a missing, unreadable, empty or too large
/// file, one whose faces name vertices it lacks (assimp validates the data
/// structure before any other step), or one with non-finite or absurd
/// (> 1 km) extents.
MeshData LoadMesh(const std::string& path);

/// Directory of the built-in meshes: $TRAILBED_ASSETS if set, else the
/// source tree's assets/meshes recorded at configure time.
std::string BuiltinMeshDirectory();

}  // namespace trail::render
