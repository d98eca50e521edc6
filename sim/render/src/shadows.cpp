// The sun's shadow maps (the world's casters around the eye, the robot's own)
// and where the casters' shadows can fall.

#include <algorithm>
#include <cmath>

#include "renderer_impl.hpp"

namespace trail::render {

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

}  // namespace trail::render
