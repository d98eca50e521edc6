// The renderer's shader sources and the GL helpers that compile them.

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "renderer_impl.hpp"

namespace trail::render {
namespace detail {

// Everything that varies slowly over the ground is computed per vertex: the
// irradiance, the haze, the coarse albedo patches and the section albedos, so
// the fragment shader only decides tread or not and adds the fine grain.
// Colours leave the vertex shader already sRGB-encoded with the haze: the
// grain's relative amplitude x on linear radiance r under haze h becomes
// about x r / (2.2 (r + h)) on the encoded value (the curve's slope in log
// terms), which saves three square roots per fragment.
const char* const kTerrainVs = R"(#version 330 core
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
const char* const kTerrainFs = R"(#version 330 core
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
const char* const kDepthVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_vp;
void main() { gl_Position = u_vp * vec4(a_pos, 1.0); }
)";
const char* const kDepthFs = R"(#version 330 core
layout(location = 0) out float o_depth;
void main() {
  // Slope-scaled offset: no acne on the casters' own lit faces, and little
  // enough that shadows stay attached to their feet (no peter-panning).
  float z = gl_FragCoord.z;
  o_depth = z + 1.5 * max(abs(dFdx(z)), abs(dFdy(z))) + 1.0 / 65535.0;
}
)";

// The sky is drawn as a fan over the part of the view where it can show
// (SkyRegion: u_corners, normalised device coordinates).
const char* const kSkyVs = R"(#version 330 core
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

const char* const kSkyFs = R"(#version 330 core
in vec3 v_ray;
uniform samplerCube u_sky;  // linear radiance at exposure 1; the clouds' transmittance in alpha
uniform vec3 u_sun_dir;
uniform vec3 u_sun_rgb;     // the sun's disc, exposed
uniform float u_exposure;
layout(location = 0) out vec4 o_color;
@TO_SRGB@
void main() {
  vec3 d = normalize(v_ray);
  vec4 seen = texture(u_sky, d);
  vec3 sky = seen.rgb * u_exposure + u_sun_rgb * (4.0 * seen.a * step(0.99996, dot(d, u_sun_dir)));
  o_color = vec4(to_srgb(sky), 0.0);
}
)";

}  // namespace detail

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

}  // namespace trail::render
