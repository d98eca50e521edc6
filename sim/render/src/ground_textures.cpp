// The ground's textures: the coarse albedo patches' noise and the grain
// (value noise down to a texel, stones and blades), its mip levels' atlas
// and the lookups into it.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "renderer_impl.hpp"

namespace trail::render::detail {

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
// photograph of soil has down to its pixels (the patches' recipe, four
// octaves down to 2.5 cm, leaves the near tread 7 times smoother than the
// Freiburg Forest photographs' trails at the finest scale and 3 times at
// 2-8 pixels; a test compares them). On top, G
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
// array texture (a layer index is one offset): a far fragment then reads
// texels 2^k apart, so nearly every pixel of far ground misses the cache,
// and the nine layers (2.3 MB) do not fit in L2 beside the framebuffer.
// The atlas is 0.55 MB and a level's texels are about a pixel apart
// (cachegrind, a forest run of bench/render_instructions: 27 M L1 read
// misses against the layers' 47 M; docs/performance.md). It is a rectangle
// texture, so the shader adds a block's offset in texels. Its images differ
// from the layers' by at most 2 of 255 (the layers' second interpolation).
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

}  // namespace trail::render::detail
