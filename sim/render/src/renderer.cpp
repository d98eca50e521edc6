#include "trail/render/renderer.hpp"

#include "gl_program.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "trail/render/gl_context.hpp"
#include "mesh_layer.hpp"

namespace trail::render {
namespace {

constexpr int kTileCells = 32;                  // cells per tile side
constexpr int kTileVerts = kTileCells + 1;      // vertices per tile side
constexpr int kGridVerts = kTileVerts * kTileVerts;
constexpr int kLevels = 6;                      // strides 1, 2, 4, 8, 16, 32
constexpr float kFullDetailRange = 3.5f;        // m; each level doubles it
constexpr int kNoiseSize = 256;                 // texels per side of the noise texture
constexpr int kNoiseLevels = 9;                 // its mip levels 0..8 (256 .. 1 texels a side)
// The levels' atlas (MakeNoiseAtlas): level k is a block of n + 2 rows and
// columns (n = 256 >> k: the level and a wrapped texel on each side),
// stacked from row AtlasRow(k).
constexpr int AtlasRow(int level) { return 2 * kNoiseSize - 2 * (kNoiseSize >> level) + 2 * level; }
constexpr int kAtlasWidth = kNoiseSize + 2;
constexpr int kAtlasHeight = AtlasRow(kNoiseLevels - 1) + 3;
// grain_at() in GLSL assumes this layout: each block right after the one
// before, and the last one (a single texel framed) ending the atlas.
constexpr bool AtlasBlocksAbut() {
  for (int k = 0; k + 1 < kNoiseLevels; ++k)
    if (AtlasRow(k + 1) != AtlasRow(k) + (kNoiseSize >> k) + 2) return false;
  return AtlasRow(0) == 0 && (kNoiseSize >> (kNoiseLevels - 1)) == 1;
}
static_assert(AtlasBlocksAbut(), "the noise atlas's blocks must abut, level 0 first and the last 1 x 1");
constexpr float kSkirtDepth = 0.5f;             // hides cracks between levels (m)
constexpr double kTrailFieldRadius = 6.0;       // m
// The border per fragment where a triangle's corners all lie this near the
// centreline (m): 5 m, so that the 2-8 m cells of far terrain that straddle
// the border are exact too (at 2.5 m their per-vertex border showed the far
// trail as steps). It costs nothing: llvmpipe runs both sides of the
// shader's branch. Within kTrailFieldRadius: s and the offset hold at every
// corner.
constexpr float kExactRange = 5.0f;
constexpr int kEdgeTextureWidth = 4096;         // texels per row of the border texture (2^12)
constexpr int kCoarse = 4;                      // fine tiles per coarse tile side
constexpr int kCovered = 1000;                  // level_of: drawn by the other tile set
constexpr float kFreeTilesBeyond = 90.0f;       // m: fine tiles of coarse tiles this far are freed

// Everything that varies slowly over the ground is computed per vertex: the
// irradiance, the haze, the coarse albedo patches and the section albedos, so
// the fragment shader only decides tread or not and adds the fine grain.
// Colours leave the vertex shader already sRGB-encoded with the haze: the
// grain's relative amplitude x on linear radiance r under haze h becomes
// about x r / (2.2 (r + h)) on the encoded value (the curve's slope in log
// terms), which saves three square roots per fragment.
const char* kTerrainVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_trail;
layout(location = 3) in vec3 a_patch;
layout(location = 4) in vec3 a_tread;
layout(location = 5) in vec3 a_border;
layout(location = 6) in float a_exact;
layout(location = 7) in vec3 a_surface;  // water cover (0..1), the tread's stones share and grain amplitude
layout(location = 8) in vec3 a_light;  // sun and sky visibility (static: cast once per vertex);
                                       // z: the sun's without what the shadow map holds
uniform mat4 u_view_proj;
uniform vec3 u_sky_reflect;
uniform vec3 u_sun_dir;
uniform vec3 u_sun_rgb;
uniform float u_exposure;
uniform float u_contrast;
uniform vec3 u_eye;
uniform vec3 u_haze_rgb;
uniform float u_haze_dist;
uniform float u_texels_per_pixel_at_1m;  // noise texels (at 1 cycle/m) per pixel, 1 m away
uniform float u_grain_cycles_per_m;
uniform vec2 u_ir;  // weights of the direct sun and of the sky in the near-infrared irradiance
// Scalars ride in the spare lanes of wider varyings: llvmpipe sets up and
// interpolates each varying as four lanes, per triangle and per pixel
// (packing these two cut a fisheye view's work by 4 %, bit-identical).
out vec4 v_uv;  // xy: the grain's texture position; z: its mip level; w: 1 where all three vertices are near the trail
out vec4 v_ir;  // near-infrared irradiance (1: clear noon sun on a facing surface), sun's part and sky's part;
                // z: the factor on the colour where the sun is shadowed (shadow_coords); w: the tread's stones share
@SHADOW_VS@
out vec4 v_tread;   // sRGB of the tread here with haze; w: the grain's gain
out vec4 v_border;  // the same for the ground beside it
out vec4 v_trail;
@TO_SRGB@
@HEADLIGHT@
@SKY_LIGHT@
// Encoded colour and grain gain of linear radiance r under haze h.
vec4 encode(vec3 r, vec3 h, float amplitude) {
  float share = dot(r, vec3(1.0)) / max(dot(r + h, vec3(1.0)), 1e-6);
  return vec4(to_srgb(r + h), amplitude * share / 2.2);
}
void main() {
  v_uv.xy = a_pos.xy * u_grain_cycles_per_m;
  v_trail = a_trail;
  v_uv.w = a_exact;
  vec3 n = normalize(a_normal);
  float sun_t = sun_transmittance(a_pos, a_light.x, a_light.z);
  vec3 irradiance = (u_sun_rgb * max(dot(n, u_sun_dir), 0.0) * sun_t + sky_light(a_light.y) * (0.6 + 0.4 * n.z) * a_light.y +
                     headlight(a_pos, n)) *
                    u_exposure;
  v_ir = vec4(u_ir * vec2(max(dot(n, u_sun_dir), 0.0) * sun_t, (0.6 + 0.4 * n.z) * a_light.y), 0.0, a_surface.y);
#ifdef ANY_SHADOW
  v_ir.z = shadow_coords(a_pos, dot(u_sun_rgb, vec3(0.2126, 0.7152, 0.0722)) * max(dot(n, u_sun_dir), 0.0) * sun_t,
                         dot(u_sky_rgb, vec3(0.2126, 0.7152, 0.0722)) * (0.6 + 0.4 * n.z) * a_light.y);
#endif
  float dist = length(a_pos - u_eye);
  float haze = exp(-dist / u_haze_dist);
  vec3 haze_rgb = (1.0 - haze) * u_haze_rgb;
  vec3 tread = a_tread * (1.0 + 0.7 * u_contrast * a_patch.r) * irradiance * haze;
  // Standing water mirrors the sky, more at grazing angles (Schlick's
  // Fresnel term for water, 2 % head-on).
  if (a_surface.x > 0.0) {
    float cos_view = abs(dot(n, (u_eye - a_pos) / max(dist, 1e-3)));
    float fresnel = 0.02 + 0.98 * pow(1.0 - cos_view, 5.0);
    tread += a_surface.x * fresnel * u_sky_reflect * haze;
  }
  vec3 border = a_border * (1.0 + 0.8 * u_contrast * a_patch.g);
  border.r *= 1.0 + 0.5 * u_contrast * a_patch.b;
  v_tread = encode(tread, haze_rgb, a_surface.z * u_contrast);
  v_border = encode(border * irradiance * haze, haze_rgb, 1.2 * u_contrast);
  // Mip level of the noise texture from the footprint of a pixel on the
  // ground (distance, foreshortened by the grazing angle): the same choice
  // the GPU makes from screen-space derivatives (here the geometric mean of
  // the along- and across-view footprints), without their cost.
  float grazing = max(abs(dot(n, (u_eye - a_pos) / max(dist, 1e-3))), 0.15);
  float footprint = u_texels_per_pixel_at_1m * dist / sqrt(grazing);
  v_uv.z = log2(max(footprint * u_grain_cycles_per_m, 1e-6));
  gl_Position = u_view_proj * vec4(a_pos, 1.0);
}
)";

// The fine grain comes from a tileable value-noise texture (made once on the
// CPU from a fixed hash, so every run sees the same ground), mipmapped so
// that detail finer than a pixel fades instead of aliasing.
const char* kTerrainFs = R"(#version 330 core
in vec4 v_uv;
in vec4 v_tread;
in vec4 v_border;
in vec4 v_trail;   // edge distance, s, signed lateral offset, distance beyond an end (m)
in vec4 v_ir;
@SHADOW_FS@
uniform sampler2D u_edges;  // left and right border distances per centreline sample, over u_edge_scale
uniform float u_edge_scale;
uniform float u_spacing;
uniform int u_points;
uniform sampler2DRect u_noise_atlas;  // the grain's mip levels side by side (MakeNoiseAtlas)
uniform float u_contrast;
@GRAIN@
layout(location = 0) out vec4 o_color;
void main() {
  // Near the trail the border is evaluated per fragment from the lateral
  // offset and the ragged border distances at s (interpolated like
  // worlds::Trail::EdgesAt), so the tread is as fine as the world, not as
  // the mesh; farther away the per-vertex edge distance suffices.
  bool tread;
  if (v_uv.w > 0.999) {
    // Texel i holds the border distances at samples i and i + 1.
    float g = clamp(v_trail.y / u_spacing, 0.0, float(u_points - 1));
    int i = min(int(g), u_points - 2);
    vec4 ab = texelFetch(u_edges, ivec2(i & 4095, i >> 12), 0);
    vec2 e = mix(ab.xy, ab.zw, g - float(i)) * u_edge_scale;
    tread = v_trail.w <= 0.0 && (v_trail.z >= 0.0 ? v_trail.z <= e.x : -v_trail.z <= e.y);
  } else {
    tread = v_trail.x < 0.0;
  }
  vec4 fine = grain_at(u_noise_atlas, v_uv.xyz) * 2.0 - 1.0;  // ~0.4 m grain
  // The tread's grain: stones (G) or soil-like noise (B), as its material has them.
  vec3 colour = tread ? v_tread.rgb * (1.0 + v_tread.w * mix(fine.b, fine.g, v_ir.w)) : v_border.rgb * (1.0 + v_border.w * fine.r);
#ifdef ANY_SHADOW
  float vis = shadow_visible();
  colour = shadowed(colour, v_ir.z, vis);
  float ir = v_ir.x * vis + v_ir.y;
#else
  float ir = v_ir.x + v_ir.y;
#endif
  // Alpha: the trail mask in its top bit, the near-infrared irradiance in
  // the other seven (what washes out a Kinect's pattern).
  o_color = vec4(colour, ((tread ? 128.0 : 0.0) + floor(clamp(ir, 0.0, 1.0) * 127.0 + 0.5)) / 255.0);
}
)";

// The sun's shadow map: depth only.
const char* kDepthVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_vp;
void main() { gl_Position = u_vp * vec4(a_pos, 1.0); }
)";
const char* kDepthFs = R"(#version 330 core
layout(location = 0) out float o_depth;
void main() {
  // Slope-scaled offset: no acne on the casters' own lit faces, and little
  // enough that shadows stay attached to their feet (no peter-panning).
  float z = gl_FragCoord.z;
  o_depth = z + 1.5 * max(abs(dFdx(z)), abs(dFdy(z))) + 1.0 / 65535.0;
}
)";

// The sky depends on the direction only (the sun is fixed for a run), so
// it is baked once into a small cube map of linear radiance at exposure 1
// (kSkyBakeFs, one face per draw) and each frame looks it up (kSkyFs): on
// llvmpipe the Preetham model per pixel cost ~200 instructions, a third of
// a field frame's sky-covered pixels' time.
const char* kSkyBakeVs = R"(#version 330 core
uniform mat3 u_face;  // the face's direction of (a, b, 1), a and b in [-1, 1] across it
out vec3 v_ray;
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2)) * 2.0 - 1.0;
  v_ray = u_face * vec3(p, 1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

const char* kSkyBakeFs = R"(#version 330 core
in vec3 v_ray;
uniform vec3 u_sun_dir;
uniform vec3 u_zenith_rgb;
uniform vec3 u_horizon_rgb;
uniform vec3 u_sun_rgb;
// The Preetham sky (u_preetham = 1): Perez coefficients A..E of Y, x and y,
// the zenith's xyY over F(0, theta_sun), the sun the model sees, the
// twilight tint, cloud grey and the scale to the renderer's units.
uniform int u_preetham;
uniform float u_perez[15];
uniform vec3 u_zenith_xyY;
uniform vec3 u_model_sun;
uniform vec3 u_twilight;
uniform float u_cloud;
uniform float u_sky_scale;
layout(location = 0) out vec4 o_color;
float perez(int k, float cos_theta, float gamma) {
  return (1.0 + u_perez[k] * exp(u_perez[k + 1] / max(cos_theta, 0.01))) *
         (1.0 + u_perez[k + 2] * exp(u_perez[k + 3] * gamma) + u_perez[k + 4] * cos(gamma) * cos(gamma));
}
void main() {
  vec3 d = normalize(v_ray);
  float up = clamp(d.z, 0.0, 1.0);
  vec3 sky;
  if (u_preetham == 1) {
    float gamma = acos(clamp(dot(d, u_model_sun), -1.0, 1.0));
    float Y = u_zenith_xyY.z * perez(0, up, gamma);
    float x = u_zenith_xyY.x * perez(5, up, gamma);
    float y = u_zenith_xyY.y * perez(10, up, gamma);
    vec3 XYZ = vec3(x * Y / y, Y, (1.0 - x - y) * Y / y);
    vec3 rgb = max(mat3(3.2406, -0.9689, 0.0557, -1.5372, 1.8758, -0.2040, -0.4986, 0.0415, 1.0570) * XYZ, 0.0);
    float grey = dot(rgb, vec3(0.2126, 0.7152, 0.0722));
    sky = mix(rgb, vec3(grey), u_cloud) * u_twilight * u_sky_scale;
  } else {
    sky = mix(u_horizon_rgb, u_zenith_rgb, pow(up, 0.6));
  }
  // The glow around the sun (smooth, baked; the disc is drawn per pixel).
  float cos_sun = max(dot(d, u_sun_dir), 0.0);
  sky += u_sun_rgb * 0.25 * pow(cos_sun, 8.0);
  o_color = vec4(sky, 1.0);
}
)";

// The sky is drawn as a fan over the part of the view where it can show
// (SkyRegion: u_corners, normalised device coordinates).
const char* kSkyVs = R"(#version 330 core
uniform mat4 u_inv_view_proj;
uniform vec3 u_eye;
uniform vec2 u_corners[5];
out vec3 v_ray;
void main() {
  vec2 p = u_corners[gl_VertexID];
  vec4 far_point = u_inv_view_proj * vec4(p, 1.0, 1.0);
  v_ray = far_point.xyz / far_point.w - u_eye;
  gl_Position = vec4(p, 1.0, 1.0);
}
)";

const char* kSkyFs = R"(#version 330 core
in vec3 v_ray;
uniform samplerCube u_sky;  // linear radiance at exposure 1
uniform vec3 u_sun_dir;
uniform vec3 u_sun_rgb;     // the sun's disc, exposed
uniform float u_exposure;
layout(location = 0) out vec4 o_color;
@TO_SRGB@
void main() {
  vec3 d = normalize(v_ray);
  vec3 sky = texture(u_sky, d).rgb * u_exposure + u_sun_rgb * (4.0 * step(0.99996, dot(d, u_sun_dir)));
  o_color = vec4(to_srgb(sky), 0.0);
}
)";

// Tileable value noise in RGBA: each channel a sum of `octaves` octaves,
// lattice cells of 1/8 of the side and each next one half as wide, the
// amplitudes falling by `falloff` an octave, from a fixed hash (so every run
// sees the same ground). Values around 0.5, not yet clamped.
unsigned NoiseHash(unsigned x, unsigned y, unsigned salt) {
  unsigned h = x * 0x8da6b343u ^ y * 0xd8163841u ^ salt * 0xcb1ab31fu;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}

std::vector<double> ValueNoise(int octaves, double falloff) {
  auto lattice = [](int x, int y, unsigned salt) {
    return static_cast<double>(NoiseHash(static_cast<unsigned>(x), static_cast<unsigned>(y), salt) & 0xffffu) / 65535.0;
  };
  auto noise = [&](double x, double y, int period, unsigned salt) {
    const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
    const double tx = x - ix, ty = y - iy;
    const double ux = tx * tx * (3 - 2 * tx), uy = ty * ty * (3 - 2 * ty);
    auto v = [&](int a, int b) { return lattice(((a % period) + period) % period, ((b % period) + period) % period, salt); };
    const double a = v(ix, iy), b = v(ix + 1, iy), c = v(ix, iy + 1), d = v(ix + 1, iy + 1);
    return (a + (b - a) * ux) * (1 - uy) + (c + (d - c) * ux) * uy;
  };
  std::vector<double> value(static_cast<size_t>(kNoiseSize) * kNoiseSize * 4);
  for (int y = 0; y < kNoiseSize; ++y) {
    for (int x = 0; x < kNoiseSize; ++x) {
      for (int c = 0; c < 4; ++c) {
        double sum = 0, norm = 0, amp = 1;
        for (int o = 0, period = 8; o < octaves; ++o, period *= 2, amp *= falloff) {
          const double scale = static_cast<double>(period) / kNoiseSize;
          sum += amp * noise(x * scale, y * scale, period, static_cast<unsigned>(c * 16 + o));
          norm += amp;
        }
        value[(static_cast<size_t>(y) * kNoiseSize + x) * 4 + c] = sum / norm;
      }
    }
  }
  return value;
}

std::vector<unsigned char> Quantised(const std::vector<double>& value) {
  std::vector<unsigned char> texels(value.size());
  for (size_t i = 0; i < value.size(); ++i)
    texels[i] = static_cast<unsigned char>(std::lround(std::clamp(value[i], 0.0, 1.0) * 255));
  return texels;
}

// The coarse albedo patches' noise (sampled per vertex, one period 32 m):
// four octaves, falling by 0.55, their sum's contrast stretched around 0.5
// (a sum of octaves regresses to the mean).
std::vector<unsigned char> MakePatchNoise() {
  std::vector<double> value = ValueNoise(4, 0.55);
  for (double& v : value) v = 0.5 + 1.8 * (v - 0.5);
  return Quantised(value);
}

// The ground's fine grain (one period is 1 / kGrainCyclesPerM = 1.6 m, a
// texel 6.3 mm): six octaves, lattice cells of 20 cm down to a texel, their
// amplitudes falling by 0.8 an octave, a nearly flat spectrum as a
// photograph of soil has down to its pixels (earlier builds used the
// patches' recipe here too, four octaves down to 2.5 cm: the near tread was
// 7 times smoother than the Freiburg Forest photographs' trails at the
// finest scale and 3 times at 2-8 pixels; a test compares them). On top, G
// (the tread's) holds stones: irregular elongated blobs of 0.5-2.8 cm in
// radius along their long axis, mostly lighter than the soil,
// shaded from one side; R (the ground beside the trail, and the meshes'
// grain) holds short strokes like blades and needles seen from above; B,
// soil-like noise without stones (the tread of asphalt, leaf litter and snow:
// worlds::TextureOf), and A stay noise. The stones' and strokes' sizes and counts are a
// judgement of what such ground looks like.
std::vector<unsigned char> MakeGrainNoise() {
  std::vector<double> value = ValueNoise(6, 0.8);
  for (double& v : value) v = 0.5 + 2.0 * (v - 0.5);
  // A uniform number in [0, 1) from the k-th draw of a feature stream.
  auto uniform = [&](unsigned stream, unsigned k, unsigned what) {
    return static_cast<double>(NoiseHash(k, what, stream) >> 8) / 16777216.0;
  };
  // Adds delta * coverage(dx, dy) around (cx, cy) in channel c, wrapping.
  auto splat = [&](int c, double cx, double cy, double reach, auto coverage) {
    for (int y = static_cast<int>(std::floor(cy - reach)); y <= static_cast<int>(std::ceil(cy + reach)); ++y)
      for (int x = static_cast<int>(std::floor(cx - reach)); x <= static_cast<int>(std::ceil(cx + reach)); ++x) {
        const double add = coverage(x + 0.5 - cx, y + 0.5 - cy);
        if (add == 0.0) continue;
        const int wx = ((x % kNoiseSize) + kNoiseSize) % kNoiseSize, wy = ((y % kNoiseSize) + kNoiseSize) % kNoiseSize;
        value[(static_cast<size_t>(wy) * kNoiseSize + wx) * 4 + c] += add;
      }
  };
  // Stones in G: ~230 per m^2, radii 0.5-2.8 cm along their long axis (most
  // small), elongated, their outlines wobbling, lit from the -y side and
  // darker at the rim on the +y side (light from above and ahead of the
  // texture's frame; the sun is not known here).
  constexpr unsigned kStones = 600;
  for (unsigned k = 0; k < kStones; ++k) {
    const double cx = uniform(1, k, 0) * kNoiseSize, cy = uniform(1, k, 1) * kNoiseSize;
    const double u = uniform(1, k, 2), r = 0.8 + 3.7 * u * u;
    const double squash = 0.55 + 0.45 * uniform(1, k, 3), turn = std::numbers::pi * uniform(1, k, 4);
    const double phase2 = 2 * std::numbers::pi * uniform(1, k, 5), phase3 = 2 * std::numbers::pi * uniform(1, k, 6);
    const double delta = (uniform(1, k, 7) < 0.7 ? 1.0 : -1.0) * (0.10 + 0.22 * uniform(1, k, 8));
    const double ca = std::cos(turn), sa = std::sin(turn);
    splat(1, cx, cy, r + 1.5, [&](double dx, double dy) {
      const double a = dx * ca + dy * sa, b = (-dx * sa + dy * ca) / squash;
      const double d = std::hypot(a, b), theta = std::atan2(b, a);
      const double edge = r * (1.0 + 0.18 * std::sin(2 * theta + phase2) + 0.12 * std::sin(3 * theta + phase3));
      const double inside = std::clamp(edge + 0.5 - d, 0.0, 1.0);  // a texel of soft edge
      const double lit = 1.0 - 0.5 * std::clamp(dy / std::max(r, 1.0), -1.0, 1.0);
      const double rim = std::clamp(1.0 - std::abs(d - edge - 0.5), 0.0, 1.0) * std::clamp(dy / std::max(d, 1e-6), 0.0, 1.0);
      return delta * lit * inside - 0.12 * rim;
    });
  }
  // Strokes in R: ~900 per m^2, 3-11 texels long, a texel wide, any direction.
  constexpr unsigned kStrokes = 2300;
  for (unsigned k = 0; k < kStrokes; ++k) {
    const double cx = uniform(2, k, 0) * kNoiseSize, cy = uniform(2, k, 1) * kNoiseSize;
    const double half = 0.5 * (3.0 + 8.0 * uniform(2, k, 2)), angle = std::numbers::pi * uniform(2, k, 3);
    const double ax = std::cos(angle), ay = std::sin(angle);
    const double delta = (uniform(2, k, 4) < 0.5 ? 1.0 : -1.0) * (0.08 + 0.17 * uniform(2, k, 5));
    splat(0, cx, cy, half + 1.0, [&](double dx, double dy) {
      const double along = dx * ax + dy * ay, across = -dx * ay + dy * ax;
      const double d = std::hypot(std::max(std::abs(along) - half, 0.0), across);
      return delta * std::clamp(1.0 - d, 0.0, 1.0);
    });
  }
  return Quantised(value);
}

// The noise's mip levels for per-fragment lookups, in one 2D texture: level
// k's n x n texels (n = 256 >> k, each the 2x2 box average of level k - 1,
// as glGenerateMipmap makes them) framed by a copy of the texels that wrap
// around each edge, so that a bilinear lookup inside the frame filters as
// GL_REPEAT would; the blocks are stacked from row AtlasRow(k). A shader
// picks the level for its own footprint (the one GL_LINEAR_MIPMAP_NEAREST
// would choose; the lookup is the GLSL grain_at(), spliced at @GRAIN@).
// Why not a mipmapped texture: on llvmpipe a lookup at an explicit level
// computes every fragment's level sizes and offsets apart and gathers from
// them. Why not the levels scaled back up to full size as the layers of an
// array texture (the build before; a layer index is one offset): a far
// fragment then reads texels 2^k apart, so nearly every pixel of far
// ground misses the cache, and the nine layers (2.3 MB) did not fit in L2
// beside the framebuffer. The atlas is 0.55 MB and a level's texels are
// about a pixel apart (cachegrind, a forest run of bench/render_instructions:
// 27 M L1 read misses instead of 47 M; frames 0-13 % faster in interleaved
// series; see README). It is a rectangle texture, so
// the shader adds a block's offset in texels. The images differ from the
// layers' by at most 2 of 255 (the layers' second interpolation).
std::vector<unsigned char> MakeNoiseAtlas(const std::vector<unsigned char>& base) {
  std::vector<unsigned char> atlas(static_cast<size_t>(kAtlasWidth) * kAtlasHeight * 4, 0);
  std::vector<double> level(base.begin(), base.end());
  for (int k = 0, n = kNoiseSize; k < kNoiseLevels; ++k, n /= 2) {
    if (k > 0) {
      std::vector<double> next(static_cast<size_t>(n) * n * 4);
      const int m = 2 * n;  // the finer level's size
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
          for (int c = 0; c < 4; ++c) {
            auto at = [&](int xi, int yi) { return level[(static_cast<size_t>(yi) * m + xi) * 4 + c]; };
            next[(static_cast<size_t>(y) * n + x) * 4 + c] =
                0.25 * (at(2 * x, 2 * y) + at(2 * x + 1, 2 * y) + at(2 * x, 2 * y + 1) + at(2 * x + 1, 2 * y + 1));
          }
      level = std::move(next);
    }
    for (int by = 0; by < n + 2; ++by)
      for (int bx = 0; bx < n + 2; ++bx) {
        const int x = (bx - 1 + n) % n, y = (by - 1 + n) % n;  // the frame wraps
        for (int c = 0; c < 4; ++c)
          atlas[(static_cast<size_t>(AtlasRow(k) + by) * kAtlasWidth + bx) * 4 + c] = static_cast<unsigned char>(
              std::clamp(std::lround(level[(static_cast<size_t>(y) * n + x) * 4 + c]), 0L, 255L));
      }
  }
  return atlas;
}

// grain_at(atlas, p): the noise at texture position p.xy (1 = one period, wrapping)
// and mip level p.z (rounded as GL_LINEAR_MIPMAP_NEAREST rounds it, clamped
// to the levels), bilinear within that level's block of MakeNoiseAtlas.
const std::string& GrainSnippet() {
  static const std::string text = [] {
    const std::string size = std::to_string(kNoiseSize);
    return "vec4 grain_at(sampler2DRect atlas, vec3 p) {\n"
           "  int level = int(clamp(p.z + 0.5, 0.0, " + std::to_string(kNoiseLevels - 1) + ".0));\n"
           "  float n = float(" + size + " >> level);\n"
           "  // One texel inside the block's frame, which starts at row 2 size - 2 n + 2 level (AtlasRow).\n"
           "  return texture(atlas, fract(p.xy) * n + vec2(1.0, float(" + std::to_string(2 * kNoiseSize + 1) + " + 2 * level) - 2.0 * n));\n"
           "}\n";
  }();
  return text;
}

struct Vertex {
  float pos[3];
  float normal[3];
  float trail[4];  // edge distance (m, < 0 on the tread), arc length s (m),
                   // signed lateral offset (m), distance beyond an end (m)
  float exact;     // 1 within kExactRange of the centreline
  float patch[3];  // coarse albedo variation in [-1, 1] (~8 m patches)
  float tread[3];  // albedo of the tread and of the ground beside it at the
  float border[3]; // nearest trail section (linear RGB)
  float surface[3];  // 0..1 water cover (reflects the sky); the tread's stones share and grain amplitude
                    // (worlds::MaterialTexture)
  float light[3];  // share of the direct sun and of the sky reaching here (shade of trees, bushes, solids),
                   // and of the sun without the solids the sun's shadow map holds
};

constexpr double kPatchCyclesPerM = 0.031;  // noise texture repeats every 32 m
constexpr double kGrainCyclesPerM = 0.61;   // and every 1.6 m for the grain

// Bilinear, wrapping lookup of the noise texture at texture coordinates (u, v),
// mapped to [-1, 1]; the same lookup the GPU does at mip level 0.
std::array<float, 3> SampleNoise(const std::vector<unsigned char>& texels, double u, double v) {
  const double x = u * kNoiseSize - 0.5, y = v * kNoiseSize - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const double tx = x - fx, ty = y - fy;
  auto wrap = [](double c) {
    const long i = static_cast<long>(c) % kNoiseSize;
    return static_cast<size_t>(i < 0 ? i + kNoiseSize : i);
  };
  const size_t x0 = wrap(fx), x1 = wrap(fx + 1), y0 = wrap(fy), y1 = wrap(fy + 1);
  std::array<float, 3> out{};
  for (int c = 0; c < 3; ++c) {
    auto at = [&](size_t xi, size_t yi) { return texels[(yi * kNoiseSize + xi) * 4 + c] / 255.0; };
    const double value = (at(x0, y0) * (1 - tx) + at(x1, y0) * tx) * (1 - ty) +
                         (at(x0, y1) * (1 - tx) + at(x1, y1) * tx) * ty;
    out[c] = static_cast<float>(2 * value - 1);
  }
  return out;
}

// Index list for one tile at stride 2^level: grid triangles split along the
// (i+1, j)-(i, j+1) diagonal like the heightfield, then a skirt for each of
// the four sides (bottom, top, left, right), drawn only where the neighbour
// across that side has another level of detail (the only place a crack can
// open).
// Parts of a tile's index list: the grid's four quadrants (x, then y),
// culled one by one where a tile is near (its triangles are dense there),
// then the skirts of sides 0..3.
constexpr int kQuadrants = 4;
constexpr int kParts = kQuadrants + 4;
struct TileIndexList {
  std::vector<GLuint> idx;
  std::array<GLsizei, kParts> start{}, count{};
};

TileIndexList TileIndices(int stride) {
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

struct Tile {
  int tx{0}, ty{0};  // position in the grid of tiles
  GLuint vao{0}, vbo{0};
  Eigen::Vector3f lo, hi;  // bounding box (m)
  // The most sun that reaches a vertex past crowns and rocks (light[2]),
  // and whether a shadow-map caster's shadow can fall on the tile (-1: not
  // yet known).
  float max_unmapped_sun{1};
  mutable std::int8_t caster_shade{-1};
};

// Below this share of the sun on all of a tile (deep in a stand), a caster's
// shadow would change its pixels by less than the grain: no lookups there.
constexpr float kMinShadedSun = 0.03f;
// Cells (m) of the grid marking where the shadow-map casters' shadows can
// fall on the ground.
constexpr float kCasterShadeCell = 1.0f;

Eigen::Matrix4f ViewProjection(const Eigen::Isometry3d& X_WC, const Intrinsics& k, double n,
                               double f) {
  // OpenCV camera frame -> GL eye frame (y up, looking down -z).
  Eigen::Matrix4d cv_to_gl = Eigen::Matrix4d::Identity();
  cv_to_gl(1, 1) = -1;
  cv_to_gl(2, 2) = -1;
  const Eigen::Matrix4d view = cv_to_gl * X_WC.inverse().matrix();
  // Projection that puts pixel centre (u, v) of the pinhole model at window
  // (u + 0.5, v + 0.5), with image row 0 in the framebuffer's first row (so
  // glReadPixels returns the image top row first).
  const double w = k.width, h = k.height;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2 * k.fx / w;
  p(0, 2) = 1 - 2 * (k.cx + 0.5) / w;
  p(1, 1) = -2 * k.fy / h;
  p(1, 2) = -(2 * (k.cy + 0.5) / h - 1);
  p(2, 2) = -(f + n) / (f - n);
  p(2, 3) = -2 * f * n / (f - n);
  p(3, 2) = -1;
  return (p * view).cast<float>();
}

// Focal length (px) of the camera the level-of-detail ranges are set for.
constexpr double kReferenceFocalPx = 554.3;
// The sun's shadow map: 1024^2 16-bit texels over a 24 m square (2.3 cm
// each; 2 MB, so the lookups mostly hit the caches: from 1536^2 a forest
// frame 0.4 ms faster), centred on the eye snapped to 4 m.
constexpr int kShadowSize = 1024;
constexpr float kShadowExtent = 24.0f;
constexpr float kShadowSnap = 4.0f;
// The robot's own map: 256^2 texels over a 3 m square in the sun's view
// around it (1.2 cm each; an orthographic map needs to hold only the
// caster's outline, however long its shadow on the ground).
constexpr int kRobotShadowSize = 256;
constexpr float kRobotShadowExtent = 3.0f;
// How far (rad) the sun may turn in the robot's frame before its map is
// redrawn (1 degree: the mast's shadow tip moves ~4 cm at 25 degrees up).
constexpr double kRobotShadowTurnRad = 1.0 * 3.14159265358979 / 180.0;

}  // namespace

namespace gl {

// The sRGB encoding every shader ends with, spliced in where a shader says
// @TO_SRGB@: three square roots instead of pow (I. Taylor's fit of
// c^(1/2.4); within 0.5 % of the exact curve above 0.003).
constexpr const char* kToSrgb = R"(vec3 to_srgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  vec3 s1 = sqrt(c), s2 = sqrt(s1), s3 = sqrt(s2);
  return mix(12.92 * c, clamp(0.585122381 * s1 + 0.783140355 * s2 - 0.368262736 * s3, 0.0, 1.0),
             step(0.0031308, c));
})";

// The shadow maps' shader parts. Programs are linked in four variants
// (ShadowDefines): with the sun's map of the world's casters (SUN_SHADOW),
// with the robot's own small map (ROBOT_SHADOW), both, or neither; each
// draw uses the variant of the maps that can shade it, so ground no
// caster's shadow reaches pays nothing.
// Vertex side, spliced where a shader says @SHADOW_VS@: shadow_coords(p,
// sun, sky) sets each map's position of p and returns the factor on the
// encoded colour where the sun is shadowed (from the sun's and the sky's
// luminance on the surface; a power per vertex, not per fragment), for the
// shader to pass on in a varying with others (llvmpipe's triangle setup and
// interpolation work per four-wide varying, so scalars share one).
constexpr const char* kShadowVs = R"(#ifdef SUN_SHADOW
uniform mat4 u_shadow_vp;  // world -> the sun's map of the world's casters, [0, 1]^3
out vec3 v_shadow;
#endif
#ifdef ROBOT_SHADOW
uniform mat4 u_robot_shadow_vp;  // world -> the sun's map of the robot, [0, 1]^3
out vec3 v_robot_shadow;
#endif
// The vertex's own share of the sun: without the solids the sun's map holds
// where the map covers it (the map shades them there, sharply), with them
// beyond (a margin inside the square's edge, so no shadow falls between).
float sun_transmittance(vec3 p, float full, float unmapped) {
#ifdef SUN_SHADOW
  vec2 m = (u_shadow_vp * vec4(p, 1.0)).xy * 0.5 + 0.5;
  return all(greaterThan(m, vec2(0.02))) && all(lessThan(m, vec2(0.98))) ? unmapped : full;
#else
  return full;
#endif
}
#ifdef ANY_SHADOW
// Each map's position of p.
void shadow_positions(vec3 p) {
#ifdef SUN_SHADOW
  v_shadow = (u_shadow_vp * vec4(p, 1.0)).xyz * 0.5 + 0.5;
#endif
#ifdef ROBOT_SHADOW
  v_robot_shadow = (u_robot_shadow_vp * vec4(p, 1.0)).xyz * 0.5 + 0.5;
#endif
}
float shadow_coords(vec3 p, float sun_part, float sky_part) {
  shadow_positions(p);
  // The sky's share of the light, ~2.2 gamma for the encoded ratio.
  return pow(sky_part / max(sun_part + sky_part, 1e-6), 0.4545);
}
#endif
)";

// The lookups, spliced where a shader says @SHADOW_LOOKUP@ (after the maps'
// positions v_shadow / v_robot_shadow are declared, as outputs of a vertex
// shader or inputs of a fragment shader): shadow_visible() is the share of
// the sun still reaching the point (1 outside a map's square). One texel
// of a 16-bit map each, no filtering: on llvmpipe a percentage-closer
// filter on a depth texture cost ~1.7 ms more per 640x480 forest frame, and
// a texel (2.3 cm) is about the penumbra of a caster 2.5 m away (the sun's
// 0.53 degrees).
constexpr const char* kShadowLookup = R"(#ifdef ANY_SHADOW
float map_visible(sampler2D map, vec3 p) {
  return p.z <= texture(map, p.xy).r ? 1.0 : 0.0;  // beyond the square: the border, lit
}
#ifdef SUN_SHADOW
uniform sampler2D u_shadow;
#endif
#ifdef ROBOT_SHADOW
uniform sampler2D u_robot_shadow;
#endif
float shadow_visible() {
  float vis = 1.0;
#ifdef SUN_SHADOW
  vis = map_visible(u_shadow, v_shadow);
#endif
#ifdef ROBOT_SHADOW
  vis = min(vis, map_visible(u_robot_shadow, v_robot_shadow));
#endif
  return vis;
}
#endif
)";

// Colour with the sun's light taken away where shadowed (`shade`: the
// factor on the encoded colour without the sun, from shadow_coords; `vis`
// is 0 or 1, so the power of the linear ratio is taken per vertex); spliced
// where a shader says @SHADOWED@.
constexpr const char* kShadowed = R"(#ifdef ANY_SHADOW
vec3 shadowed(vec3 c, float shade, float vis) {
  return c * mix(shade, 1.0, vis);
}
#endif
)";

// Fragment side of a per-fragment lookup, spliced where a shader says
// @SHADOW_FS@.
constexpr const char* kShadowFs = R"(#ifdef SUN_SHADOW
in vec3 v_shadow;
#endif
#ifdef ROBOT_SHADOW
in vec3 v_robot_shadow;
#endif
@SHADOW_LOOKUP@
@SHADOWED@
)";

const char* ShadowDefines(int variant) {
  static const char* const kDefines[4] = {
      "", "#define SUN_SHADOW\n#define ANY_SHADOW\n", "#define ROBOT_SHADOW\n#define ANY_SHADOW\n",
      "#define SUN_SHADOW\n#define ROBOT_SHADOW\n#define ANY_SHADOW\n"};
  return kDefines[variant & 3];
}

// The colour of the sky's light reaching a point, spliced where a vertex
// shader says @SKY_LIGHT@: `sky` is its visibility of the sky (0.3 + 0.7 x
// the transmittance straight up, as cast per vertex or instance). What
// comes through a canopy has passed through and off leaves (u_canopy_rgb:
// the sky's luminance in the leaves' colour), the open sky's share blue.
constexpr const char* kSkyLight = R"(uniform vec3 u_sky_rgb;
uniform vec3 u_canopy_rgb;
vec3 sky_light(float sky) {
  return mix(u_canopy_rgb, u_sky_rgb, clamp((sky - 0.3) / 0.7, 0.0, 1.0));
}
)";

// The robot's headlights, per vertex, spliced where a vertex shader says
// @HEADLIGHT@: a cone with a soft edge, cosine on the surface, 1 / r^2.
// Compiled in only where a run can switch them on (HEADLIGHTS): llvmpipe
// evaluates both sides of a branch, so a run without them would pay for
// the cone per vertex (~1-2 M instructions a 640x480 frame).
constexpr const char* kHeadlight = R"(#ifndef HEADLIGHTS
vec3 headlight(vec3 p, vec3 n) { return vec3(0.0); }
#else
uniform int u_head_on;
uniform vec3 u_head_pos;
uniform vec3 u_head_dir;
uniform vec3 u_head_rgb;
uniform vec2 u_head_cone;  // cosines of the full beam's edge and of the half angle
vec3 headlight(vec3 p, vec3 n) {
  if (u_head_on == 0) return vec3(0.0);
  vec3 d = p - u_head_pos;
  float r2 = max(dot(d, d), 0.04);
  vec3 l = d * inversesqrt(r2);
  float spot = smoothstep(u_head_cone.y, u_head_cone.x, dot(l, u_head_dir));
  return u_head_rgb * (spot * max(dot(n, -l), 0.0) / r2);
}
#endif
)";

static GLuint Compile(GLenum type, const char* raw, const char* defines) {
  std::string text(raw);
  // Defines go right after the #version line.
  if (defines && *defines) text.insert(text.find('\n') + 1, defines);
  const std::pair<std::string_view, const char*> snippets[] = {
      {"@TO_SRGB@", kToSrgb},           {"@SHADOW_VS@", kShadowVs}, {"@SHADOW_FS@", kShadowFs},
      {"@SHADOW_LOOKUP@", kShadowLookup}, {"@SHADOWED@", kShadowed}, {"@SKY_LIGHT@", kSkyLight},
      {"@HEADLIGHT@", kHeadlight},      {"@GRAIN@", GrainSnippet().c_str()}};
  // In this order: a snippet may itself splice later ones.
  for (const auto& [tag, snippet] : snippets)
    for (size_t at = text.find(tag); at != std::string::npos; at = text.find(tag)) text.replace(at, tag.size(), snippet);
  const char* source = text.c_str();
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("renderer: shader compile error: ") + log);
  }
  return shader;
}

GLuint Link(const char* vs, const char* fs, const char* defines) {
  const GLuint program = glCreateProgram();
  const GLuint v = Compile(GL_VERTEX_SHADER, vs, defines), f = Compile(GL_FRAGMENT_SHADER, fs, defines);
  glAttachShader(program, v);
  glAttachShader(program, f);
  glLinkProgram(program);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("renderer: shader link error: ") + log);
  }
  return program;
}

// Gribb-Hartmann frustum planes; a box is culled when it lies wholly outside one.
bool BoxInFrustum(const Eigen::Matrix4f& m, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  const Eigen::Vector4f planes[6] = {m.row(3) + m.row(0), m.row(3) - m.row(0),
                                     m.row(3) + m.row(1), m.row(3) - m.row(1),
                                     m.row(3) + m.row(2), m.row(3) - m.row(2)};
  for (const auto& pl : planes) {
    const Eigen::Vector3f pv(pl.x() >= 0 ? hi.x() : lo.x(), pl.y() >= 0 ? hi.y() : lo.y(),
                             pl.z() >= 0 ? hi.z() : lo.z());
    if (pl.head<3>().dot(pv) + pl.w() < 0) return false;
  }
  return true;
}

}  // namespace gl

// The part of a view where the sky can show, as a convex polygon in
// normalised device coordinates (none, or 3-5 corners). Terrain at least
// `min_z` high is drawn out to `reach` (the far plane or the terrain's edge,
// whichever is nearer), so a ray from `eye` falling more steeply than
// (eye z - min_z) / reach meets ground before it gets there. The ray to a
// point p of the far plane is affine in p, so its z is too; against the
// ray's longest length over the view (at a corner) that bound is a half
// plane, which cuts the view's square. On llvmpipe every pixel the sky's
// draw covers costs a depth test even where the ground hides it (~6 M
// instructions a 640x480 forest frame).
std::vector<Eigen::Vector2f> SkyRegion(const Eigen::Matrix4f& view_proj, const Eigen::Vector3f& eye, float min_z,
                                       float reach) {
  const std::vector<Eigen::Vector2f> square = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  const float drop = std::max(eye.z() - min_z, 0.0f);
  if (!(reach > 0) || drop >= reach) return square;
  const Eigen::Matrix4f inv = view_proj.inverse();
  auto ray = [&](const Eigen::Vector2f& p) {
    const Eigen::Vector4f q = inv * Eigen::Vector4f(p.x(), p.y(), 1, 1);
    return Eigen::Vector3f(q.head<3>() / q.w() - eye);
  };
  float longest = 0;
  for (const auto& c : square) longest = std::max(longest, ray(c).norm());
  // Sky possible where ray z >= -sin(steepest) x longest (a superset of
  // ray z / |ray| >= -sin(steepest)); ray z = a x + b y + c.
  const float c = ray({0, 0}).z(), a = ray({1, 0}).z() - c, b = ray({0, 1}).z() - c;
  const float bound = drop / std::max(reach, 1e-3f) * longest;
  auto side = [&](const Eigen::Vector2f& p) { return a * p.x() + b * p.y() + c + bound; };
  std::vector<Eigen::Vector2f> out;
  for (size_t i = 0; i < square.size(); ++i) {
    const Eigen::Vector2f& p = square[i];
    const Eigen::Vector2f& q = square[(i + 1) % square.size()];
    const float sp = side(p), sq = side(q);
    if (sp >= 0) out.push_back(p);
    if ((sp >= 0) != (sq >= 0)) out.push_back(p + (q - p) * (sp / (sp - sq)));
  }
  return out.size() >= 3 ? out : std::vector<Eigen::Vector2f>{};
}

struct Renderer::Impl {
  LightSpec light;
  Eigen::Isometry3d headlight_pose{Eigen::Isometry3d::Identity()};
  bool headlight_posed{false};
  // The headlights' uniforms for the program in use.
  void SetHeadlightUniforms(GLuint program, float exposure) const;
  SkyLight sky;  // resolved once: the sun is fixed for a run
  worlds::AppearanceSpec appearance;
  GLuint terrain_programs[4]{}, sky_program{0}, sky_vao{0}, noise_atlas{0}, edge_texture{0};
  GLuint sky_cube{0};  // the sky's radiance at exposure 1 by direction
  void BakeSky();
  float trail_spacing{1};
  float edge_scale{1};  // m: the widest border distance (the edge texture's 1)
  int trail_points{0};
  GLuint ibo[kLevels]{};
  std::array<GLsizei, kParts> index_start[kLevels]{}, index_count[kLevels]{};
  // Fine tiles (kTileCells cells a side; vao 0 until built) and coarse
  // tiles (kCoarse x kCoarse fine tiles each, every kCoarse-th vertex).
  int tiles_x{0}, tiles_y{0}, coarse_x{0}, coarse_y{0};
  std::vector<Tile> tiles, coarse;
  // Per tile, this frame: its level of detail, -1 when not drawn, kCovered
  // when a coarse tile stands for it (or, for a coarse tile, when its fine
  // tiles are drawn instead).
  std::vector<int> level_of, coarse_level_of;
  struct Framebuffer {
    int width{0}, height{0}, slot{0};
    GLuint fbo{0}, color_rb{0}, depth_rb{0};
  };
  static constexpr size_t kMaxFramebuffers = 16;
  std::vector<Framebuffer> framebuffers;
  GLuint fbo{0};  // the one in use
  // The sun's shadow map: a square of kShadowExtent metres around the eye
  // (its centre snapped to kShadowSnap, so nearby views share one map),
  // re-rendered when the square or the robot moves.
  // The robot's own map covers a small square around it, moving with it.
  struct ShadowMap {
    GLuint fbo{0}, tex{0}, depth_rb{0};
    int size{0};
    Eigen::Matrix4f vp{Eigen::Matrix4f::Identity()};
    bool on{false};  // holds a caster
    void Create(int texels);
    void Free();
    void Begin(const Eigen::Vector3f& sun, const Eigen::Vector3f& target, float extent);
  };
  ShadowMap world_shadow, robot_shadow;
  // The robot's map as drawn: at this pose, with this matrix.
  Eigen::Isometry3d robot_shadow_pose{Eigen::Isometry3d::Identity()};
  Eigen::Matrix4f robot_shadow_vp0{Eigen::Matrix4f::Identity()};
  GLuint depth_program{0};
  Eigen::Vector2f shadow_centre{1e30f, 1e30f};
  std::optional<Eigen::Isometry3d> robot_pose;
  bool robot_moved{true};
  void UpdateShadowMaps(const Eigen::Vector3f& eye);
  int ShadowVariant() const { return (world_shadow.on ? 1 : 0) | (robot_shadow.on ? 2 : 0); }
  // Where the casters' shadows can fall: a grid over the terrain (1 where
  // one can), from the casters' boxes swept down the sun's rays.
  std::vector<std::uint8_t> caster_shade;
  Eigen::Vector2f caster_shade_origin{0, 0};
  int caster_shade_nx{0}, caster_shade_ny{0};
  void BuildCasterShade();
  bool CasterShadeIn(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) const;
  bool CasterShadeReaches(const Tile& tile) const;
  // The ground the robot's shadow can cover now (its box swept down the
  // sun's rays), empty when it casts none.
  Eigen::AlignedBox2f RobotShadeBox() const;
  cv::Mat rgba, alpha;  // read-back buffers, reused frame to frame
  struct Visible {
    float dist;
    const Tile* tile;
    bool is_coarse;
  };
  std::vector<Visible> visible;
  // What fine tiles are built from.
  const worlds::World* world_{nullptr};
  float terrain_min_z{0};  // the lowest heightfield vertex (m)
  std::vector<unsigned char> noise_;
  worlds::World::TrailField field_;
  std::vector<float> arc_length_;

  std::unique_ptr<MeshLayer> meshes;
  bool winter{false};
  Eigen::Vector3d sun_dir_{0, 0, 1};

  void BuildTiles(const worlds::World& world, std::vector<unsigned char> noise);
  // Light through a canopy: the sky's luminance in the colour of sunlit
  // leaves seen from below (yellow-green; in winter the dry brown of beech
  // leaves and bark), luminance 1.
  Eigen::Vector3f CanopyRgb() const {
    const Eigen::Vector3f leaves = winter ? Eigen::Vector3f(1.05f, 1.0f, 0.92f) : Eigen::Vector3f(0.92f, 1.05f, 0.8f);
    const Eigen::Vector3f lum(0.2126f, 0.7152f, 0.0722f);
    return sky.ambient_rgb.cast<float>().dot(lum) * leaves / leaves.dot(lum);
  }
  Vertex VertexAt(int i, int j) const;
  Tile MakeTile(int ti, int tj, int step) const;
  static void FreeTile(Tile& tile);
  void EnsureFramebuffer(int w, int h, int slot = 0);
};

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
  Eigen::Vector3d tread = world.TreadAlbedoAt(s);
  const worlds::MaterialTexture texture = world.TreadTextureAt(s);
  v.surface[1] = static_cast<float>(texture.stones);
  v.surface[2] = static_cast<float>(texture.amplitude);
  const Eigen::Vector3d border = world.BorderAlbedoAt(s);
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

void Renderer::Impl::EnsureFramebuffer(int w, int h, int slot) {
  // One framebuffer per size in use (a camera's, a fisheye's faces, a
  // Kinect's), each exactly its views' size: clears and the rasteriser's
  // bins cover only what is drawn; views of one size drawn together (a
  // batch) take one slot each. Beyond kMaxFramebuffers the oldest goes (a
  // rig has at most thirteen: a fisheye pair's ten face crops, camera, two
  // Kinects).
  for (const Framebuffer& f : framebuffers)
    if (f.width == w && f.height == h && f.slot == slot) {
      fbo = f.fbo;
      return;
    }
  if (framebuffers.size() >= kMaxFramebuffers) {
    const Framebuffer& old = framebuffers.front();
    glDeleteFramebuffers(1, &old.fbo);
    glDeleteRenderbuffers(1, &old.color_rb);
    glDeleteRenderbuffers(1, &old.depth_rb);
    framebuffers.erase(framebuffers.begin());
  }
  Framebuffer f;
  f.width = w;
  f.height = h;
  f.slot = slot;
  glGenFramebuffers(1, &f.fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, f.fbo);
  glGenRenderbuffers(1, &f.color_rb);
  glBindRenderbuffer(GL_RENDERBUFFER, f.color_rb);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, f.color_rb);
  glGenRenderbuffers(1, &f.depth_rb);
  glBindRenderbuffer(GL_RENDERBUFFER, f.depth_rb);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, f.depth_rb);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("renderer: framebuffer incomplete");
  framebuffers.push_back(f);
  fbo = f.fbo;
}

void Renderer::Impl::BakeSky() {
  // 64 texels per 90 degrees: the model varies over tens of degrees (the
  // sun's glow too); its disc is drawn per pixel.
  constexpr int kFace = 64;
  glGenTextures(1, &sky_cube);
  glBindTexture(GL_TEXTURE_CUBE_MAP, sky_cube);
  for (int f = 0; f < 6; ++f)
    glTexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, GL_RGBA16F, kFace, kFace, 0, GL_RGBA, GL_FLOAT, nullptr);
  glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
    glTexParameteri(GL_TEXTURE_CUBE_MAP, wrap, GL_CLAMP_TO_EDGE);
  glEnable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
  const GLuint program = gl::Link(kSkyBakeVs, kSkyBakeFs);
  glUseProgram(program);
  const SkyLight& sl = sky;
  auto set3 = [program](const char* name, const Eigen::Vector3d& v) {
    const Eigen::Vector3f f = v.cast<float>();
    glUniform3fv(glGetUniformLocation(program, name), 1, f.data());
  };
  set3("u_sun_dir", sl.sun_dir);
  set3("u_zenith_rgb", sl.zenith_rgb);
  set3("u_horizon_rgb", sl.horizon_rgb);
  set3("u_sun_rgb", sl.sun_rgb);
  glUniform1i(glGetUniformLocation(program, "u_preetham"), sl.preetham ? 1 : 0);
  if (sl.preetham) {
    float perez[15];
    for (int i = 0; i < 5; ++i) {
      perez[i] = static_cast<float>(sl.perez_Y[static_cast<size_t>(i)]);
      perez[5 + i] = static_cast<float>(sl.perez_x[static_cast<size_t>(i)]);
      perez[10 + i] = static_cast<float>(sl.perez_y[static_cast<size_t>(i)]);
    }
    glUniform1fv(glGetUniformLocation(program, "u_perez"), 15, perez);
    set3("u_zenith_xyY", sl.zenith_xyY);
    // Below the horizon the model breaks down: it sees the sun just above.
    Eigen::Vector3d model_sun = sl.sun_dir;
    if (model_sun.z() < 0.02)
      model_sun = Eigen::Vector3d(model_sun.x(), model_sun.y(), 0.0).normalized() * std::sqrt(1 - 0.02 * 0.02) +
                  Eigen::Vector3d(0, 0, 0.02);
    set3("u_model_sun", model_sun);
    set3("u_twilight", sl.twilight_rgb);
    glUniform1f(glGetUniformLocation(program, "u_cloud"), static_cast<float>(sl.cloud));
    glUniform1f(glGetUniformLocation(program, "u_sky_scale"), static_cast<float>(sl.sky_scale));
  }
  // Each face's direction of (a, b, 1), with a and b the window's x and y
  // across it in [-1, 1] (OpenGL's cube map layout: +X, -X, +Y, -Y, +Z, -Z).
  const float faces[6][9] = {{0, 0, -1, 0, -1, 0, 1, 0, 0},  {0, 0, 1, 0, -1, 0, -1, 0, 0},
                             {1, 0, 0, 0, 0, 1, 0, 1, 0},    {1, 0, 0, 0, 0, -1, 0, -1, 0},
                             {1, 0, 0, 0, -1, 0, 0, 0, 1},   {-1, 0, 0, 0, -1, 0, 0, 0, -1}};
  GLuint fb = 0;
  glGenFramebuffers(1, &fb);
  glBindFramebuffer(GL_FRAMEBUFFER, fb);
  glViewport(0, 0, kFace, kFace);
  glDisable(GL_DEPTH_TEST);
  glBindVertexArray(sky_vao);
  for (int f = 0; f < 6; ++f) {
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, sky_cube, 0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("renderer: sky cube framebuffer incomplete");
    glUniformMatrix3fv(glGetUniformLocation(program, "u_face"), 1, GL_FALSE, faces[f]);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  glBindVertexArray(0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDeleteFramebuffers(1, &fb);
  glDeleteProgram(program);
  glEnable(GL_DEPTH_TEST);
}

Renderer::Renderer(const worlds::World& world, const LightSpec& light)
    : context_(std::make_unique<GlContext>()), impl_(std::make_unique<Impl>()) {
  light.Validate();
  impl_->light = light;
  impl_->sky = ResolveLight(light);
  impl_->appearance = world.spec().appearance;
  const bool headlights = light.headlights && light.headlight_intensity > 0;
  for (int v = 0; v < 4; ++v)
    impl_->terrain_programs[v] = gl::Link(
        kTerrainVs, kTerrainFs, (std::string(gl::ShadowDefines(v)) + (headlights ? "#define HEADLIGHTS\n" : "")).c_str());
  impl_->sky_program = gl::Link(kSkyVs, kSkyFs);
  glGenVertexArrays(1, &impl_->sky_vao);
  impl_->BakeSky();
  {
    const std::vector<unsigned char> atlas = MakeNoiseAtlas(MakeGrainNoise());
    glGenTextures(1, &impl_->noise_atlas);
    glBindTexture(GL_TEXTURE_RECTANGLE, impl_->noise_atlas);
    glTexImage2D(GL_TEXTURE_RECTANGLE, 0, GL_RGBA8, kAtlasWidth, kAtlasHeight, 0, GL_RGBA, GL_UNSIGNED_BYTE, atlas.data());
    glTexParameteri(GL_TEXTURE_RECTANGLE, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_RECTANGLE, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_RECTANGLE, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_RECTANGLE, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glBindTexture(GL_TEXTURE_RECTANGLE, 0);
  }
  // The trail's ragged border distances: texel i holds (left, right) at
  // sample i and at sample i + 1, so one fetch serves a fragment. In 8 bits
  // of the widest distance (3 mm steps for a 0.85 m half width): on
  // llvmpipe the fetch of four floats cost ~2 M instructions more a 640x480
  // frame.
  {
    const auto& trail = world.trail();
    const int n = static_cast<int>(trail.points().size());
    const int rows = (n + kEdgeTextureWidth - 1) / kEdgeTextureWidth;
    std::vector<std::array<double, 4>> samples(static_cast<size_t>(n));
    double widest = 1e-3;
    for (int i = 0; i < n; ++i) {
      const auto [left, right] = trail.EdgesAt(i * trail.spacing());
      const auto [left1, right1] = trail.EdgesAt(std::min(i + 1, n - 1) * trail.spacing());
      samples[static_cast<size_t>(i)] = {left, right, left1, right1};
      widest = std::max({widest, left, right});
    }
    impl_->edge_scale = static_cast<float>(widest);
    std::vector<std::uint8_t> edges(static_cast<size_t>(rows) * kEdgeTextureWidth * 4, 0);
    for (size_t i = 0; i < samples.size(); ++i)
      for (int c = 0; c < 4; ++c)
        edges[4 * i + static_cast<size_t>(c)] =
            static_cast<std::uint8_t>(std::lround(std::clamp(samples[i][static_cast<size_t>(c)] / widest, 0.0, 1.0) * 255.0));
    glGenTextures(1, &impl_->edge_texture);
    glBindTexture(GL_TEXTURE_2D, impl_->edge_texture);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, kEdgeTextureWidth, rows, 0, GL_RGBA, GL_UNSIGNED_BYTE, edges.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    impl_->trail_spacing = static_cast<float>(trail.spacing());
    impl_->trail_points = n;
  }
  for (int level = 0; level < kLevels; ++level) {
    const TileIndexList list = TileIndices(1 << level);
    const std::vector<GLuint>& idx = list.idx;
    glGenBuffers(1, &impl_->ibo[level]);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, impl_->ibo[level]);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * sizeof(GLuint)),
                 idx.data(), GL_STATIC_DRAW);
    impl_->index_start[level] = list.start;
    impl_->index_count[level] = list.count;
  }
  impl_->sun_dir_ = light.SunDirection();
  impl_->BuildTiles(world, MakePatchNoise());  // keeps the patches' noise for fine tiles
  impl_->winter = world.spec().season == worlds::Season::kWinter;
  MeshDaylight daylight;
  daylight.sun_dir = impl_->sky.sun_dir.cast<float>();
  daylight.sun_rgb = impl_->sky.sun_rgb.cast<float>();
  daylight.sky_rgb = impl_->sky.ambient_rgb.cast<float>();
  daylight.canopy_rgb = impl_->CanopyRgb();
  daylight.winter = impl_->winter;
  daylight.headlights = headlights;
  impl_->meshes = std::make_unique<MeshLayer>(world, impl_->sun_dir_, daylight);
  impl_->BuildCasterShade();
}

Renderer::~Renderer() {
  if (!impl_) return;
  context_->MakeCurrent();
  for (auto& t : impl_->tiles) Impl::FreeTile(t);
  for (auto& t : impl_->coarse) Impl::FreeTile(t);
  glDeleteBuffers(kLevels, impl_->ibo);
  glDeleteVertexArrays(1, &impl_->sky_vao);
  glDeleteTextures(1, &impl_->noise_atlas);
  glDeleteTextures(1, &impl_->edge_texture);
  impl_->meshes.reset();
  for (GLuint p : impl_->terrain_programs) glDeleteProgram(p);
  impl_->world_shadow.Free();
  impl_->robot_shadow.Free();
  if (impl_->depth_program) glDeleteProgram(impl_->depth_program);
  glDeleteProgram(impl_->sky_program);
  glDeleteTextures(1, &impl_->sky_cube);
  for (const Impl::Framebuffer& f : impl_->framebuffers) {
    glDeleteFramebuffers(1, &f.fbo);
    glDeleteRenderbuffers(1, &f.color_rb);
    glDeleteRenderbuffers(1, &f.depth_rb);
  }
}

std::string Renderer::GlVersion() const { return context_->Version(); }

void Renderer::SetHeadlightPose(const Eigen::Isometry3d& X_WV) {
  impl_->headlight_pose = X_WV;
  impl_->headlight_posed = true;
}

void Renderer::Impl::SetHeadlightUniforms(GLuint program, float exposure) const {
  (void)exposure;
  const bool on = light.headlights && headlight_posed && light.headlight_intensity > 0;
  glUniform1i(glGetUniformLocation(program, "u_head_on"), on ? 1 : 0);
  if (!on) return;
  const double pitch = light.headlight_pitch_deg * std::numbers::pi / 180.0;
  const Eigen::Vector3f pos = (headlight_pose * light.headlight_position_m).cast<float>();
  const Eigen::Vector3f dir = (headlight_pose.linear() * Eigen::Vector3d(std::cos(pitch), 0, -std::sin(pitch))).cast<float>();
  // Warm white LEDs.
  const Eigen::Vector3f rgb = Eigen::Vector3f(1.0f, 0.95f, 0.85f) * static_cast<float>(light.headlight_intensity);
  const float half = static_cast<float>(light.headlight_half_angle_deg * std::numbers::pi / 180.0);
  const Eigen::Vector2f cone(std::cos(0.5f * half), std::cos(half));
  glUniform3fv(glGetUniformLocation(program, "u_head_pos"), 1, pos.data());
  glUniform3fv(glGetUniformLocation(program, "u_head_dir"), 1, dir.data());
  glUniform3fv(glGetUniformLocation(program, "u_head_rgb"), 1, rgb.data());
  glUniform2fv(glGetUniformLocation(program, "u_head_cone"), 1, cone.data());
}

void Renderer::SetRobotPose(const std::optional<Eigen::Isometry3d>& X_WV, bool visible) {
  impl_->meshes->SetRobotPose(X_WV, visible);
  Impl& m = *impl_;
  const bool same = X_WV.has_value() == m.robot_pose.has_value() && (!X_WV || X_WV->isApprox(*m.robot_pose, 0.0));
  m.robot_moved = m.robot_moved || !same;
  m.robot_pose = X_WV;
}

// A float texture of depths (what llvmpipe samples fastest), the framebuffer
// drawing it (with a depth buffer of its own), and its matrix; shaders
// compare against its texels themselves. Beyond its edge it reads 1: lit.
void Renderer::Impl::ShadowMap::Create(int texels) {
  size = texels;
  glGenTextures(1, &tex);
  glBindTexture(GL_TEXTURE_2D, tex);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R16, size, size, 0, GL_RED, GL_UNSIGNED_SHORT, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
  const float lit[4] = {1, 1, 1, 1};
  glTexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, lit);
  glGenRenderbuffers(1, &depth_rb);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_rb);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, size, size);
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("renderer: shadow framebuffer incomplete");
}

void Renderer::Impl::ShadowMap::Free() {
  if (!fbo) return;
  glDeleteFramebuffers(1, &fbo);
  glDeleteTextures(1, &tex);
  glDeleteRenderbuffers(1, &depth_rb);
  fbo = tex = depth_rb = 0;
}

// An orthographic view down the sun's rays (unit `s`, towards the sun) onto
// a square `extent` metres a side around `target`; binds the map's
// framebuffer, cleared, with the casters' slope-scaled offset set.
void Renderer::Impl::ShadowMap::Begin(const Eigen::Vector3f& s, const Eigen::Vector3f& target, float extent) {
  const Eigen::Vector3f fwd = -s;
  const Eigen::Vector3f right = (std::abs(fwd.z()) > 0.99f ? Eigen::Vector3f::UnitX() : fwd.cross(Eigen::Vector3f::UnitZ())).normalized();
  const Eigen::Vector3f up = right.cross(fwd);
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();
  view.block<1, 3>(0, 0) = right.transpose();
  view.block<1, 3>(1, 0) = up.transpose();
  view.block<1, 3>(2, 0) = -fwd.transpose();
  const Eigen::Vector3f from = target + 80.0f * s;
  view.block<3, 1>(0, 3) = -view.block<3, 3>(0, 0) * from;
  const float near_z = 1.0f, far_z = 200.0f;
  Eigen::Matrix4f proj = Eigen::Matrix4f::Identity();
  proj(0, 0) = proj(1, 1) = 2.0f / extent;
  proj(2, 2) = -2.0f / (far_z - near_z);
  proj(2, 3) = -(far_z + near_z) / (far_z - near_z);
  vp = proj * view;
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glViewport(0, 0, size, size);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glClearColor(1, 1, 1, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_CULL_FACE);
}

// The ground box a box's shadow covers: its footprint swept along the sun's
// ground track by its height over tan(elevation) (at most 60 m).
Eigen::AlignedBox2f ShadeOf(const Eigen::AlignedBox3f& box, const Eigen::Vector3f& sun) {
  Eigen::AlignedBox2f shade(box.min().head<2>(), box.max().head<2>());
  const float horizontal = sun.head<2>().norm();
  if (horizontal < 1e-4f) return shade;
  const float reach = std::min(60.0f, (box.max().z() - box.min().z()) * horizontal / std::max(sun.z(), 1e-3f));
  const Eigen::Vector2f d = -sun.head<2>() / horizontal * reach;
  shade.extend(Eigen::Vector2f(box.min().head<2>() + d));
  shade.extend(Eigen::Vector2f(box.max().head<2>() + d));
  return shade;
}

void Renderer::Impl::BuildCasterShade() {
  const auto& hf = world_->terrain();
  caster_shade_origin = hf.origin().cast<float>();
  caster_shade_nx = static_cast<int>((hf.nx() - 1) * hf.cell() / kCasterShadeCell) + 1;
  caster_shade_ny = static_cast<int>((hf.ny() - 1) * hf.cell() / kCasterShadeCell) + 1;
  caster_shade.assign(static_cast<size_t>(caster_shade_nx) * caster_shade_ny, 0);
  const Eigen::Vector3f s = sun_dir_.cast<float>();
  if (s.z() <= 0.02f) return;
  auto cell = [](float v, float origin, int n) {
    return std::clamp(static_cast<int>((v - origin) / kCasterShadeCell), 0, n - 1);
  };
  for (const Eigen::AlignedBox3f& box : meshes->CasterBoxes()) {
    const Eigen::AlignedBox2f shade = ShadeOf(box, s);
    const int i0 = cell(shade.min().x(), caster_shade_origin.x(), caster_shade_nx);
    const int i1 = cell(shade.max().x(), caster_shade_origin.x(), caster_shade_nx);
    const int j0 = cell(shade.min().y(), caster_shade_origin.y(), caster_shade_ny);
    const int j1 = cell(shade.max().y(), caster_shade_origin.y(), caster_shade_ny);
    for (int j = j0; j <= j1; ++j)
      std::fill_n(caster_shade.begin() + static_cast<long>(j) * caster_shade_nx + i0, i1 - i0 + 1, std::uint8_t{1});
  }
}

bool Renderer::Impl::CasterShadeIn(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) const {
  auto cell = [](float v, float origin, int n) {
    return std::clamp(static_cast<int>((v - origin) / kCasterShadeCell), 0, n - 1);
  };
  const int i0 = cell(lo.x(), caster_shade_origin.x(), caster_shade_nx);
  const int i1 = cell(hi.x(), caster_shade_origin.x(), caster_shade_nx);
  const int j0 = cell(lo.y(), caster_shade_origin.y(), caster_shade_ny);
  const int j1 = cell(hi.y(), caster_shade_origin.y(), caster_shade_ny);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i)
      if (caster_shade[static_cast<size_t>(j) * caster_shade_nx + i]) return true;
  return false;
}

bool Renderer::Impl::CasterShadeReaches(const Tile& tile) const {
  if (tile.caster_shade < 0) tile.caster_shade = CasterShadeIn(tile.lo, tile.hi) ? 1 : 0;
  return tile.caster_shade == 1;
}

Eigen::AlignedBox2f Renderer::Impl::RobotShadeBox() const {
  const auto& pose = meshes->robot_pose();
  if (!pose || !robot_shadow.on) return Eigen::AlignedBox2f();  // empty
  const Eigen::AlignedBox3f local = meshes->robot_bounds();
  const Eigen::Isometry3f X = pose->cast<float>();
  Eigen::AlignedBox3f box;
  for (int c = 0; c < 8; ++c) box.extend(Eigen::Vector3f(X * local.corner(static_cast<Eigen::AlignedBox3f::CornerType>(c))));
  // From a little below its wheels (the ground may fall away beside it).
  box.min().z() -= 0.5f;
  Eigen::AlignedBox2f shade = ShadeOf(box, sun_dir_.cast<float>());
  shade.min().array() -= 0.5f;
  shade.max().array() += 0.5f;
  return shade;
}

// The sun's maps for a view from `eye`: the world's casters over the square
// around the eye (redrawn when the square moves), and the robot over a small
// square around it (moved with it, redrawn when it has turned: a separate
// pass costs llvmpipe ~0.7 ms, and redrawing the big map for it per frame
// would double a frame's cost).
void Renderer::Impl::UpdateShadowMaps(const Eigen::Vector3f& eye) {
  const Eigen::Vector3f s = sky.sun_dir.cast<float>();
  if (s.z() <= 0.02f || sky.sun_intensity <= 0) {
    world_shadow.on = robot_shadow.on = false;
    return;
  }
  GLint viewport[4];
  glGetIntegerv(GL_VIEWPORT, viewport);
  bool drew = false;
  const Eigen::Vector2f centre = (eye.head<2>() / kShadowSnap).array().round().matrix() * kShadowSnap;
  if (centre != shadow_centre) {
    // A view of this batch drawn before may still be rasterised with the
    // old map (llvmpipe shades a queued framebuffer's scene while this
    // thread goes on): the map is drawn over only once no scene reads it.
    // Without this, a pair of views straddling a snap line (the Kinects,
    // the fisheye lenses, 0.2 m apart) took a few pixels of either map,
    // differently from run to run.
    glFinish();
    shadow_centre = centre;
    if (!world_shadow.fbo) world_shadow.Create(kShadowSize);
    if (!depth_program) depth_program = gl::Link(kDepthVs, kDepthFs);
    world_shadow.Begin(s, Eigen::Vector3f(centre.x(), centre.y(), eye.z()), kShadowExtent);
    world_shadow.on = meshes->DrawCasters(world_shadow.vp, depth_program) > 0;
    drew = true;
  }
  if (robot_moved) {
    robot_moved = false;
    const auto& pose = meshes->robot_pose();
    if (!pose) {
      robot_shadow.on = false;
    } else {
      // The map moves with the robot: drawn at pose P0, it serves pose P1
      // through world -> P0 P1^-1 -> map, exactly for a translation. Redrawn
      // once the sun has turned by kRobotShadowTurnRad in the robot's frame.
      const Eigen::Matrix3d turn = pose->linear() * robot_shadow_pose.linear().transpose();
      const double cos_turn = (turn * sky.sun_dir).dot(sky.sun_dir);
      if (!robot_shadow.on || cos_turn < std::cos(kRobotShadowTurnRad)) {
        if (!robot_shadow.fbo) robot_shadow.Create(kRobotShadowSize);
        if (!depth_program) depth_program = gl::Link(kDepthVs, kDepthFs);
        const Eigen::Vector3f target = (*pose * Eigen::Vector3d(0, 0, 0.5)).cast<float>();
        robot_shadow.Begin(s, target, kRobotShadowExtent);
        robot_shadow.on = meshes->DrawRobotCaster(robot_shadow.vp, depth_program) > 0;
        robot_shadow_vp0 = robot_shadow.vp;
        robot_shadow_pose = *pose;
        drew = true;
      } else {
        robot_shadow.vp = robot_shadow_vp0 * (robot_shadow_pose * pose->inverse()).matrix().cast<float>();
      }
    }
  }
  if (!drew) return;
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
}

RenderedView Renderer::Render(const Eigen::Isometry3d& X_WC, const Intrinsics& k, double near_m,
                              double far_m) {
  return Render(X_WC, k, near_m, far_m, impl_->light.exposure);
}

RenderedView Renderer::Render(const Eigen::Isometry3d& X_WC, const Intrinsics& k, double near_m, double far_m,
                              double exposure_value, bool with_depth) {
  ViewRequest view;
  view.X_WC = X_WC;
  view.k = k;
  view.near_m = near_m;
  view.far_m = far_m;
  view.exposure = exposure_value;
  view.with_depth = with_depth;
  return std::move(Render(std::vector<ViewRequest>{view}).front());
}

std::vector<RenderedView> Renderer::Render(const std::vector<ViewRequest>& views) {
  for (const ViewRequest& v : views)
    if (!(v.exposure > 0 && v.exposure <= 1000))
      throw std::invalid_argument("Renderer::Render: exposure " + std::to_string(v.exposure) + " not in (0, 1000]");
  context_->MakeCurrent();
  stats_ = {};
  std::vector<RenderedView> out;
  // At most kMaxFramebuffers at a time (each needs its own).
  for (size_t first = 0; first < views.size(); first += Impl::kMaxFramebuffers) {
    const size_t last = std::min(views.size(), first + Impl::kMaxFramebuffers);
    std::vector<RenderedView> part = RenderBatch(std::vector<ViewRequest>(views.begin() + first, views.begin() + last));
    for (RenderedView& v : part) out.push_back(std::move(v));
  }
  return out;
}

std::vector<RenderedView> Renderer::RenderBatch(const std::vector<ViewRequest>& views) {
  // Every view is drawn before any is read back: llvmpipe queues each
  // framebuffer's scene to its rasteriser threads when the next framebuffer
  // is bound, so they shade one view while this thread sets up the next
  // (a read-back waits for them).
  std::vector<GLuint> fbos;
  for (size_t i = 0; i < views.size(); ++i) {
    const ViewRequest& v = views[i];
    int slot = 0;
    for (size_t j = 0; j < i; ++j) slot += views[j].k.width == v.k.width && views[j].k.height == v.k.height;
    impl_->EnsureFramebuffer(v.k.width, v.k.height, slot);
    fbos.push_back(impl_->fbo);
    DrawView(v.X_WC, v.k, v.near_m, v.far_m, v.exposure);
  }
  std::vector<RenderedView> out;
  for (size_t i = 0; i < views.size(); ++i) {
    const ViewRequest& v = views[i];
    impl_->fbo = fbos[i];
    out.push_back(ReadBack(v.k.width, v.k.height, v.near_m, v.far_m, v.with_depth));
  }
  return out;
}

void Renderer::DrawView(const Eigen::Isometry3d& X_WC, const Intrinsics& k, double near_m, double far_m,
                        double exposure_value) {
  Impl& m = *impl_;
  const Eigen::Matrix4f view_proj = ViewProjection(X_WC, k, near_m, far_m);
  // Levels of detail follow the size things have in the image: the ranges
  // are set for a 640x480 60-degree camera (fx = kReferenceFocalPx); a view
  // resolving half as much (320x240, a fisheye's faces) switches at half
  // the distance, one resolving more later.
  // At most twice as coarse: the coarser grass and bush meshes thin out
  // (fewer blades), which shows right beside a downward fisheye.
  const float lod_scale = static_cast<float>(std::clamp(kReferenceFocalPx / std::min(k.fx, k.fy), 0.5, 2.0));
  // Bushes and trees follow the view's resolution further (a fisheye's
  // face resolves a quarter of the reference camera's angle): their
  // coarser meshes keep their outline.
  const float solid_lod_scale = static_cast<float>(std::clamp(kReferenceFocalPx / std::min(k.fx, k.fy), 0.5, 4.0));
  const SkyLight& sl = m.sky;
  const Eigen::Vector3f sun = sl.sun_dir.cast<float>();
  const float sun_scale = static_cast<float>(sl.sun_intensity);
  const Eigen::Vector3f sun_rgb = sl.sun_rgb.cast<float>();
  const Eigen::Vector3f sky_rgb = sl.ambient_rgb.cast<float>();
  const Eigen::Vector3f canopy_rgb = m.CanopyRgb();
  const float exposure = static_cast<float>(exposure_value);
  const Eigen::Vector3f zenith = sl.zenith_rgb.cast<float>();
  const Eigen::Vector3f horizon = sl.horizon_rgb.cast<float>();
  // Near-infrared irradiance, 1 for a clear noon sun on a surface facing it;
  // the sky's diffuse share is about a tenth of the sun's (shade outdoors).
  const Eigen::Vector2f ir_weights(sun_scale, 0.1f * static_cast<float>(sl.sky_intensity) / 0.45f);

  const Eigen::Vector3f eye = X_WC.translation().cast<float>();
  m.UpdateShadowMaps(eye);
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  glViewport(0, 0, k.width, k.height);
  glDisable(GL_CULL_FACE);  // the projection flips rows, hence winding
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_2D, m.world_shadow.tex);
  glActiveTexture(GL_TEXTURE3);
  glBindTexture(GL_TEXTURE_2D, m.robot_shadow.tex);
  glActiveTexture(GL_TEXTURE0);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
  const Eigen::Vector3f haze = horizon * exposure * 0.9f;
  // Which shadow maps a box of ground or meshes needs: the world's only where
  // a caster's shadow can fall, the robot's only around its shadow and when
  // that is in view (each lookup costs every fragment or vertex drawn).
  const int frame_variant = m.ShadowVariant();
  const Eigen::AlignedBox2f robot_shade = m.RobotShadeBox();
  bool robot_shade_seen = false;
  if (!robot_shade.isEmpty()) {
    const float z = static_cast<float>(m.meshes->robot_pose()->translation().z());
    // The ground and short grass it darkens.
    robot_shade_seen = gl::BoxInFrustum(view_proj, Eigen::Vector3f(robot_shade.min().x(), robot_shade.min().y(), z - 1.0f),
                                        Eigen::Vector3f(robot_shade.max().x(), robot_shade.max().y(), z + 0.3f));
  }
  auto variant_of = [&](const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
    int variant = 0;
    if ((frame_variant & 1) && m.CasterShadeIn(lo, hi) && gl::BoxInFrustum(m.world_shadow.vp, lo, hi)) variant |= 1;
    if ((frame_variant & 2) && robot_shade_seen && robot_shade.intersects(Eigen::AlignedBox2f(lo.head<2>(), hi.head<2>())))
      variant |= 2;
    return variant;
  };
  // Meshes first: trees and grass hide much of the ground, and the early
  // depth test then spares the terrain's costlier fragments behind them.
  {
    MeshLighting ml;
    ml.haze_rgb = haze;
    ml.eye = eye;
    ml.exposure = exposure;
    ml.haze_distance_m = static_cast<float>(m.light.haze_distance_m);
    ml.noise_atlas = m.noise_atlas;
    ml.texels_per_pixel_at_1m = static_cast<float>(kNoiseSize / std::min(k.fx, k.fy));
    ml.lod_scale = lod_scale;
    ml.solid_lod_scale = solid_lod_scale;
    ml.ir_weights = ir_weights;
    ml.shadow_variant = frame_variant;
    ml.shadow_variant_of = variant_of;
    ml.shadow_vp = m.world_shadow.vp;
    ml.robot_shadow_vp = m.robot_shadow.vp;
    ml.set_headlight = [&m](GLuint program) { m.SetHeadlightUniforms(program, 1.0f); };
    stats_.mesh_triangles_drawn += m.meshes->Draw(view_proj, ml, static_cast<float>(far_m));
    stats_.mesh_batches_resident = m.meshes->resident_batches();
    stats_.resident_bytes = m.meshes->resident_bytes();
  }
  // Each tile is drawn with the shadow variant it needs: the world's map
  // only where a caster's shadow can fall and some sun reaches, the robot's
  // only around its shadow (a lookup costs every fragment of the tile).
  bool variant_ready[4] = {false, false, false, false};
  int current_variant = -1;
  auto use_variant = [&](int variant) {
    if (variant == current_variant) return;
    current_variant = variant;
    const GLuint prog = m.terrain_programs[variant];
    glUseProgram(prog);
    if (variant_ready[variant]) return;
    variant_ready[variant] = true;
    const Eigen::Vector3f sky_reflect = 0.5f * (zenith + horizon) * exposure;
    glUniform3fv(glGetUniformLocation(prog, "u_sky_reflect"), 1, sky_reflect.data());
    glUniformMatrix4fv(glGetUniformLocation(prog, "u_view_proj"), 1, GL_FALSE, view_proj.data());
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_RECTANGLE, m.noise_atlas);
    glUniform1i(glGetUniformLocation(prog, "u_noise_atlas"), 0);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, m.edge_texture);
    glUniform1i(glGetUniformLocation(prog, "u_edges"), 1);
    glUniform1f(glGetUniformLocation(prog, "u_spacing"), m.trail_spacing);
    glUniform1f(glGetUniformLocation(prog, "u_edge_scale"), m.edge_scale);
    glUniform1i(glGetUniformLocation(prog, "u_points"), m.trail_points);
    glActiveTexture(GL_TEXTURE0);
    glUniform3fv(glGetUniformLocation(prog, "u_sun_dir"), 1, sun.data());
    glUniform3fv(glGetUniformLocation(prog, "u_sun_rgb"), 1, sun_rgb.data());
    glUniform3fv(glGetUniformLocation(prog, "u_sky_rgb"), 1, sky_rgb.data());
    glUniform3fv(glGetUniformLocation(prog, "u_canopy_rgb"), 1, canopy_rgb.data());
    glUniform1f(glGetUniformLocation(prog, "u_contrast"), static_cast<float>(m.appearance.texture_contrast));
    glUniform1f(glGetUniformLocation(prog, "u_exposure"), exposure);
    glUniform3fv(glGetUniformLocation(prog, "u_eye"), 1, eye.data());
    glUniform3fv(glGetUniformLocation(prog, "u_haze_rgb"), 1, haze.data());
    glUniform1f(glGetUniformLocation(prog, "u_haze_dist"), static_cast<float>(m.light.haze_distance_m));
    glUniform1f(glGetUniformLocation(prog, "u_grain_cycles_per_m"), static_cast<float>(kGrainCyclesPerM));
    glUniform2fv(glGetUniformLocation(prog, "u_ir"), 1, ir_weights.data());
    glUniformMatrix4fv(glGetUniformLocation(prog, "u_shadow_vp"), 1, GL_FALSE, m.world_shadow.vp.data());
    glUniform1i(glGetUniformLocation(prog, "u_shadow"), 2);
    glUniformMatrix4fv(glGetUniformLocation(prog, "u_robot_shadow_vp"), 1, GL_FALSE, m.robot_shadow.vp.data());
    glUniform1i(glGetUniformLocation(prog, "u_robot_shadow"), 3);
    m.SetHeadlightUniforms(prog, exposure);
    glUniform1f(glGetUniformLocation(prog, "u_texels_per_pixel_at_1m"),
                static_cast<float>(kNoiseSize / std::min(k.fx, k.fy)));
  };

  // Visible tiles, drawn near to far so the early depth test rejects hidden
  // fragments before they are shaded. Level of detail from the distance to a
  // tile's box: full resolution within kFullDetailRange, then each level
  // doubles the stride and the range. Where a whole coarse tile would draw
  // its fine tiles at level 2 or coarser, it stands for them (one draw
  // instead of sixteen).
  auto level_for = [lod_scale](float dist) {
    int level = 0;
    for (float range = kFullDetailRange; level + 1 < kLevels + 2 && dist * lod_scale > range; range *= 2.0f) ++level;
    return level;
  };
  std::vector<Impl::Visible>& visible = m.visible;
  visible.clear();
  std::fill(m.level_of.begin(), m.level_of.end(), -1);
  std::fill(m.coarse_level_of.begin(), m.coarse_level_of.end(), -1);
  for (size_t c = 0; c < m.coarse.size(); ++c) {
    const Tile& ct = m.coarse[c];
    const float dist = (eye.cwiseMax(ct.lo).cwiseMin(ct.hi) - eye).norm();
    const int tx0 = ct.tx * kCoarse, ty0 = ct.ty * kCoarse;
    const int tx1 = std::min(m.tiles_x, tx0 + kCoarse), ty1 = std::min(m.tiles_y, ty0 + kCoarse);
    if (dist > kFreeTilesBeyond)
      for (int ty = ty0; ty < ty1; ++ty)
        for (int tx = tx0; tx < tx1; ++tx) Impl::FreeTile(m.tiles[static_cast<size_t>(ty) * m.tiles_x + tx]);
    if (dist > far_m || !gl::BoxInFrustum(view_proj, ct.lo, ct.hi)) continue;
    const int level = level_for(dist);
    if (level >= 2) {
      m.coarse_level_of[c] = std::min(level - 2, kLevels - 1);
      for (int ty = ty0; ty < ty1; ++ty)
        for (int tx = tx0; tx < tx1; ++tx) m.level_of[static_cast<size_t>(ty) * m.tiles_x + tx] = kCovered;
      visible.push_back({dist, &ct, true});
      continue;
    }
    m.coarse_level_of[c] = kCovered;
    for (int ty = ty0; ty < ty1; ++ty)
      for (int tx = tx0; tx < tx1; ++tx) {
        Tile& tile = m.tiles[static_cast<size_t>(ty) * m.tiles_x + tx];
        if (!tile.vao) {
          Tile built = m.MakeTile(tx * kTileCells, ty * kTileCells, 1);
          built.tx = tx;
          built.ty = ty;
          tile = built;
        }
        const float d = (eye.cwiseMax(tile.lo).cwiseMin(tile.hi) - eye).norm();
        if (d > far_m || !gl::BoxInFrustum(view_proj, tile.lo, tile.hi)) continue;
        m.level_of[static_cast<size_t>(ty) * m.tiles_x + tx] = std::min(level_for(d), kLevels - 1);
        visible.push_back({d, &tile, false});
      }
  }
  std::sort(visible.begin(), visible.end(), [](const Impl::Visible& a, const Impl::Visible& b) {
    return a.dist < b.dist || (a.dist == b.dist && a.tile < b.tile);
  });
  auto level_at = [&m](bool is_coarse, int tx, int ty) {
    const int w = is_coarse ? m.coarse_x : m.tiles_x, h = is_coarse ? m.coarse_y : m.tiles_y;
    if (tx < 0 || ty < 0 || tx >= w || ty >= h) return -1;
    return (is_coarse ? m.coarse_level_of : m.level_of)[static_cast<size_t>(ty * w + tx)];
  };
  for (const Impl::Visible& v : visible) {
    const Tile& tile = *v.tile;
    const int level = level_at(v.is_coarse, tile.tx, tile.ty);
    int variant = 0;
    if ((frame_variant & 1) && tile.max_unmapped_sun > kMinShadedSun && m.CasterShadeReaches(tile) &&
        gl::BoxInFrustum(m.world_shadow.vp, tile.lo, tile.hi))
      variant |= 1;
    variant |= variant_of(tile.lo, tile.hi) & 2;
    use_variant(variant);
    glBindVertexArray(tile.vao);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ibo[level]);
    // Parts first to last-but-one (consecutive in the index buffer: one draw).
    auto draw = [&](int first, int last) {
      const GLsizei start = m.index_start[level][first];
      const GLsizei count = m.index_start[level][last] + m.index_count[level][last] - start;
      glDrawRangeElements(GL_TRIANGLES, 0, kGridVerts + 4 * kTileVerts - 1, count, GL_UNSIGNED_INT,
                          reinterpret_cast<void*>(static_cast<size_t>(start) * sizeof(GLuint)));
      stats_.triangles_drawn += count / 3;
    };
    // The grid's quadrants in view, runs of them in one draw: a near tile
    // is mostly beside or behind the camera, and every vertex sent costs
    // the vertex shader and every triangle the setup, seen or not.
    const Eigen::Vector3f mid = 0.5f * (tile.lo + tile.hi);
    int run = -1;
    for (int q = 0; q <= kQuadrants; ++q) {
      bool seen = false;
      if (q < kQuadrants && m.index_count[level][q] > 0) {
        const Eigen::Vector3f lo(q % 2 ? mid.x() : tile.lo.x(), q / 2 ? mid.y() : tile.lo.y(), tile.lo.z());
        const Eigen::Vector3f hi(q % 2 ? tile.hi.x() : mid.x(), q / 2 ? tile.hi.y() : mid.y(), tile.hi.z());
        seen = m.index_count[level][1] == 0 || gl::BoxInFrustum(view_proj, lo, hi);
      }
      if (seen && run < 0) run = q;
      if (!seen && run >= 0) {
        draw(run, q - 1);
        run = -1;
      }
    }
    const int neighbour[4] = {level_at(v.is_coarse, tile.tx, tile.ty - 1), level_at(v.is_coarse, tile.tx, tile.ty + 1),
                              level_at(v.is_coarse, tile.tx - 1, tile.ty), level_at(v.is_coarse, tile.tx + 1, tile.ty)};
    for (int side = 0; side < 4; ++side)
      if (neighbour[side] >= 0 && neighbour[side] != level) draw(kQuadrants + side, kQuadrants + side);
    ++stats_.tiles_drawn;
  }
  stats_.fine_tiles_resident = 0;
  for (const Tile& t : m.tiles) stats_.fine_tiles_resident += t.vao ? 1 : 0;
  stats_.resident_bytes += static_cast<size_t>(stats_.fine_tiles_resident + static_cast<int>(m.coarse.size())) *
                           (kGridVerts + 4 * kTileVerts) * sizeof(Vertex);
  // Sky last, at the far plane, so only pixels the terrain left empty pay
  // for its shading (early depth test).
  glDepthFunc(GL_LEQUAL);
  glDepthMask(GL_FALSE);
  glUseProgram(m.sky_program);
  const Eigen::Matrix4f inv = view_proj.inverse();
  glUniformMatrix4fv(glGetUniformLocation(m.sky_program, "u_inv_view_proj"), 1, GL_FALSE, inv.data());
  glUniform3fv(glGetUniformLocation(m.sky_program, "u_eye"), 1, eye.data());
  glUniform3fv(glGetUniformLocation(m.sky_program, "u_sun_dir"), 1, sun.data());
  // The sky as the camera exposes it (it clips and darkens with the rest).
  const Eigen::Vector3f sun_seen = sun_rgb * exposure;
  glUniform3fv(glGetUniformLocation(m.sky_program, "u_sun_rgb"), 1, sun_seen.data());
  glUniform1f(glGetUniformLocation(m.sky_program, "u_exposure"), exposure);
  glActiveTexture(GL_TEXTURE4);
  glBindTexture(GL_TEXTURE_CUBE_MAP, m.sky_cube);
  glUniform1i(glGetUniformLocation(m.sky_program, "u_sky"), 4);
  glActiveTexture(GL_TEXTURE0);
  // Out to the far plane or the terrain's edge, whichever is nearer.
  const worlds::Heightfield& hf = m.world_->terrain();
  const Eigen::Vector2f lo = hf.origin().cast<float>();
  const Eigen::Vector2f hi = lo + Eigen::Vector2f(static_cast<float>((hf.nx() - 1) * hf.cell()),
                                                  static_cast<float>((hf.ny() - 1) * hf.cell()));
  const float to_edge = std::min({eye.x() - lo.x(), hi.x() - eye.x(), eye.y() - lo.y(), hi.y() - eye.y()});
  const std::vector<Eigen::Vector2f> region =
      SkyRegion(view_proj, eye, m.terrain_min_z, std::min(static_cast<float>(far_m), to_edge));
  if (!region.empty()) {
    glUniform2fv(glGetUniformLocation(m.sky_program, "u_corners"), static_cast<GLsizei>(region.size()),
                 region.front().data());
    glBindVertexArray(m.sky_vao);
    glDrawArrays(GL_TRIANGLE_FAN, 0, static_cast<GLsizei>(region.size()));
  }

  glBindVertexArray(0);
  glDepthMask(GL_TRUE);
}

RenderedView Renderer::ReadBack(int width, int height, double near_m, double far_m, bool with_depth) {
  Impl& m = *impl_;
  cv::Mat& rgba = m.rgba;
  rgba.create(height, width, CV_8UC4);
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  // RGBA -> BGR; the alpha's top bit -> the trail mask (0 / 255), its low
  // seven bits -> near-infrared irradiance (OpenCV's vectorised conversions:
  // a quarter of what cv::mixChannels took).
  RenderedView view;
  cv::cvtColor(rgba, view.bgr, cv::COLOR_RGBA2BGR);
  if (with_depth) {
    cv::Mat& alpha = m.alpha;
    cv::extractChannel(rgba, alpha, 3);
    cv::bitwise_and(alpha, cv::Scalar(127), view.sun_ir);
  }
  // The mask straight from the pixels read as int32: the alpha's top bit is
  // the sign (0.07-0.09 ms at 640x480 against 0.11-0.16 extracting the
  // alpha first).
  static_assert(std::endian::native == std::endian::little, "the alpha is each int32's top byte");
  cv::compare(cv::Mat(height, width, CV_32SC1, rgba.data), cv::Scalar(0), view.trail_mask, cv::CMP_LT);
  if (with_depth) {
    // Window depth back to the distance along the optical axis (m); the
    // far plane (sky) reads 0.
    cv::Mat d(height, width, CV_32F);
    glReadPixels(0, 0, width, height, GL_DEPTH_COMPONENT, GL_FLOAT, d.data);
    const float n = static_cast<float>(near_m), f = static_cast<float>(far_m);
    view.depth.create(height, width, CV_32F);
    for (int y = 0; y < height; ++y) {
      const float* src = d.ptr<float>(y);
      float* dst = view.depth.ptr<float>(y);
      for (int x = 0; x < width; ++x) {
        const float z_ndc = 2.0f * src[x] - 1.0f;
        dst[x] = src[x] >= 1.0f ? 0.0f : 2.0f * f * n / ((f + n) - z_ndc * (f - n));
      }
    }
  }
  return view;
}

}  // namespace trail::render
