#pragma once
// The renderer's mesh layer (internal to sim/): every instance of a world's
// assets, baked into static batches per cell and level of detail.
//
// llvmpipe runs its whole vertex pipeline once per instance of an instanced
// draw (measured: ~10 us per instance), so hundreds of grass tufts cost more
// as instances than as one pre-transformed batch. Each batch holds one
// group of assets (short grass, tall grass, bushes and rocks, trees, the
// rest) in one square cell, at up to three levels of detail of each mesh
// (and, for trees far away, a fourth: the cell's crowns merged into one
// canopy over three-sided trunks), and is built
// when the camera first comes within its group's range and freed when the
// camera has left it far behind: a long world never sits on the GPU whole.
//
// Deep in a forest, far trees are hidden behind near trunks and bushes yet
// cost as much to rasterise. A batch of trees or bushes is skipped when every
// line of sight from the camera to its box crosses more than kMaxOpticalDepth
// optical depths of trunks and bushes (Beer-Lambert with the stand's
// density: transmittance below 1.1 %); in open fields nothing is skipped.

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "gl_program.hpp"
#include "trail/render/mesh_library.hpp"
#include "trail/worlds/world.hpp"

namespace trail::render {

/// What one frame of the mesh layer needs to know about the light.
struct MeshLighting {
  Eigen::Vector3f haze_rgb, eye;
  float exposure{1}, haze_distance_m{350};
  /// Noise texels (at 1 cycle/m) per pixel 1 m away, for the grain's mip level.
  float texels_per_pixel_at_1m{0.5};
  GLuint noise_atlas{0};  // the grain's mip levels side by side in one texture (MakeNoiseAtlas; grain_at() in GLSL)
  /// Distances are multiplied by this to pick a level of detail (the
  /// reference camera's focal length over this view's).
  float lod_scale{1};
  float solid_lod_scale{1};  // the same for bushes, rocks and trees
  /// Weights of direct sun and sky in the near-infrared irradiance.
  Eigen::Vector2f ir_weights{1, 0.1f};
  /// The sun's shadow maps in use (gl::ShadowDefines' variant: bit 0 the
  /// world's casters' map, bound to texture unit 2; bit 1 the robot's,
  /// unit 3) and world -> each map.
  int shadow_variant{0};
  Eigen::Matrix4f shadow_vp{Eigen::Matrix4f::Identity()}, robot_shadow_vp{Eigen::Matrix4f::Identity()};
  /// The variant a box needs (ANDed with shadow_variant); all of them when unset.
  std::function<int(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi)> shadow_variant_of;
  /// Sets the headlights' uniforms of a program (the renderer knows them).
  std::function<void(GLuint)> set_headlight;
};

/// The run's daylight, fixed for the run: what the meshes' vertices are lit
/// with once, when their batch is built.
struct MeshDaylight {
  Eigen::Vector3f sun_dir{0, 0, 1}, sun_rgb{1, 1, 1}, sky_rgb{0.3f, 0.3f, 0.3f};
  /// The sky's light through a canopy (see the renderer's sky_light).
  Eigen::Vector3f canopy_rgb{0.45f, 0.45f, 0.45f};
  /// Dormant (winter: straw grass, dry brown leaves) or bare (spring:
  /// broadleaf crowns and bushes only twigs, grass green) vegetation.
  bool winter{false}, spring{false};
  /// The robot's headlights can be on in this run (else the shaders leave
  /// them out: llvmpipe evaluates both sides of a branch per vertex).
  bool headlights{false};
  /// Broadleaf crowns' openness (worlds::AppearanceSpec::crown_openness);
  /// 0 leaves the gaps out of the shaders (unless twigs).
  float crown_openness{0};
  /// Bare crowns drawn as twig masses (worlds::AppearanceSpec::bare_twigs:
  /// spring's crowns, and winter's open ones).
  bool twigs{false};
};

class MeshLayer {
 public:
  /// Loads every asset the world uses (built-in meshes from
  /// BuiltinMeshDirectory(), props from their paths); throws MeshError.
  /// Needs a current GL context; the world must outlive the layer.
  /// `sun_dir` (unit, towards the sun) and the daylight are fixed for the
  /// run: each instance's shade is cast, and each vertex lit, once, when its
  /// batch is built (per frame only the exposure, haze, headlights and the
  /// shadow maps' lookups are left).
  MeshLayer(const worlds::World& world, const Eigen::Vector3d& sun_dir, const MeshDaylight& day);
  ~MeshLayer();
  MeshLayer(const MeshLayer&) = delete;
  MeshLayer& operator=(const MeshLayer&) = delete;

  /// Draws the batches in view, nearest first, and the robot when posed;
  /// returns the triangles drawn.
  long Draw(const Eigen::Matrix4f& view_proj, const MeshLighting& light, float far_m);
  /// The robot's own mesh (assets' rmp400) at the vehicle pose X_WV in the
  /// frames drawn next (drawn when `visible`; its shadow is cast either
  /// way), or not at all (nullopt).
  void SetRobotPose(const std::optional<Eigen::Isometry3d>& X_WV, bool visible = true);
  /// Draws the world's casters of the sun's shadow map with `program`
  /// (depth only, uniform u_vp): logs, branches, the bridge, props and tree
  /// trunks — thin or hard shapes that the per-vertex shade cannot resolve;
  /// returns the triangles drawn. Crowns, bushes and grass shade by
  /// transmittance (per vertex, soft).
  long DrawCasters(const Eigen::Matrix4f& light_view_proj, GLuint program);
  /// Draws the robot (when posed) the same way, for its own map.
  long DrawRobotCaster(const Eigen::Matrix4f& light_view_proj, GLuint program);
  /// The robot's pose, if posed, and its mesh's box in the vehicle frame.
  const std::optional<Eigen::Isometry3d>& robot_pose() const { return robot_pose_; }
  Eigen::AlignedBox3f robot_bounds() const { return robot_mesh_.bounds; }
  /// Boxes holding every caster DrawCasters draws (one per instance).
  std::vector<Eigen::AlignedBox3f> CasterBoxes() const;
  /// Batches currently on the GPU, and their bytes.
  int resident_batches() const { return resident_; }
  size_t resident_bytes() const { return resident_bytes_; }

 private:
  struct Batch;
  struct BakedVertex;
  struct InstanceLight {
    float sun[2], sky[2];  // at the foot and near the top
  };
  void Build(Batch& batch);
  // Lights a vertex of unit normal n (world) and linear albedo with the
  // run's daylight (the season's colours applied), given the sun's and the
  // sky's visibility there.
  void Light(BakedVertex& bv, const Eigen::Vector3f& n, Eigen::Vector3f albedo, std::uint8_t role, float tint,
             float sun_visible, float sky_visible) const;
  void BuildFarCanopy(const Batch& batch, const std::vector<InstanceLight>& lights, std::vector<BakedVertex>& verts,
                      std::vector<std::uint32_t>& idx) const;
  // Per tree asset: the crown's box at scale 1, mean foliage and bark
  // albedos, foliage role, trunk radius (for the merged far canopy).
  struct CrownInfo {
    Eigen::AlignedBox3f box;
    Eigen::Vector3f foliage{0.1f, 0.15f, 0.05f}, bark{0.2f, 0.15f, 0.1f};
    std::uint8_t role{1};
    float trunk_radius{0.2f};
  };
  std::vector<CrownInfo> crowns_;
  void Free(Batch& batch);

  // Optical depth near the ground: the summed width (m) of trunks and bushes
  // per m^2, on a grid of kBlockCell cells.
  float OpticalDepth(const Eigen::Vector2f& from, const Eigen::Vector2f& to) const;
  std::vector<float> blocking_;
  Eigen::Vector2f blocking_origin_{0, 0};
  int blocking_nx_{0}, blocking_ny_{0};

  const worlds::World& world_;
  Eigen::Vector3d sun_dir_;
  MeshDaylight daylight_;
  std::vector<std::vector<MeshData>> lods_;  // per asset: its levels of detail (empty: unused)
  std::vector<int> group_of_;                // per asset
  std::vector<Batch> batches_;
  struct Visible {
    float dist;         // camera to the batch's box (m)
    float origin_dist;  // camera to its instances' origins' box (m): picks the level of detail
    int batch;
  };
  std::vector<Visible> visible_;
  // Per shadow variant (gl::ShadowDefines), + 4: the grain per vertex.
  GLuint programs_[8]{};
  // The robot: its mesh, and a dynamic buffer re-baked at each new pose.
  MeshData robot_mesh_;
  std::optional<Eigen::Isometry3d> robot_pose_;
  bool robot_visible_{true};
  bool robot_dirty_{false};
  GLuint robot_vao_{0}, robot_vbo_{0}, robot_ibo_{0};
  void UploadRobot();
  static void SetVertexLayout();
  int resident_{0};
  size_t resident_bytes_{0};
};

}  // namespace trail::render
