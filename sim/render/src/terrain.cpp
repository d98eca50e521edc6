// The terrain: tiles of the heightfield at six levels of detail with skirts,
// their vertices (light, albedos, the border's distances) and index lists.

#include <algorithm>
#include <cmath>
#include <vector>

#include "renderer_impl.hpp"

namespace trail::render {

TileIndexList detail::TileIndices(int stride) {
  TileIndexList out;
  auto& idx = out.idx;
  auto g = [](int i, int j) { return static_cast<GLuint>(j * kTileVerts + i); };
  constexpr int kHalf = kTileCells / 2;
  for (int q = 0; q < kQuadrants; ++q) {
    out.start[q] = static_cast<GLsizei>(idx.size());
    // A stride wider than a quadrant: the whole grid in the first.
    const int i0 = stride > kHalf ? 0 : (q % 2) * kHalf, j0 = stride > kHalf ? 0 : (q / 2) * kHalf;
    const int i1 = stride > kHalf ? (q == 0 ? kTileCells : 0) : i0 + kHalf;
    const int j1 = stride > kHalf ? (q == 0 ? kTileCells : 0) : j0 + kHalf;
    for (int j = j0; j < j1; j += stride) {
      for (int i = i0; i < i1; i += stride) {
        const GLuint a = g(i, j), b = g(i + stride, j), c = g(i, j + stride), d = g(i + stride, j + stride);
        idx.insert(idx.end(), {a, c, b, b, c, d});
      }
    }
    out.count[q] = static_cast<GLsizei>(idx.size()) - out.start[q];
  }
  // Skirt vertices follow the grid: bottom row, top row, left column, right
  // column, kTileVerts each, hanging kSkirtDepth below their border vertex.
  auto skirt = [](int side, int k) { return static_cast<GLuint>(kGridVerts + side * kTileVerts + k); };
  auto border = [g](int side, int k) {
    switch (side) {
      case 0: return g(k, 0);
      case 1: return g(k, kTileCells);
      case 2: return g(0, k);
      default: return g(kTileCells, k);
    }
  };
  for (int side = 0; side < 4; ++side) {
    out.start[kQuadrants + side] = static_cast<GLsizei>(idx.size());
    for (int k = 0; k < kTileCells; k += stride) {
      const GLuint a = border(side, k), b = border(side, k + stride);
      const GLuint sa = skirt(side, k), sb = skirt(side, k + stride);
      idx.insert(idx.end(), {a, b, sa, b, sb, sa});
    }
    out.count[kQuadrants + side] = static_cast<GLsizei>(idx.size()) - out.start[kQuadrants + side];
  }
  return out;
}

Vertex Renderer::Impl::VertexAt(int i, int j) const {
  const auto& hf = world_->terrain();
  const int nx = hf.nx(), ny = hf.ny();
  const worlds::World& world = *world_;
  const auto& bridge = world.bridge();
  // Out-of-grid vertices collapse onto the border: zero-area triangles.
  i = std::clamp(i, 0, nx - 1);
  j = std::clamp(j, 0, ny - 1);
  Vertex v{};
  const Eigen::Vector3d p = hf.Vertex(i, j);
  // Normal by central differences of the heightfield_.
  const double hx = hf.at(std::min(i + 1, nx - 1), j) - hf.at(std::max(i - 1, 0), j);
  const double hy = hf.at(i, std::min(j + 1, ny - 1)) - hf.at(i, std::max(j - 1, 0));
  const double sx = (std::min(i + 1, nx - 1) - std::max(i - 1, 0)) * hf.cell();
  const double sy = (std::min(j + 1, ny - 1) - std::max(j - 1, 0)) * hf.cell();
  const Eigen::Vector3d n = Eigen::Vector3d(-hx / sx, -hy / sy, 1.0).normalized();
  const size_t idx = static_cast<size_t>(j) * nx + i;
  for (int c = 0; c < 3; ++c) {
    v.pos[c] = static_cast<float>(p[c]);
    v.normal[c] = static_cast<float>(n[c]);
  }
  v.trail[0] = field_.edge_distance_m[idx];
  v.trail[1] = field_.s_m[idx];
  v.trail[2] = field_.lateral_m[idx];
  v.trail[3] = field_.beyond_end_m[idx];
  v.exact = field_.s_m[idx] >= 0 && std::abs(field_.lateral_m[idx]) <= kExactRange ? 1.0f : 0.0f;
  // Coarse albedo patches vary over metres: per vertex is enough, and saves
  // the fragment shader a texture lookup.
  const auto patch = SampleNoise(noise_, p.x() * kPatchCyclesPerM, p.y() * kPatchCyclesPerM);
  for (int c = 0; c < 3; ++c) v.patch[c] = patch[c];
  const float s = arc_length_[idx];
  Eigen::Vector3d tread = field_.s_m[idx] >= 0 ? world.TreadAlbedoAt(s, field_.edge_distance_m[idx], p.head<2>())
                                                : world.TreadAlbedoAt(s, p.head<2>());
  const worlds::MaterialTexture texture = world.TreadTextureAt(s);
  v.surface[1] = static_cast<float>(texture.stones);
  v.surface[2] = static_cast<float>(texture.amplitude);
  const Eigen::Vector3d border =
      field_.s_m[idx] >= 0 ? world.GroundAlbedoAt(s, field_.edge_distance_m[idx], p.head<2>())
                           : world.GroundAlbedoAt(s, -1.0, p.head<2>());
  // Mud darkens the tread; a puddle shows its dark bottom through the
  // water and, in the shader, the sky's reflection.
  if (field_.s_m[idx] >= 0 && std::abs(field_.lateral_m[idx]) < 3.0f && !world.tread_patches().empty()) {
    const auto [mud, puddle] = world.MudAndPuddleAt(p.head<2>(), field_.s_m[idx]);
    tread = tread + 0.85 * mud * (Eigen::Vector3d(0.11, 0.08, 0.055) - tread);
    tread = tread + puddle * (Eigen::Vector3d(0.05, 0.05, 0.055) - tread);
    v.surface[0] = static_cast<float>(puddle);
  }
  // Shade: the sun and the sky straight up, through crowns, bushes and past
  // trunks, rocks, logs and the bridge (the scene and the sun do not move,
  // so this is cast once per vertex, not per frame). Within the sun's
  // shadow map the map shades trunks, logs and the bridge sharply: the
  // vertex then takes the sun without them (light[2]).
  const Eigen::Vector3d lifted = p + Eigen::Vector3d(0, 0, 0.03);
  double unmapped = 1;
  v.light[0] = static_cast<float>(world.LightTransmittance(lifted, sun_dir_, -1, &unmapped));
  v.light[2] = static_cast<float>(unmapped);
  v.light[1] = static_cast<float>(0.3 + 0.7 * world.LightTransmittance(lifted, Eigen::Vector3d::UnitZ()));
  // Under the bridge the ground is the gully's, not the trail's: the deck
  // is the tread there.
  if (bridge && field_.s_m[idx] > bridge->s_begin && field_.s_m[idx] < bridge->s_end) {
    v.trail[0] = static_cast<float>(kTrailFieldRadius);
    v.exact = 0.0f;
  }
  for (int c = 0; c < 3; ++c) {
    v.tread[c] = static_cast<float>(tread[c]);
    v.border[c] = static_cast<float>(border[c]);
  }
  return v;
}

// Builds the tile whose first vertex is (ti, tj), sampling every `step`-th
// heightfield vertex: fine tiles (step 1) near the camera, coarse ones
// (step kCoarse) that stand for kCoarse x kCoarse fine tiles farther away.
// At level L a coarse tile draws exactly the triangles of its fine tiles at
// level L + 2 (the same lattice), so switching costs no change in the image.
Tile Renderer::Impl::MakeTile(int ti, int tj, int step) const {
  static thread_local std::vector<Vertex> verts(kGridVerts + 4 * kTileVerts);
  Tile tile;
  float max_sun = 0;
  tile.lo.setConstant(1e30f);
  tile.hi.setConstant(-1e30f);
  for (int j = 0; j < kTileVerts; ++j) {
    for (int i = 0; i < kTileVerts; ++i) {
      const Vertex v = VertexAt(ti + i * step, tj + j * step);
      verts[j * kTileVerts + i] = v;
      max_sun = std::max(max_sun, v.light[2]);
      const Eigen::Vector3f p(v.pos[0], v.pos[1], v.pos[2]);
      tile.lo = tile.lo.cwiseMin(p);
      tile.hi = tile.hi.cwiseMax(p);
    }
  }
  for (int k = 0; k < kTileVerts; ++k) {
    const int border[4] = {k, kTileCells * kTileVerts + k, k * kTileVerts, k * kTileVerts + kTileCells};
    for (int side = 0; side < 4; ++side) {
      Vertex v = verts[border[side]];
      v.pos[2] -= kSkirtDepth * static_cast<float>(step);
      verts[kGridVerts + side * kTileVerts + k] = v;
    }
  }
  tile.lo.z() -= kSkirtDepth * static_cast<float>(step);
  tile.max_unmapped_sun = max_sun;
  glGenVertexArrays(1, &tile.vao);
  glBindVertexArray(tile.vao);
  glGenBuffers(1, &tile.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, tile.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(Vertex)), verts.data(), GL_STATIC_DRAW);
  struct Attribute {
    GLuint location;
    GLint size;
    size_t offset;
  };
  const Attribute attributes[] = {{0, 3, offsetof(Vertex, pos)},   {1, 3, offsetof(Vertex, normal)},
                                  {2, 4, offsetof(Vertex, trail)}, {3, 3, offsetof(Vertex, patch)},
                                  {4, 3, offsetof(Vertex, tread)}, {5, 3, offsetof(Vertex, border)},
                                  {6, 1, offsetof(Vertex, exact)}, {7, 3, offsetof(Vertex, surface)},
                                  {8, 3, offsetof(Vertex, light)}};
  for (const Attribute& a : attributes) {
    glEnableVertexAttribArray(a.location);
    glVertexAttribPointer(a.location, a.size, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(a.offset));
  }
  glBindVertexArray(0);
  return tile;
}

void Renderer::Impl::FreeTile(Tile& tile) {
  if (!tile.vao) return;
  glDeleteBuffers(1, &tile.vbo);
  glDeleteVertexArrays(1, &tile.vao);
  tile.vao = tile.vbo = 0;
}

void Renderer::Impl::BuildTiles(const worlds::World& world, std::vector<unsigned char> noise) {
  world_ = &world;
  noise_ = std::move(noise);
  const auto& hf = world.terrain();
  terrain_min_z = hf.min_height();
  field_ = world.ComputeTrailField(kTrailFieldRadius);
  // Arc length of the nearest trail point for every vertex, for its
  // section's albedos.
  arc_length_ = world.ArcLengthEverywhere(field_);
  tiles_x = (hf.nx() - 2) / kTileCells + 1;
  tiles_y = (hf.ny() - 2) / kTileCells + 1;
  tiles.assign(static_cast<size_t>(tiles_x) * tiles_y, Tile{});
  for (int ty = 0; ty < tiles_y; ++ty)
    for (int tx = 0; tx < tiles_x; ++tx) {
      Tile& t = tiles[static_cast<size_t>(ty) * tiles_x + tx];
      t.tx = tx;
      t.ty = ty;
    }
  level_of.assign(tiles.size(), -1);
  // Coarse tiles cover the whole terrain from the start; fine ones are built
  // when the camera comes near and freed when it has gone.
  coarse_x = (tiles_x + kCoarse - 1) / kCoarse;
  coarse_y = (tiles_y + kCoarse - 1) / kCoarse;
  coarse.clear();
  for (int cy = 0; cy < coarse_y; ++cy)
    for (int cx = 0; cx < coarse_x; ++cx) {
      Tile t = MakeTile(cx * kCoarse * kTileCells, cy * kCoarse * kTileCells, kCoarse);
      t.tx = cx;
      t.ty = cy;
      coarse.push_back(t);
    }
  coarse_level_of.assign(coarse.size(), -1);
}

}  // namespace trail::render
