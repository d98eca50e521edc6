#include "mesh_layer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace trail::render {
namespace {

// Lit per vertex like the terrain, once per run (MeshLayer::Light: wrapped,
// translucent lighting for leaves and grass, season colours; the radiance
// arrives with the vertex), with the exposure, haze, headlights and shadow
// maps per frame, and a fine grain per fragment so near canopies are not
// flat-shaded blobs (per vertex where triangles are a pixel or two across).
// Albedo arrives square-root encoded in 8 bits (fine steps where dark
// foliage needs them; the headlights use it), the role in alpha.
const char* kMeshVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec4 a_normal;
layout(location = 2) in vec4 a_albedo_role;  // sqrt of the season's albedo; role
layout(location = 3) in vec4 a_light;     // x, y: the sun's and the sky's irradiance shares; z: shade; w: leafy
layout(location = 4) in vec3 a_radiance;  // linear, at exposure 1, without the maps' shadows
uniform mat4 u_view_proj;
uniform float u_exposure;
uniform vec3 u_eye;
uniform vec3 u_haze_rgb;
uniform float u_haze_dist;
uniform float u_texels_per_pixel_at_1m;
uniform vec2 u_ir;
// sRGB with the haze and the maps' shadows; alpha: the trail mask in its top
// bit, the near-infrared irradiance in the low seven, encoded here (a mesh's
// role, hence its mask bit, is the same over each of its triangles).
out vec4 v_color;
@SHADOW_VS@
@SHADOW_LOOKUP@
@SHADOWED@
#ifdef GRAIN_PER_VERTEX
uniform sampler2DRect u_noise_atlas;  // the grain's mip levels (MakeNoiseAtlas)
@GRAIN@
#else
out vec4 v_grain;  // position (scaled to the grain's cycles) and mip level
// The plane the grain is mapped along (0: xy, 1: yz, 2: xz) plus its
// amplitude (< 1), from the provoking vertex: one plane for a whole
// triangle (a plane per vertex interpolated unrelated coordinates across
// the triangles where the choice changes, and striped them).
flat out float v_grain_plane;
#endif
#ifdef CROWN_GAPS
out vec3 v_crown;  // position in the gaps' cycles
flat out float v_crown_on;  // 1 on a broadleaf crown
#endif
#ifdef BARE_TWIGS
out float v_facing;  // |cos| of the surface's angle to the line of sight
out float v_pixel_m;  // the width a pixel spans there (m)
#endif
@TO_SRGB@
@HEADLIGHT@
void main() {
#ifdef CROWN_GAPS
  v_crown = a_pos * 1.2;
  v_crown_on = int(a_albedo_role.a * 255.0 + 0.5) == 1 ? 1.0 : 0.0;
#endif
  vec3 n = normalize(a_normal.xyz);
  vec3 albedo = a_albedo_role.rgb * a_albedo_role.rgb;
  float dist = length(a_pos - u_eye);
#ifdef BARE_TWIGS
  v_facing = abs(dot(n, normalize(u_eye - a_pos)));
  v_pixel_m = dist * u_texels_per_pixel_at_1m / 256.0;  // u_...: kNoiseSize / focal length
#endif
  float haze = exp(-dist / u_haze_dist);
  vec3 colour = to_srgb((a_radiance + albedo * headlight(a_pos, n)) * (u_exposure * haze) + (1.0 - haze) * u_haze_rgb);
#ifdef ANY_SHADOW
  // Looked up per vertex: grass blades and leaves are small, and meshes
  // cover much of a field's image (per fragment cost ~1 ms a frame).
  shadow_positions(a_pos);
  float vis = shadow_visible();
  colour = shadowed(colour, a_light.z, vis);
  float ir = dot(u_ir, vec2(a_light.x * vis, a_light.y));
#else
  float ir = dot(u_ir, a_light.xy);
#endif
  float tread = int(a_albedo_role.a * 255.0 + 0.5) == 4 ? 128.0 : 0.0;
  // The grain's amplitude in sRGB (about the linear one over 2.2), and its
  // mip level from the pixel footprint at this distance (no derivatives).
  float grain = (a_light.w > 0.5 ? 0.45 : 0.25) * haze / 2.2;
  // Grain mapped along the plane the surface faces most (no streaks on
  // the sides of crowns and trunks).
  vec3 an = abs(n);
  float lod = log2(max(u_texels_per_pixel_at_1m * dist * 1.7, 1e-6));
#ifdef GRAIN_PER_VERTEX
  vec2 plane = an.z > max(an.x, an.y) ? a_pos.xy : an.x > an.y ? a_pos.yz : a_pos.xz;
  colour *= 1.0 + grain * (grain_at(u_noise_atlas, vec3(plane * 1.7, lod)).r * 2.0 - 1.0);
#else
  v_grain = vec4(a_pos * 1.7, lod);
  v_grain_plane = (an.z > max(an.x, an.y) ? 0.0 : an.x > an.y ? 1.0 : 2.0) + grain;
#endif
  v_color = vec4(colour, (tread + floor(clamp(ir, 0.0, 1.0) * 127.0 + 0.5)) / 255.0);
  gl_Position = u_view_proj * vec4(a_pos, 1.0);
}
)";

const char* kMeshFs = R"(#version 330 core
in vec4 v_color;  // sRGB and the alpha as written
#ifndef GRAIN_PER_VERTEX
in vec4 v_grain;  // the grain's position and mip level
flat in float v_grain_plane;  // its plane and amplitude
uniform sampler2DRect u_noise_atlas;  // the grain's mip levels (MakeNoiseAtlas)
@GRAIN@
#endif
#ifdef CROWN_GAPS
// Gaps in broadleaf crowns: two octaves of value noise over the position
// (1.2 and 3.2 cycles per metre: clumps and holes of 0.3-1 m), an integer
// hash per lattice point (exact on every machine), holes where it is below
// the openness.
in vec3 v_crown;
flat in float v_crown_on;
#ifdef BARE_TWIGS
in float v_facing;
in float v_pixel_m;
#endif
uniform float u_crown_openness;
#ifdef BARE_TWIGS
uniform vec3 u_eye;
#endif
float crown_hash(ivec3 c) {
  uint h = uint(c.x) * 0x8da6b343u ^ uint(c.y) * 0xd8163841u ^ uint(c.z) * 0xcb1ab31fu;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return float(h >> 8) * (1.0 / 16777216.0);
}
float crown_value(vec3 p) {
  vec3 i = floor(p), f = p - i;
  f = f * f * (3.0 - 2.0 * f);
  ivec3 c = ivec3(i);
  float x00 = mix(crown_hash(c), crown_hash(c + ivec3(1, 0, 0)), f.x);
  float x10 = mix(crown_hash(c + ivec3(0, 1, 0)), crown_hash(c + ivec3(1, 1, 0)), f.x);
  float x01 = mix(crown_hash(c + ivec3(0, 0, 1)), crown_hash(c + ivec3(1, 0, 1)), f.x);
  float x11 = mix(crown_hash(c + ivec3(0, 1, 1)), crown_hash(c + ivec3(1, 1, 1)), f.x);
  return mix(mix(x00, x10, f.y), mix(x01, x11, f.y), f.z);
}
#endif
layout(location = 0) out vec4 o_color;
void main() {
#ifdef CROWN_GAPS
  float mass_shade = 1.0;
  if (v_crown_on > 0.5) {
    float depth = 0.62 * crown_value(v_crown) + 0.38 * crown_value(v_crown * 2.67 + vec3(17.0, 5.0, 11.0)) - u_crown_openness;
#ifdef BARE_TWIGS
    // A bare crown as a mass of twigs (Freiburg's March hedges: a dark
    // tangle with the sky through its rims). The twigs are the isobands
    // about 0.5 of three octaves of the same noise, 10.8, 23 and 48 cycles
    // per metre across and 2.5 times coarser upward (they grow up and out):
    // lines of 0.5-1.5 cm, 2-9 cm apart, a fifth of the surface. On a twig
    // the crown's own light. Between twigs the eye meets the mass 0.25 m
    // deeper: a twig there (two octaves) in partial shade (0.6 of the
    // encoded colour), or the mass's deep shade (0.25, about 5 % of the
    // light); or nothing, in the gaps' margin and where the surface turns
    // edge-on (the line of sight crosses little of the mass there). Twigs
    // reach 0.08 of the noise into the gaps.
    vec3 tp = v_crown * vec3(9.0, 9.0, 3.6);
    float twig = min(min(2.0 * abs(crown_value(tp + vec3(3.0, 7.0, 1.0)) - 0.5),
                         2.5 * abs(crown_value(tp * 2.1 + vec3(9.0, 2.0, 5.0)) - 0.5)),
                     2.5 * abs(crown_value(tp * 4.4 + vec3(1.0, 4.0, 8.0)) - 0.5));
    bool keep = twig < 0.04 ? depth >= -0.08 : depth >= 0.06 && v_facing >= 0.25;
    float shade = 1.0;
    if (twig >= 0.04) {
      vec3 p = v_crown / 1.2;
      vec3 q = (p + 0.25 * normalize(p - u_eye)) * 1.2 * vec3(9.0, 9.0, 3.6);
      float deeper = min(2.0 * abs(crown_value(q + vec3(3.0, 7.0, 1.0)) - 0.5),
                         2.5 * abs(crown_value(q * 2.1 + vec3(9.0, 2.0, 5.0)) - 0.5));
      shade = deeper < 0.04 ? 0.6 : 0.25;
    }
    // Where a pixel spans more than 1 cm (6 m away at 640 across and 58
    // degrees) the twigs grow finer than the pixels and would sparkle: a
    // camera's pixel averages them. From 1 to 3 cm the fragments go over,
    // dithered by a hash of their place, to that average: the mass without
    // its margin, at the mean light of its twigs and shade (0.55 encoded).
    float far = clamp((v_pixel_m - 0.01) * 50.0, 0.0, 1.0);
    if (far > 0.0 && crown_hash(ivec3(floor(v_crown * 40.0))) < far) {
      keep = depth >= 0.0;
      shade = 0.55;
    }
    if (!keep) discard;
    mass_shade = shade;
#else
    if (depth < 0.0) discard;
#endif
  }
#endif
#ifdef GRAIN_PER_VERTEX
  o_color = v_color;
#else
  vec3 p = v_grain.xyz;
  vec2 plane = v_grain_plane < 1.0 ? p.xy : v_grain_plane < 2.0 ? p.yz : p.xz;
  float fine = grain_at(u_noise_atlas, vec3(plane, v_grain.w)).r * 2.0 - 1.0;
  o_color = vec4(v_color.rgb * (1.0 + fract(v_grain_plane) * fine), v_color.a);
#endif
#ifdef CROWN_GAPS
  o_color.rgb *= mass_shade;
#endif
}
)";

// The crown gaps' noise of kMeshFs on the CPU, to turn an openness (a
// share of the crown) into the noise's threshold: its quantile over a
// lattice of 96^3 points (the noise's distribution is not uniform).
float CrownHash(int x, int y, int z) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 0x8da6b343u ^ static_cast<std::uint32_t>(y) * 0xd8163841u ^
                    static_cast<std::uint32_t>(z) * 0xcb1ab31fu;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

float CrownValue(float px, float py, float pz) {
  const float ix = std::floor(px), iy = std::floor(py), iz = std::floor(pz);
  auto fade = [](float f) { return f * f * (3.0f - 2.0f * f); };
  const float fx = fade(px - ix), fy = fade(py - iy), fz = fade(pz - iz);
  const int x = static_cast<int>(ix), y = static_cast<int>(iy), z = static_cast<int>(iz);
  auto mix = [](float a, float b, float t) { return a + (b - a) * t; };
  const float x00 = mix(CrownHash(x, y, z), CrownHash(x + 1, y, z), fx);
  const float x10 = mix(CrownHash(x, y + 1, z), CrownHash(x + 1, y + 1, z), fx);
  const float x01 = mix(CrownHash(x, y, z + 1), CrownHash(x + 1, y, z + 1), fx);
  const float x11 = mix(CrownHash(x, y + 1, z + 1), CrownHash(x + 1, y + 1, z + 1), fx);
  return mix(mix(x00, x10, fy), mix(x01, x11, fy), fz);
}

float CrownThreshold(float openness) {
  static const std::vector<float> sorted = [] {
    std::vector<float> v;
    constexpr int n = 96;
    v.reserve(static_cast<size_t>(n) * n * n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {
          // Off the lattice (0.37 cycles a step): every phase of the noise.
          const float x = 0.37f * static_cast<float>(i) + 0.11f, y = 0.37f * static_cast<float>(j) + 0.23f,
                      z = 0.37f * static_cast<float>(k) + 0.05f;
          v.push_back(0.62f * CrownValue(x, y, z) + 0.38f * CrownValue(x * 2.67f + 17.0f, y * 2.67f + 5.0f, z * 2.67f + 11.0f));
        }
    std::sort(v.begin(), v.end());
    return v;
  }();
  if (openness <= 0) return -1.0f;
  const size_t at = std::min(sorted.size() - 1, static_cast<size_t>(openness * static_cast<float>(sorted.size())));
  return sorted[at];
}

constexpr int kLods = 4;  // three of each mesh, and for trees a merged far canopy
constexpr float kBlockCell = 4.0f;        // m
constexpr float kMaxOpticalDepth = 4.5f;  // transmittance exp(-4.5) = 1.1 %
constexpr float kOcclusionFrom = 40.0f;   // m: nearer batches are always drawn
constexpr float kCanopyOnly = 100.0f;     // m: far canopies without trunks beyond

// Asset groups: cell size (m), the distances (m, from the camera to the
// cell's box) beyond which the next coarser mesh is drawn, and beyond which
// nothing is. Grass only near the camera; trees out to the haze.
// lod3 (trees only): beyond it a cell's crowns merge into one lumpy canopy
// and each trunk is a three-sided prism. From 25 m rather than 35: the
// crowns of 25-35 m cost a 640x480 forest frame ~2 M instructions of ~140 M;
// from 20 m they would save 5 M, but the merged canopies (smooth blobs
// that fill the gaps between crowns) then show paler than the crowns
// beside them.
struct Group {
  float cell, lod1, lod2, lod3, max;
  bool closed;  // every mesh of the group is closed: back faces can go
};
constexpr Group kGroups[] = {
    {8, 1, 8, 1e9f, 12, false},          // 0: short grass tufts
    {16, 3, 25, 1e9f, 35, false},        // 1: tall grass
    {16, 8, 20, 1e9f, 110, true},        // 2: bushes, rocks
    {8, 4, 15, 25, 400, true},           // 3: trees
    {32, 400, 400, 1e9f, 400, false},    // 4: logs, branches, the bridge, props, anything else
};

// A unit icosahedron: 12 vertices, 20 outward (counter-clockwise) faces.
struct Icosahedron {
  std::array<Eigen::Vector3f, 12> v;
  std::array<std::array<int, 3>, 20> f{{{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11},
                                        {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                        {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9},
                                        {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}}};
  Icosahedron() {
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    const float raw[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                              {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (int k = 0; k < 12; ++k) v[k] = Eigen::Vector3f(raw[k][0], raw[k][1], raw[k][2]).normalized();
  }
};

int GroupOf(size_t asset, const std::string& name) {
  const auto builtin = worlds::BuiltinAssets();
  if (asset >= builtin.size()) return 4;
  switch (builtin[asset].asset_class) {
    case worlds::AssetClass::kGrass: return name == "tall_grass" ? 1 : 0;
    case worlds::AssetClass::kBush:
    case worlds::AssetClass::kRock: return 2;
    case worlds::AssetClass::kTree: return 3;
    default: return 4;
  }
}


std::int8_t Snorm(float v) { return static_cast<std::int8_t>(std::lround(std::clamp(v, -1.0f, 1.0f) * 127.0f)); }
std::uint8_t Unorm(float v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }

}  // namespace

// A baked vertex: world position, normal (snorm8) with the instance tint in
// w, sqrt-encoded albedo (unorm8) with the surface role in alpha.
struct MeshLayer::BakedVertex {
  float pos[3];
  std::int8_t normal[4];
  std::uint8_t albedo_role[4];
  // The sun's and the sky's irradiance shares (for the near-infrared), the
  // shade factor on the encoded colour where the sun is shadowed, leafy.
  std::uint8_t light[4];
  std::uint16_t radiance[4];  // half floats: linear radiance at exposure 1, rgb
};

struct MeshLayer::Batch {
  int group{0};
  // Bounds of the meshes (for culling) and of the instances' origins (for
  // the level of detail: a crown's reach must not pull a whole cell close).
  Eigen::Vector3f lo{Eigen::Vector3f::Constant(1e30f)}, hi{Eigen::Vector3f::Constant(-1e30f)};
  Eigen::Vector3f origin_lo{Eigen::Vector3f::Constant(1e30f)}, origin_hi{Eigen::Vector3f::Constant(-1e30f)};
  std::vector<int> instances;
  GLuint vao{0}, vbo{0}, ibo{0};
  GLsizei start[kLods]{}, count[kLods]{};
  GLuint first_vertex[kLods]{}, last_vertex[kLods]{};  // each level's vertex range
  // What it casts into the sun's shadow map: the full meshes of group 4;
  // the trunks (and branches: every all-bark triangle) of the first coarser
  // level of trees; nothing of the others.
  GLsizei caster_start{0}, caster_count{0};
  GLuint caster_first{0}, caster_last{0};
  size_t bytes{0};
};

MeshLayer::MeshLayer(const worlds::World& world, const Eigen::Vector3d& sun_dir, const MeshDaylight& day)
    : world_(world), sun_dir_(sun_dir), daylight_(day) {
  for (int v = 0; v < 8; ++v)
    programs_[v] = gl::Link(kMeshVs, kMeshFs,
                            (std::string(gl::ShadowDefines(v)) + (v & 4 ? "#define GRAIN_PER_VERTEX\n" : "") +
                             (day.headlights ? "#define HEADLIGHTS\n" : "") +
                             (day.crown_openness > 0 || day.twigs ? "#define CROWN_GAPS\n" : "") +
                             (day.twigs ? "#define BARE_TWIGS\n" : ""))
                                .c_str());
  const auto& names = world.asset_names();
  const auto builtin = worlds::BuiltinAssets();
  lods_.assign(names.size(), {});
  group_of_.assign(names.size(), 4);
  std::vector<char> used(names.size(), 0);
  for (const auto& in : world.instances()) used[in.asset] = 1;
  const std::string dir = BuiltinMeshDirectory();
  for (size_t a = 0; a < names.size(); ++a) {
    group_of_[a] = GroupOf(a, names[a]);
    if (!used[a]) continue;
    const bool is_builtin = a < builtin.size();
    lods_[a].push_back(LoadMesh(is_builtin ? dir + "/" + names[a] + ".obj" : names[a]));
    for (int l = 1; is_builtin && l < kLods; ++l) {
      const std::string path = dir + "/" + names[a] + "_lod" + std::to_string(l) + ".obj";
      if (!std::filesystem::is_regular_file(path)) break;
      lods_[a].push_back(LoadMesh(path));
    }
  }
  // Per tree asset: its crown's box, mean foliage and bark colours, trunk.
  crowns_.assign(names.size(), {});
  for (size_t a = 0; a < names.size() && a < builtin.size(); ++a) {
    if (lods_[a].empty() || builtin[a].asset_class != worlds::AssetClass::kTree) continue;
    const MeshData& m = lods_[a].front();
    CrownInfo& info = crowns_[a];
    Eigen::Vector3f foliage = Eigen::Vector3f::Zero(), bark = Eigen::Vector3f::Zero();
    int nf = 0, nb = 0;
    for (size_t v = 0; v < m.positions.size(); ++v) {
      const bool leafy = m.roles[v] == SurfaceRole::kFoliageBroadleaf || m.roles[v] == SurfaceRole::kFoliageConifer;
      if (leafy) {
        info.box.extend(m.positions[v]);
        foliage += m.albedos[v];
        info.role = static_cast<std::uint8_t>(m.roles[v]);
        ++nf;
      } else {
        bark += m.albedos[v];
        ++nb;
      }
    }
    info.foliage = foliage / static_cast<float>(std::max(nf, 1));
    info.bark = bark / static_cast<float>(std::max(nb, 1));
    info.trunk_radius = static_cast<float>(builtin[a].solid_radius_m);
  }
  const auto& hf = world.terrain();
  // Blocking near the ground: trunk diameters and bush widths per unit area.
  blocking_origin_ = hf.origin().cast<float>();
  blocking_nx_ = static_cast<int>((hf.nx() - 1) * hf.cell() / kBlockCell) + 1;
  blocking_ny_ = static_cast<int>((hf.ny() - 1) * hf.cell() / kBlockCell) + 1;
  blocking_.assign(static_cast<size_t>(blocking_nx_) * blocking_ny_, 0.0f);
  for (const auto& in : world.instances()) {
    if (in.asset >= builtin.size()) continue;
    const worlds::AssetInfo& info = builtin[in.asset];
    float width = 0;
    if (info.asset_class == worlds::AssetClass::kTree) width = 2.0f * static_cast<float>(info.solid_radius_m) * in.scale.x();
    if (info.asset_class == worlds::AssetClass::kBush) width = 2.0f * static_cast<float>(info.radius_m) * in.scale.x();
    if (width <= 0) continue;
    const int i = std::clamp(static_cast<int>((in.position.x() - blocking_origin_.x()) / kBlockCell), 0, blocking_nx_ - 1);
    const int j = std::clamp(static_cast<int>((in.position.y() - blocking_origin_.y()) / kBlockCell), 0, blocking_ny_ - 1);
    blocking_[static_cast<size_t>(j) * blocking_nx_ + i] += width / (kBlockCell * kBlockCell);
  }
  // Instances into cells per group; a batch's box bounds its instances.
  std::vector<std::vector<int>> grid_index(std::size(kGroups));
  std::vector<int> nx(std::size(kGroups)), ny(std::size(kGroups));
  for (size_t g = 0; g < std::size(kGroups); ++g) {
    nx[g] = static_cast<int>((hf.nx() - 1) * hf.cell() / kGroups[g].cell) + 1;
    ny[g] = static_cast<int>((hf.ny() - 1) * hf.cell() / kGroups[g].cell) + 1;
    grid_index[g].assign(static_cast<size_t>(nx[g]) * ny[g], -1);
  }
  for (size_t k = 0; k < world.instances().size(); ++k) {
    const worlds::Instance& in = world.instances()[k];
    const int g = group_of_[in.asset];
    const int i = std::clamp(static_cast<int>((in.position.x() - hf.origin().x()) / kGroups[g].cell), 0, nx[g] - 1);
    const int j = std::clamp(static_cast<int>((in.position.y() - hf.origin().y()) / kGroups[g].cell), 0, ny[g] - 1);
    int& b = grid_index[g][static_cast<size_t>(j) * nx[g] + i];
    if (b < 0) {
      b = static_cast<int>(batches_.size());
      batches_.emplace_back();
      batches_.back().group = g;
    }
    Batch& batch = batches_[b];
    const Eigen::AlignedBox3f& box = lods_[in.asset].front().bounds;
    const Eigen::Vector3f centre = in.position + Eigen::Vector3f(0, 0, box.center().z() * in.scale.z());
    const float r = 0.5f * box.sizes().norm() * in.scale.maxCoeff();
    batch.lo = batch.lo.cwiseMin((centre.array() - r).matrix());
    batch.hi = batch.hi.cwiseMax((centre.array() + r).matrix());
    batch.origin_lo = batch.origin_lo.cwiseMin(in.position);
    batch.origin_hi = batch.origin_hi.cwiseMax(in.position);
    batch.instances.push_back(static_cast<int>(k));
  }
}

// The baked vertex's attributes, for the bound VAO and array buffer.
void MeshLayer::SetVertexLayout() {
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(BakedVertex), reinterpret_cast<void*>(offsetof(BakedVertex, pos)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_BYTE, GL_TRUE, sizeof(BakedVertex), reinterpret_cast<void*>(offsetof(BakedVertex, normal)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(BakedVertex),
                        reinterpret_cast<void*>(offsetof(BakedVertex, albedo_role)));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(BakedVertex), reinterpret_cast<void*>(offsetof(BakedVertex, light)));
  glEnableVertexAttribArray(4);
  glVertexAttribPointer(4, 3, GL_HALF_FLOAT, GL_FALSE, sizeof(BakedVertex),
                        reinterpret_cast<void*>(offsetof(BakedVertex, radiance)));
}

MeshLayer::~MeshLayer() {
  for (Batch& b : batches_) Free(b);
  if (robot_vao_) {
    glDeleteVertexArrays(1, &robot_vao_);
    glDeleteBuffers(1, &robot_vbo_);
    glDeleteBuffers(1, &robot_ibo_);
  }
  for (GLuint p : programs_) glDeleteProgram(p);
}

// The far canopy of a cell of trees: their crowns' box as one icosahedron
// (each vertex pushed out to the box, so the outline keeps the crowns'
// extent), in the crowns' mean colour; each trunk a three-sided prism up to
// its crown. ~30 triangles for a cell instead of ~25 per tree. Where the
// season treats broadleaf and conifer crowns apart (spring's and winter's
// bare or brown broadleaf crowns beside green conifers; gaps in broadleaf
// crowns only), a cell's crowns of each kind merge into a canopy of their
// own: one canopy in the role of whichever crown came last drew a mixed
// cell's bare beeches as green lumps.
void MeshLayer::BuildFarCanopy(const Batch& batch, const std::vector<InstanceLight>& lights,
                               std::vector<BakedVertex>& verts, std::vector<std::uint32_t>& idx) const {
  const bool by_role = daylight_.spring || daylight_.winter || daylight_.crown_openness > 0;
  struct Canopy {
    Eigen::AlignedBox3f crowns;
    Eigen::Vector3f foliage = Eigen::Vector3f::Zero();
    float tint = 0;
    int count = 0;
    std::uint8_t role = static_cast<std::uint8_t>(SurfaceRole::kFoliageBroadleaf);
  };
  // [0]: every crown, or the broadleaf ones; [1]: the conifers when by role.
  Canopy canopies[2];
  // Lit as the trees' own meshes are: trunks with the light at their feet,
  // the canopy with that near their tops (the cell's means). A fixed
  // sunlit top (0.8 of the sun, 0.9 of the sky) showed merged canopies
  // paler than the crowns beside them.
  float foot_sun = 0, foot_sky = 0, top_sun = 0, top_sky = 0;
  for (const InstanceLight& il : lights) {
    foot_sun += il.sun[0];
    foot_sky += il.sky[0];
    top_sun += il.sun[1];
    top_sky += il.sky[1];
  }
  const float count = static_cast<float>(std::max<size_t>(lights.size(), 1));
  float light_sun = foot_sun / count, light_sky = foot_sky / count;
  auto vertex = [&](const Eigen::Vector3f& p, const Eigen::Vector3f& n, const Eigen::Vector3f& albedo, std::uint8_t r,
                    float t) {
    BakedVertex bv;
    for (int c = 0; c < 3; ++c) bv.pos[c] = p[c];
    const Eigen::Vector3f nn = n.normalized();
    bv.normal[0] = Snorm(nn.x());
    bv.normal[1] = Snorm(nn.y());
    bv.normal[2] = Snorm(nn.z());
    bv.normal[3] = 0;
    Light(bv, nn, albedo, r, t, light_sun, light_sky);
    verts.push_back(bv);
    return static_cast<std::uint32_t>(verts.size() - 1);
  };
  for (int k : batch.instances) {
    const worlds::Instance& in = world_.instances()[k];
    const CrownInfo& info = crowns_[in.asset];
    const bool conifer = by_role && info.role == static_cast<std::uint8_t>(SurfaceRole::kFoliageConifer);
    Canopy& canopy = canopies[conifer ? 1 : 0];
    const Eigen::Vector3f lo = in.position + info.box.min().cwiseProduct(in.scale);
    const Eigen::Vector3f hi = in.position + info.box.max().cwiseProduct(in.scale);
    // The crown box is taken about the trunk, so yaw does not matter much:
    // widen x and y to the larger half extent.
    const float r = 0.5f * std::max(hi.x() - lo.x(), hi.y() - lo.y());
    const Eigen::Vector3f mid = 0.5f * (lo + hi);
    canopy.crowns.extend(Eigen::Vector3f(mid.x() - r, mid.y() - r, lo.z()));
    canopy.crowns.extend(Eigen::Vector3f(mid.x() + r, mid.y() + r, hi.z()));
    canopy.foliage += info.foliage;
    canopy.tint += in.tint;
    canopy.role = info.role;
    ++canopy.count;
    // Trunk prism.
    const float tr = info.trunk_radius * in.scale.x();
    const auto base = static_cast<std::uint32_t>(verts.size());
    for (int j = 0; j < 3; ++j) {
      const float a = 2.0f * 3.14159265f * static_cast<float>(j) / 3.0f + in.yaw;
      const Eigen::Vector3f radial(std::cos(a), std::sin(a), 0);
      vertex(in.position + tr * radial - Eigen::Vector3f(0, 0, 0.2f), radial, info.bark, 0, in.tint);
      vertex(in.position + tr * radial + Eigen::Vector3f(0, 0, info.box.min().z() * in.scale.z() + 0.3f), radial,
             info.bark, 0, in.tint);
    }
    for (std::uint32_t j = 0; j < 3; ++j) {
      const std::uint32_t a0 = base + 2 * j, a1 = a0 + 1, b0 = base + 2 * ((j + 1) % 3), b1 = b0 + 1;
      idx.insert(idx.end(), {a0, b0, b1, a0, b1, a1});
    }
  }
  light_sun = top_sun / count;
  light_sky = top_sky / count;
  static const Icosahedron ico;
  for (const Canopy& canopy : canopies) {
    if (canopy.count == 0) continue;
    const float n = static_cast<float>(canopy.count);
    const Eigen::Vector3f foliage = canopy.foliage / n;
    const float tint = canopy.tint / n;
    const Eigen::Vector3f centre = canopy.crowns.center(), half = 0.5f * canopy.crowns.sizes();
    const auto base = static_cast<std::uint32_t>(verts.size());
    for (const auto& u : ico.v) {
      // Push each direction out to the box's surface, then halfway back to
      // the inscribed ellipsoid: between the two in volume.
      const Eigen::Vector3f on_box = u / u.cwiseAbs().maxCoeff();
      const Eigen::Vector3f p = centre + (0.5f * (on_box + u)).cwiseProduct(half);
      vertex(p, u.cwiseQuotient(half.cwiseMax(Eigen::Vector3f::Constant(0.1f))), foliage * tint, canopy.role, tint);
    }
    for (const auto& f : ico.f)
      idx.insert(idx.end(), {base + static_cast<std::uint32_t>(f[0]), base + static_cast<std::uint32_t>(f[1]),
                             base + static_cast<std::uint32_t>(f[2])});
  }
}

void MeshLayer::Light(BakedVertex& bv, const Eigen::Vector3f& n, Eigen::Vector3f albedo, std::uint8_t role,
                      float tint, float sun_visible, float sky_visible) const {
  const MeshDaylight& d = daylight_;
  const auto r = static_cast<SurfaceRole>(role);
  if (d.winter) {
    // Dormant vegetation (Rasmussen et al. 2011's late winter): beech keeps dry brown
    // leaves, conifers darken, grass turns to straw.
    if (r == SurfaceRole::kFoliageBroadleaf) albedo = Eigen::Vector3f(0.21f, 0.14f, 0.08f) * tint;
    if (r == SurfaceRole::kFoliageConifer) albedo = albedo.cwiseProduct(Eigen::Vector3f(0.85f, 0.75f, 0.8f));
    if (r == SurfaceRole::kGrass) albedo += 0.85f * (Eigen::Vector3f(0.30f, 0.25f, 0.15f) * tint - albedo);
  }
  if (d.spring) {
    // Bare broadleaf crowns and bushes before leaf-out: twigs and bark, a
    // reddish brown (hawthorn, blackthorn and beech hedges in March; the
    // Freiburg photographs' hedges against their sky); tall grass still
    // last year's, olive straw with a few new blades.
    if (r == SurfaceRole::kFoliageBroadleaf) albedo = Eigen::Vector3f(0.24f, 0.13f, 0.085f) * tint;
    if (r == SurfaceRole::kGrass) albedo += 0.7f * (Eigen::Vector3f(0.12f, 0.08f, 0.025f) * tint - albedo);
  }
  const Eigen::Vector3f a = albedo.cwiseMax(0.0f).cwiseSqrt();
  bv.albedo_role[0] = Unorm(a.x());
  bv.albedo_role[1] = Unorm(a.y());
  bv.albedo_role[2] = Unorm(a.z());
  bv.albedo_role[3] = role;
  // As the shaders had it per vertex and frame: leaves and blades pass
  // light through (a wrapped cosine); the sky's light through a canopy
  // takes the leaves' colour (0.3 + 0.7 x the transmittance straight up).
  const float sun_v = static_cast<float>(Unorm(sun_visible)) / 255.0f;
  const float sky_v = static_cast<float>(Unorm(sky_visible)) / 255.0f;
  const bool leafy = r == SurfaceRole::kFoliageBroadleaf || r == SurfaceRole::kFoliageConifer || r == SurfaceRole::kGrass;
  const float ndl = n.dot(d.sun_dir);
  const float direct = (leafy ? std::max((ndl + 0.6f) / 1.6f, 0.0f) * 0.8f : std::max(ndl, 0.0f)) * sun_v;
  const float sky = (leafy ? 0.75f : 0.6f + 0.4f * n.z()) * sky_v;
  const float open = std::clamp((sky_v - 0.3f) / 0.7f, 0.0f, 1.0f);
  const Eigen::Vector3f sky_light = d.canopy_rgb + open * (d.sky_rgb - d.canopy_rgb);
  const Eigen::Vector3f radiance = albedo.cwiseProduct(d.sun_rgb * direct + sky_light * sky);
  for (int c = 0; c < 3; ++c) bv.radiance[c] = cv::float16_t(radiance[c]).bits();
  bv.radiance[3] = 0;
  // The shade where the shadow maps hide the sun: the sky's share of the
  // luminance, ~2.2 gamma for the encoded ratio.
  const Eigen::Vector3f lum(0.2126f, 0.7152f, 0.0722f);
  const float sun_part = lum.dot(d.sun_rgb) * direct, sky_part = lum.dot(d.sky_rgb) * sky;
  bv.light[0] = Unorm(direct);
  bv.light[1] = Unorm(sky);
  bv.light[2] = Unorm(std::pow(sky_part / std::max(sun_part + sky_part, 1e-6f), 0.4545f));
  bv.light[3] = leafy ? 255 : 0;
}

void MeshLayer::Build(Batch& batch) {
  static_assert(sizeof(BakedVertex) == 32);
  std::vector<BakedVertex> verts;
  std::vector<std::uint32_t> idx;
  // Each instance's shade at its foot and near its top (tall ones), blended
  // by height over its vertices: a trunk in its neighbours' shade, a crown
  // in the sun above them.
  std::vector<InstanceLight> lights(batch.instances.size());
  for (size_t n = 0; n < batch.instances.size(); ++n) {
    const int own = batch.instances[n];
    const worlds::Instance& in = world_.instances()[own];
    const float top = lods_[in.asset].front().bounds.max().z() * in.scale.z();
    const Eigen::Vector3d foot = in.position.cast<double>() + Eigen::Vector3d(0, 0, std::min(0.3f, 0.5f * top));
    InstanceLight& il = lights[n];
    il.sun[0] = static_cast<float>(world_.LightTransmittance(foot, sun_dir_, own));
    il.sky[0] = static_cast<float>(0.3 + 0.7 * world_.LightTransmittance(foot, Eigen::Vector3d::UnitZ(), own));
    if (top > 1.5f) {
      const Eigen::Vector3d head = in.position.cast<double>() + Eigen::Vector3d(0, 0, 0.95 * top);
      il.sun[1] = static_cast<float>(world_.LightTransmittance(head, sun_dir_, own));
      il.sky[1] = static_cast<float>(0.3 + 0.7 * world_.LightTransmittance(head, Eigen::Vector3d::UnitZ(), own));
    } else {
      il.sun[1] = il.sun[0];
      il.sky[1] = il.sky[0];
    }
  }
  for (int l = 0; l < kLods; ++l) {
    batch.start[l] = static_cast<GLsizei>(idx.size());
    batch.first_vertex[l] = static_cast<GLuint>(verts.size());
    if (l == 3) {
      if (kGroups[batch.group].lod3 < 1e8f) BuildFarCanopy(batch, lights, verts, idx);
      batch.count[l] = static_cast<GLsizei>(idx.size()) - batch.start[l];
      batch.last_vertex[l] = static_cast<GLuint>(std::max<size_t>(verts.size(), 1) - 1);
      continue;
    }
    for (size_t m = 0; m < batch.instances.size(); ++m) {
      const int k = batch.instances[m];
      const worlds::Instance& in = world_.instances()[k];
      const std::vector<MeshData>& levels = lods_[in.asset];
      const MeshData& mesh = levels[std::min<size_t>(l, levels.size() - 1)];
      const float c = std::cos(in.yaw), s = std::sin(in.yaw);
      const InstanceLight& il = lights[m];
      const float height = std::max(1e-3f, levels.front().bounds.max().z());
      const auto base = static_cast<std::uint32_t>(verts.size());
      for (size_t v = 0; v < mesh.positions.size(); ++v) {
        const Eigen::Vector3f p = mesh.positions[v].cwiseProduct(in.scale);
        const Eigen::Vector3f ln = mesh.normals[v].cwiseQuotient(in.scale);
        const Eigen::Vector3f n = Eigen::Vector3f(c * ln.x() - s * ln.y(), s * ln.x() + c * ln.y(), ln.z()).normalized();
        BakedVertex bv;
        bv.pos[0] = c * p.x() - s * p.y() + in.position.x();
        bv.pos[1] = s * p.x() + c * p.y() + in.position.y();
        bv.pos[2] = p.z() + in.position.z();
        bv.normal[0] = Snorm(n.x());
        bv.normal[1] = Snorm(n.y());
        bv.normal[2] = Snorm(n.z());
        bv.normal[3] = 0;
        const float u = std::clamp(mesh.positions[v].z() / height, 0.0f, 1.0f);
        Light(bv, n, mesh.albedos[v] * in.tint, static_cast<std::uint8_t>(mesh.roles[v]), in.tint,
              il.sun[0] + u * (il.sun[1] - il.sun[0]), il.sky[0] + u * (il.sky[1] - il.sky[0]));
        verts.push_back(bv);
      }
      for (std::uint32_t i : mesh.indices) idx.push_back(base + i);
    }
    batch.count[l] = static_cast<GLsizei>(idx.size()) - batch.start[l];
    batch.last_vertex[l] = static_cast<GLuint>(std::max<size_t>(verts.size(), 1) - 1);
  }
  if (batch.group == 4) {
    batch.caster_start = batch.start[0];
    batch.caster_count = batch.count[0];
    batch.caster_first = batch.first_vertex[0];
    batch.caster_last = batch.last_vertex[0];
  } else if (batch.group == 3) {
    constexpr int kCasterLod = 1;
    const auto bark = static_cast<std::uint8_t>(SurfaceRole::kPlain);
    batch.caster_start = static_cast<GLsizei>(idx.size());
    const auto end = static_cast<size_t>(batch.start[kCasterLod] + batch.count[kCasterLod]);
    for (auto t = static_cast<size_t>(batch.start[kCasterLod]); t + 2 < end; t += 3)
      if (verts[idx[t]].albedo_role[3] == bark && verts[idx[t + 1]].albedo_role[3] == bark &&
          verts[idx[t + 2]].albedo_role[3] == bark)
        idx.insert(idx.end(), {idx[t], idx[t + 1], idx[t + 2]});
    batch.caster_count = static_cast<GLsizei>(idx.size()) - batch.caster_start;
    batch.caster_first = batch.first_vertex[kCasterLod];
    batch.caster_last = batch.last_vertex[kCasterLod];
  }
  glGenVertexArrays(1, &batch.vao);
  glBindVertexArray(batch.vao);
  glGenBuffers(1, &batch.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, batch.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(BakedVertex)), verts.data(),
               GL_STATIC_DRAW);
  SetVertexLayout();
  glGenBuffers(1, &batch.ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, batch.ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * sizeof(std::uint32_t)), idx.data(),
               GL_STATIC_DRAW);
  glBindVertexArray(0);
  batch.bytes = verts.size() * sizeof(BakedVertex) + idx.size() * sizeof(std::uint32_t);
  resident_bytes_ += batch.bytes;
  ++resident_;
}

float MeshLayer::OpticalDepth(const Eigen::Vector2f& from, const Eigen::Vector2f& to) const {
  const Eigen::Vector2f d = to - from;
  const float length = d.norm();
  // Half a cell at a time, leaving out the camera's own surroundings and
  // the target's own cell.
  const float step = 0.5f * kBlockCell;
  float tau = 0;
  for (float t = 3.0f; t < length - kBlockCell; t += step) {
    const Eigen::Vector2f p = from + d * (t / length);
    const int i = static_cast<int>((p.x() - blocking_origin_.x()) / kBlockCell);
    const int j = static_cast<int>((p.y() - blocking_origin_.y()) / kBlockCell);
    if (i < 0 || j < 0 || i >= blocking_nx_ || j >= blocking_ny_) continue;
    tau += blocking_[static_cast<size_t>(j) * blocking_nx_ + i] * step;
    if (tau > kMaxOpticalDepth) break;
  }
  return tau;
}

void MeshLayer::Free(Batch& batch) {
  if (!batch.vao) return;
  glDeleteBuffers(1, &batch.vbo);
  glDeleteBuffers(1, &batch.ibo);
  glDeleteVertexArrays(1, &batch.vao);
  batch.vao = batch.vbo = batch.ibo = 0;
  resident_bytes_ -= batch.bytes;
  --resident_;
}

void MeshLayer::SetRobotPose(const std::optional<Eigen::Isometry3d>& X_WV, bool visible) {
  robot_visible_ = visible;
  if (X_WV && robot_mesh_.positions.empty()) robot_mesh_ = LoadMesh(BuiltinMeshDirectory() + "/rmp400.obj");
  robot_dirty_ = robot_dirty_ || X_WV.has_value() != robot_pose_.has_value() ||
                 (X_WV && !X_WV->isApprox(*robot_pose_, 0.0));
  robot_pose_ = X_WV;
}

// The robot's vertices in the world at its pose, in full sun and sky (its
// own shadow on itself is not modelled).
void MeshLayer::UploadRobot() {
  robot_dirty_ = false;
  if (!robot_pose_) return;
  const Eigen::Isometry3f X = robot_pose_->cast<float>();
  std::vector<BakedVertex> verts(robot_mesh_.positions.size());
  for (size_t v = 0; v < verts.size(); ++v) {
    const Eigen::Vector3f p = X * robot_mesh_.positions[v];
    const Eigen::Vector3f n = (X.linear() * robot_mesh_.normals[v]).normalized();
    BakedVertex& bv = verts[v];
    std::copy(p.data(), p.data() + 3, bv.pos);
    bv.normal[0] = Snorm(n.x());
    bv.normal[1] = Snorm(n.y());
    bv.normal[2] = Snorm(n.z());
    bv.normal[3] = 0;
    Light(bv, n, robot_mesh_.albedos[v], static_cast<std::uint8_t>(SurfaceRole::kPlain), 1.0f, 1.0f, 1.0f);
  }
  if (!robot_vao_) {
    glGenVertexArrays(1, &robot_vao_);
    glBindVertexArray(robot_vao_);
    glGenBuffers(1, &robot_vbo_);
    glBindBuffer(GL_ARRAY_BUFFER, robot_vbo_);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(BakedVertex)), nullptr, GL_DYNAMIC_DRAW);
    glGenBuffers(1, &robot_ibo_);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, robot_ibo_);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(robot_mesh_.indices.size() * sizeof(std::uint32_t)),
                 robot_mesh_.indices.data(), GL_STATIC_DRAW);
    SetVertexLayout();
  }
  glBindBuffer(GL_ARRAY_BUFFER, robot_vbo_);
  glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(verts.size() * sizeof(BakedVertex)), verts.data());
  glBindVertexArray(0);
}

long MeshLayer::DrawCasters(const Eigen::Matrix4f& light_view_proj, GLuint program) {
  glUseProgram(program);
  glUniformMatrix4fv(glGetUniformLocation(program, "u_vp"), 1, GL_FALSE, light_view_proj.data());
  long triangles = 0;
  for (Batch& batch : batches_) {
    if (batch.group < 3 || !gl::BoxInFrustum(light_view_proj, batch.lo, batch.hi)) continue;
    if (!batch.vao) Build(batch);
    if (batch.caster_count == 0) continue;
    glBindVertexArray(batch.vao);
    glDrawRangeElements(GL_TRIANGLES, batch.caster_first, batch.caster_last, batch.caster_count, GL_UNSIGNED_INT,
                        reinterpret_cast<void*>(static_cast<size_t>(batch.caster_start) * sizeof(std::uint32_t)));
    triangles += batch.caster_count / 3;
  }
  glBindVertexArray(0);
  return triangles;
}

std::vector<Eigen::AlignedBox3f> MeshLayer::CasterBoxes() const {
  // Per asset, the box of what it casts (a tree: the bark of the level the
  // map draws; else the whole mesh), taken about the origin whatever the yaw.
  std::vector<std::optional<Eigen::AlignedBox3f>> cast(lods_.size());
  for (size_t a = 0; a < lods_.size(); ++a) {
    if (lods_[a].empty() || group_of_[a] < 3) continue;
    const MeshData& mesh = lods_[a][std::min<size_t>(group_of_[a] == 3 ? 1 : 0, lods_[a].size() - 1)];
    Eigen::AlignedBox3f box;
    for (size_t v = 0; v < mesh.positions.size(); ++v)
      if (group_of_[a] == 4 || mesh.roles[v] == SurfaceRole::kPlain) box.extend(mesh.positions[v]);
    if (box.isEmpty()) continue;
    const float r = std::max({box.min().head<2>().cwiseAbs().maxCoeff(), box.max().head<2>().cwiseAbs().maxCoeff()});
    cast[a] = Eigen::AlignedBox3f(Eigen::Vector3f(-r, -r, box.min().z()), Eigen::Vector3f(r, r, box.max().z()));
  }
  std::vector<Eigen::AlignedBox3f> boxes;
  for (const worlds::Instance& in : world_.instances()) {
    if (!cast[in.asset]) continue;
    const Eigen::Vector3f s(in.scale.head<2>().maxCoeff(), in.scale.head<2>().maxCoeff(), in.scale.z());
    boxes.emplace_back(in.position + cast[in.asset]->min().cwiseProduct(s), in.position + cast[in.asset]->max().cwiseProduct(s));
  }
  return boxes;
}

long MeshLayer::DrawRobotCaster(const Eigen::Matrix4f& light_view_proj, GLuint program) {
  glUseProgram(program);
  glUniformMatrix4fv(glGetUniformLocation(program, "u_vp"), 1, GL_FALSE, light_view_proj.data());
  long triangles = 0;
  if (robot_dirty_) UploadRobot();
  if (robot_pose_ && robot_vao_) {
    glBindVertexArray(robot_vao_);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(robot_mesh_.indices.size()), GL_UNSIGNED_INT, nullptr);
    triangles += static_cast<long>(robot_mesh_.triangles());
  }
  glBindVertexArray(0);
  return triangles;
}

long MeshLayer::Draw(const Eigen::Matrix4f& view_proj, const MeshLighting& light, float far_m) {
  visible_.clear();
  for (size_t b = 0; b < batches_.size(); ++b) {
    Batch& batch = batches_[b];
    const Group& g = kGroups[batch.group];
    const Eigen::Vector3f nearest = light.eye.cwiseMax(batch.lo).cwiseMin(batch.hi);
    const float dist = (nearest - light.eye).norm();
    // Far behind the camera's range: give the memory back.
    if (dist > 1.5f * g.max + 20.0f) {
      Free(batch);
      continue;
    }
    // Grass ends where its clumps are as small in this view as at g.max in
    // the reference camera (a coarser view: a fisheye's faces).
    const float reach = batch.group <= 1 ? g.max / std::max(light.lod_scale, 1.0f) : g.max;
    if (dist > std::min(reach, far_m) || !gl::BoxInFrustum(view_proj, batch.lo, batch.hi)) continue;
    if (g.closed && dist > kOcclusionFrom) {
      // Lines of sight to the box's footprint corners and centre.
      const Eigen::Vector2f eye = light.eye.head<2>();
      const Eigen::Vector2f targets[5] = {{batch.lo.x(), batch.lo.y()}, {batch.hi.x(), batch.lo.y()},
                                          {batch.lo.x(), batch.hi.y()}, {batch.hi.x(), batch.hi.y()},
                                          0.5f * (batch.lo + batch.hi).head<2>()};
      bool seen = false;
      for (const auto& t : targets) seen = seen || OpticalDepth(eye, t) <= kMaxOpticalDepth;
      if (!seen) continue;
    }
    const float origin_dist = (light.eye.cwiseMax(batch.origin_lo).cwiseMin(batch.origin_hi) - light.eye).norm();
    visible_.push_back({dist, origin_dist, static_cast<int>(b)});
  }
  // Nearest first, so near leaves hide farther ones before those are shaded.
  std::sort(visible_.begin(), visible_.end(), [](const Visible& a, const Visible& c) {
    return a.dist < c.dist || (a.dist == c.dist && a.batch < c.batch);
  });
  // Each batch is drawn with the shadow variant its box needs (the
  // renderer knows where the maps' shadows can fall).
  bool ready[8] = {false, false, false, false, false, false, false, false};
  int current = -1;
  auto use_variant = [&](int variant, bool grain_per_vertex) {
    variant &= light.shadow_variant;
    if (grain_per_vertex) variant |= 4;
    if (variant == current) return;
    current = variant;
    const GLuint program = programs_[variant];
    glUseProgram(program);
    if (ready[variant]) return;
    ready[variant] = true;
    glUniformMatrix4fv(glGetUniformLocation(program, "u_view_proj"), 1, GL_FALSE, view_proj.data());
    glUniform1f(glGetUniformLocation(program, "u_exposure"), light.exposure);
    glUniform3fv(glGetUniformLocation(program, "u_eye"), 1, light.eye.data());
    glUniform3fv(glGetUniformLocation(program, "u_haze_rgb"), 1, light.haze_rgb.data());
    glUniform1f(glGetUniformLocation(program, "u_haze_dist"), light.haze_distance_m);
    glUniform1f(glGetUniformLocation(program, "u_texels_per_pixel_at_1m"), light.texels_per_pixel_at_1m);
    glUniform2fv(glGetUniformLocation(program, "u_ir"), 1, light.ir_weights.data());
    glUniform1f(glGetUniformLocation(program, "u_crown_openness"), CrownThreshold(daylight_.crown_openness));
    glUniformMatrix4fv(glGetUniformLocation(program, "u_shadow_vp"), 1, GL_FALSE, light.shadow_vp.data());
    glUniform1i(glGetUniformLocation(program, "u_shadow"), 2);
    glUniformMatrix4fv(glGetUniformLocation(program, "u_robot_shadow_vp"), 1, GL_FALSE, light.robot_shadow_vp.data());
    glUniform1i(glGetUniformLocation(program, "u_robot_shadow"), 3);
    if (light.set_headlight) light.set_headlight(program);
    glActiveTexture(GL_TEXTURE5);
    glBindTexture(GL_TEXTURE_RECTANGLE, light.noise_atlas);
    glUniform1i(glGetUniformLocation(program, "u_noise_atlas"), 5);
    glActiveTexture(GL_TEXTURE0);
  };
  long triangles = 0;
  // Closed meshes (bushes, rocks, trees) drop their back faces: half the
  // triangles never reach the rasteriser. The projection flips image rows,
  // so front faces wind clockwise on screen. Grass blades and whatever a
  // user brings are drawn two-sided.
  glFrontFace(GL_CW);
  glCullFace(GL_BACK);
  for (const auto& [dist, origin_dist, b] : visible_) {
    Batch& batch = batches_[b];
    if (!batch.vao) Build(batch);
    const Group& g = kGroups[batch.group];
    if (g.closed)
      glEnable(GL_CULL_FACE);
    else
      glDisable(GL_CULL_FACE);
    const float lod_dist = origin_dist * (batch.group == 2 || batch.group == 3 ? light.solid_lod_scale : light.lod_scale);
    const int lod = lod_dist > g.lod3 ? 3 : lod_dist > g.lod2 ? 2 : lod_dist > g.lod1 ? 1 : 0;
    // The grain per vertex where a triangle spans few pixels of it: grass
    // (its blades are a pixel or two wide; ~9 % of a field frame's
    // rasterising), bushes and rocks from their coarser meshes on, tree
    // crowns once merged into a far canopy (nearer, the grain shows a
    // crown's leaves, and a vertex's is flat across a triangle).
    const bool grain_per_vertex = batch.group <= 1 || (batch.group == 2 && lod >= 2) || (batch.group == 3 && lod >= 3);
    use_variant(light.shadow_variant_of ? light.shadow_variant_of(batch.lo, batch.hi) : 3, grain_per_vertex);
    glBindVertexArray(batch.vao);
    GLsizei start = batch.start[lod], count = batch.count[lod];
    GLuint first = batch.first_vertex[lod];
    // Beyond kCanopyOnly a dense stand's far canopy goes without its trunks
    // (a few pixels wide there, behind haze and each other; a lone tree in
    // a field keeps its trunk): its 20 triangles and 12 vertices come last.
    if (lod == 3 && lod_dist > kCanopyOnly && count >= 60 && batch.instances.size() >= 3) {
      start += count - 60;
      count = 60;
      first = batch.last_vertex[lod] - 11;
    }
    // The vertex range spares the driver a scan of the indices for it.
    glDrawRangeElements(GL_TRIANGLES, first, batch.last_vertex[lod], count, GL_UNSIGNED_INT,
                        reinterpret_cast<void*>(static_cast<size_t>(start) * sizeof(std::uint32_t)));
    triangles += count / 3;
  }
  if (robot_dirty_) UploadRobot();
  if (robot_pose_ && robot_vao_ && robot_visible_) {
    // Closed boxes and cylinders: back faces culled.
    use_variant(3, false);
    glEnable(GL_CULL_FACE);
    glBindVertexArray(robot_vao_);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(robot_mesh_.indices.size()), GL_UNSIGNED_INT, nullptr);
    triangles += static_cast<long>(robot_mesh_.triangles());
  }
  glBindVertexArray(0);
  glDisable(GL_CULL_FACE);
  glFrontFace(GL_CCW);
  return triangles;
}

}  // namespace trail::render
