#pragma once
// What the renderer's sources share: the terrain's tiles and levels of
// detail, the ground's textures, the shader sources, the shadow maps, and
// Renderer::Impl. Private to trail::render.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "gl_program.hpp"
#include "mesh_layer.hpp"
#include "trail/render/gl_context.hpp"
#include "trail/render/renderer.hpp"

namespace trail::render {
namespace detail {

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
TileIndexList TileIndices(int stride);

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

// The view-projection matrix of a pinhole view (OpenCV camera frame X_WC).
Eigen::Matrix4f ViewProjection(const Eigen::Isometry3d& X_WC, const Intrinsics& k, double n, double f);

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

// The shader sources (shaders.cpp).
extern const char* const kTerrainVs;
extern const char* const kTerrainFs;
extern const char* const kDepthVs;
extern const char* const kDepthFs;
extern const char* const kSkyVs;
extern const char* const kSkyFs;

// The ground's textures (ground_textures.cpp): the coarse albedo patches'
// noise, the grain's noise, its mip levels' atlas, the GLSL lookup into it,
// and the patches' bilinear lookup on the CPU.
std::vector<unsigned char> MakePatchNoise();
std::vector<unsigned char> MakeGrainNoise();
std::vector<unsigned char> MakeNoiseAtlas(const std::vector<unsigned char>& base);
const std::string& GrainSnippet();
std::array<float, 3> SampleNoise(const std::vector<unsigned char>& texels, double u, double v);

// The part of a view where the sky can show (renderer.cpp).
std::vector<Eigen::Vector2f> SkyRegion(const Eigen::Matrix4f& view_proj, const Eigen::Vector3f& eye, float min_z,
                                       float reach);

}  // namespace detail

using namespace detail;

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
  bool leafless{false};  // winter's dry leaves or spring's bare twigs
  Eigen::Vector3d sun_dir_{0, 0, 1};

  void BuildTiles(const worlds::World& world, std::vector<unsigned char> noise);
  // Light through a canopy: the sky's luminance in the colour of sunlit
  // leaves seen from below (yellow-green; in winter the dry brown of beech
  // leaves and bark, in spring bark), luminance 1.
  Eigen::Vector3f CanopyRgb() const {
    const Eigen::Vector3f leaves = leafless ? Eigen::Vector3f(1.05f, 1.0f, 0.92f) : Eigen::Vector3f(0.92f, 1.05f, 0.8f);
    const Eigen::Vector3f lum(0.2126f, 0.7152f, 0.0722f);
    return sky.ambient_rgb.cast<float>().dot(lum) * leaves / leaves.dot(lum);
  }
  Vertex VertexAt(int i, int j) const;
  Tile MakeTile(int ti, int tj, int step) const;
  static void FreeTile(Tile& tile);
  void EnsureFramebuffer(int w, int h, int slot = 0);
};

}  // namespace trail::render
