#include "trail/render/mesh_library.hpp"

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>

#ifndef TRAIL_BUILTIN_MESH_DIR
#error "TRAIL_BUILTIN_MESH_DIR must be defined by the build"
#endif

namespace trail::render {
namespace {

SurfaceRole RoleOf(const std::string& material) {
  auto starts = [&](const char* prefix) { return material.rfind(prefix, 0) == 0; };
  if (starts("foliage_conifer")) return SurfaceRole::kFoliageConifer;
  if (starts("foliage_")) return SurfaceRole::kFoliageBroadleaf;
  if (starts("grass_")) return SurfaceRole::kGrass;
  if (starts("deck_")) return SurfaceRole::kTread;
  return SurfaceRole::kPlain;
}

Eigen::Vector3f ColourOf(const aiMaterial* material) {
  aiColor4D c(0.5f, 0.5f, 0.5f, 1.0f);
  if (material->Get(AI_MATKEY_BASE_COLOR, c) != AI_SUCCESS) material->Get(AI_MATKEY_COLOR_DIFFUSE, c);
  return Eigen::Vector3f(c.r, c.g, c.b).cwiseMax(0.0f).cwiseMin(1.0f);
}

// A PLY file's header, read before assimp sees the file: assimp 5.2's PLY
// reader loops forever on some malformed headers (found by fuzz_mesh), so
// the header must follow the format (Turk's PLY: "ply", one "format
// ascii|binary_little_endian|binary_big_endian 1.0", element / property /
// comment / obj_info lines, "end_header"). Empty when it does.
std::string PlyHeaderProblem(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  auto next = [&] {
    if (!std::getline(in, line)) return false;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  };
  if (!next() || line != "ply") return "a PLY file must begin with the line 'ply'";
  if (!next() || (line != "format ascii 1.0" && line != "format binary_little_endian 1.0" &&
                  line != "format binary_big_endian 1.0"))
    return "the PLY format line must be 'format ascii|binary_little_endian|binary_big_endian 1.0'";
  static const std::regex kElement(R"(element [A-Za-z_][A-Za-z0-9_]* [0-9]{1,9})");
  static const std::regex kProperty(
      R"(property ((char|uchar|short|ushort|int|uint|float|double|int8|uint8|int16|uint16|int32|uint32|float32|float64)|list (char|uchar|short|ushort|int|uint|int8|uint8|int16|uint16|int32|uint32) (char|uchar|short|ushort|int|uint|float|double|int8|uint8|int16|uint16|int32|uint32|float32|float64)) [A-Za-z_][A-Za-z0-9_]*)");
  bool element = false;
  for (int n = 0; n < 10000 && next(); ++n) {
    if (line == "end_header") return element ? "" : "a PLY header without any element";
    if (line.rfind("comment", 0) == 0 || line.rfind("obj_info", 0) == 0) continue;
    if (std::regex_match(line, kElement)) {
      element = true;
      continue;
    }
    if (element && std::regex_match(line, kProperty)) continue;
    return "PLY header line '" + line.substr(0, 60) + "' is not an element, property or comment line";
  }
  return "a PLY header without 'end_header'";
}

// Whether the file begins as a PLY file does ("ply" after any white space),
// whatever its name: assimp's PLY reader refuses anything else at once, so
// only such a file can reach its looping header parser.
bool StartsLikePly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char c = 0;
  int skipped = 0;
  while (in.get(c) && std::isspace(static_cast<unsigned char>(c)) && ++skipped < 4096) {
  }
  char rest[2] = {};
  if (!in || !in.read(rest, 2)) return false;
  auto lower = [](char x) { return static_cast<char>(std::tolower(static_cast<unsigned char>(x))); };
  return lower(c) == 'p' && lower(rest[0]) == 'l' && lower(rest[1]) == 'y';
}

// What assimp's post-processing must not meet in the scene as read: a face
// of no indices, an index past its mesh's vertices, more vertices or faces
// than a prop may have. Empty when there is none.
std::string RawSceneProblem(const aiScene& scene) {
  size_t vertices = 0, faces = 0;
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh* mesh = scene.mMeshes[m];
    if (!mesh) return "mesh " + std::to_string(m) + " is missing";
    vertices += mesh->mNumVertices;
    faces += mesh->mNumFaces;
    if (vertices > kMaxMeshVertices || faces > kMaxMeshTriangles)
      return "more than " + std::to_string(kMaxMeshVertices) + " vertices or " + std::to_string(kMaxMeshTriangles) +
             " faces";
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices == 0 || !face.mIndices)
        return "mesh " + std::to_string(m) + ", face " + std::to_string(f) + " has no vertices";
      for (unsigned k = 0; k < face.mNumIndices; ++k)
        if (face.mIndices[k] >= mesh->mNumVertices)
          return "mesh " + std::to_string(m) + ", face " + std::to_string(f) + " names vertex " +
                 std::to_string(face.mIndices[k]) + " of " + std::to_string(mesh->mNumVertices);
    }
  }
  return "";
}

}  // namespace

std::string BuiltinMeshDirectory() {
  if (const char* env = std::getenv("TRAILBED_ASSETS"); env && *env) return env;
  return TRAIL_BUILTIN_MESH_DIR;
}

MeshData LoadMesh(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw MeshError(path + ": mesh file not found");
  if (std::filesystem::file_size(path) > kMaxMeshFileBytes)
    throw MeshError(path + ": mesh file of " + std::to_string(std::filesystem::file_size(path) >> 20) +
                    " MB is larger than the " + std::to_string(kMaxMeshFileBytes >> 20) + " MB allowed");
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  // assimp picks a reader by the extension, and where none claims the file,
  // by its content: a PLY file under another name reaches the PLY reader too
  // (found by fuzz_mesh with a .gltf), so the content decides.
  if (ext == ".ply" || StartsLikePly(path))
    if (const std::string problem = PlyHeaderProblem(path); !problem.empty()) throw MeshError(path + ": " + problem);
  Assimp::Importer importer;
  // Points and lines are dropped: only triangles are drawn.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // Read and validated first, checked by us, and only then post-processed:
  // assimp's own steps assert (abort the process) on faces its validation
  // lets through, such as a PLY face of no indices (found by fuzz_mesh).
  const aiScene* raw = importer.ReadFile(path, aiProcess_ValidateDataStructure);
  if (!raw || (raw->mFlags & AI_SCENE_FLAGS_INCOMPLETE))
    throw MeshError(path + ": cannot read mesh: " + importer.GetErrorString());
  if (const std::string problem = RawSceneProblem(*raw); !problem.empty()) throw MeshError(path + ": " + problem);
  const aiScene* scene = importer.ApplyPostProcessing(aiProcess_Triangulate | aiProcess_GenSmoothNormals |
                                                      aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices |
                                                      aiProcess_SortByPType);
  if (!scene) throw MeshError(path + ": cannot read mesh: " + importer.GetErrorString());
  if (scene->mNumMeshes == 0) throw MeshError(path + ": the file holds no triangle mesh");
  const bool y_up = ext == ".gltf" || ext == ".glb";
  MeshData out;
  out.path = path;
  size_t vertices = 0, triangles = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    vertices += scene->mMeshes[m]->mNumVertices;
    triangles += scene->mMeshes[m]->mNumFaces;
  }
  if (vertices > kMaxMeshVertices || triangles > kMaxMeshTriangles)
    throw MeshError(path + ": " + std::to_string(vertices) + " vertices and " + std::to_string(triangles) +
                    " faces; at most " + std::to_string(kMaxMeshVertices) + " and " + std::to_string(kMaxMeshTriangles) +
                    " are allowed");
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    if (mesh->mMaterialIndex >= scene->mNumMaterials)
      throw MeshError(path + ": mesh " + std::to_string(m) + " names material " + std::to_string(mesh->mMaterialIndex) +
                      " of " + std::to_string(scene->mNumMaterials));
    if (!mesh->HasNormals()) throw MeshError(path + ": mesh " + std::to_string(m) + " has no normals");
    const aiMaterial* material = scene->mMaterials[mesh->mMaterialIndex];
    const SurfaceRole role = RoleOf(material->GetName().C_Str());
    const Eigen::Vector3f colour = ColourOf(material);
    const auto base = static_cast<std::uint32_t>(out.positions.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      Eigen::Vector3f p(mesh->mVertices[v].x, mesh->mVertices[v].y, mesh->mVertices[v].z);
      Eigen::Vector3f n(mesh->mNormals[v].x, mesh->mNormals[v].y, mesh->mNormals[v].z);
      if (!p.allFinite()) throw MeshError(path + ": mesh " + std::to_string(m) + ", vertex " + std::to_string(v) + " is not finite");
      if (!n.allFinite()) n = Eigen::Vector3f::Zero();
      if (y_up) {
        p = Eigen::Vector3f(p.x(), -p.z(), p.y());
        n = Eigen::Vector3f(n.x(), -n.z(), n.y());
      }
      out.positions.push_back(p);
      out.normals.push_back(n.norm() > 0 ? n.normalized() : Eigen::Vector3f::UnitZ());
      Eigen::Vector3f albedo = colour;
      if (mesh->HasVertexColors(0)) {
        const aiColor4D& c = mesh->mColors[0][v];
        albedo = Eigen::Vector3f(c.r, c.g, c.b).cwiseMax(0.0f).cwiseMin(1.0f);
      }
      out.albedos.push_back(albedo);
      out.roles.push_back(role);
      out.bounds.extend(p);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (int k = 0; k < 3; ++k) {
        if (face.mIndices[k] >= mesh->mNumVertices)
          throw MeshError(path + ": mesh " + std::to_string(m) + ", face " + std::to_string(f) + " names vertex " +
                          std::to_string(face.mIndices[k]) + " of " + std::to_string(mesh->mNumVertices));
        out.indices.push_back(base + face.mIndices[k]);
      }
    }
  }
  if (out.indices.empty()) throw MeshError(path + ": the file holds no triangles");
  const Eigen::Vector3f size = out.bounds.sizes();
  if (!size.allFinite() || size.maxCoeff() > 1000.0f || !out.bounds.min().allFinite())
    throw MeshError(path + ": mesh extents are not finite or larger than 1 km");
  return out;
}

}  // namespace trail::render
