#include "trail/render/renderer.hpp"

#include "renderer_impl.hpp"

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



namespace trail::render {

Eigen::Matrix4f detail::ViewProjection(const Eigen::Isometry3d& X_WC, const Intrinsics& k, double n,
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
std::vector<Eigen::Vector2f> detail::SkyRegion(const Eigen::Matrix4f& view_proj, const Eigen::Vector3f& eye, float min_z,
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
  // The sky depends on the direction only (the sun is fixed for a run): it
  // is computed once here (SkySeen: the model, the sun's glow, the clouds)
  // into a cube map of linear radiance at exposure 1, the clouds'
  // transmittance in alpha, and each frame looks it up. 192 texels per
  // 90 degrees: the model varies over tens of degrees, the clouds' edges
  // over about one; the sun's disc is drawn per pixel.
  constexpr int kFace = kSkyCubeTexels;
  glGenTextures(1, &sky_cube);
  glBindTexture(GL_TEXTURE_CUBE_MAP, sky_cube);
  // Each face's direction of (a, b, 1), with a and b its texels' x and y
  // across it in [-1, 1], rows from the first (OpenGL's cube map layout:
  // +X, -X, +Y, -Y, +Z, -Z; matrices by columns).
  const float faces[6][9] = {{0, 0, -1, 0, -1, 0, 1, 0, 0},  {0, 0, 1, 0, -1, 0, -1, 0, 0},
                             {1, 0, 0, 0, 0, 1, 0, 1, 0},    {1, 0, 0, 0, 0, -1, 0, -1, 0},
                             {1, 0, 0, 0, -1, 0, 0, 0, 1},   {-1, 0, 0, 0, -1, 0, 0, 0, -1}};
  std::vector<float> texels(static_cast<size_t>(kFace) * kFace * 4);
  for (int f = 0; f < 6; ++f) {
    const Eigen::Map<const Eigen::Matrix3f> M(faces[f]);
    for (int j = 0; j < kFace; ++j)
      for (int i = 0; i < kFace; ++i) {
        const Eigen::Vector3f ab((static_cast<float>(i) + 0.5f) / kFace * 2 - 1, (static_cast<float>(j) + 0.5f) / kFace * 2 - 1, 1.0f);
        const SkySample s = SkySeen(sky, (M * ab).cast<double>().normalized());
        float* t = &texels[(static_cast<size_t>(j) * kFace + static_cast<size_t>(i)) * 4];
        for (int c = 0; c < 3; ++c) t[c] = static_cast<float>(s.rgb[c]);
        t[3] = static_cast<float>(s.transmittance);
      }
    glTexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, GL_RGBA16F, kFace, kFace, 0, GL_RGBA, GL_FLOAT, texels.data());
  }
  glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
    glTexParameteri(GL_TEXTURE_CUBE_MAP, wrap, GL_CLAMP_TO_EDGE);
  glEnable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
}

Renderer::Renderer(const worlds::World& world, const LightSpec& light)
    : context_(std::make_unique<GlContext>()), impl_(std::make_unique<Impl>()) {
  light.Validate();
  impl_->light = light;
  impl_->sky = ResolveLight(light, world.spec().seed);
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
  impl_->leafless = world.spec().season != worlds::Season::kSummer;
  MeshDaylight daylight;
  daylight.sun_dir = impl_->sky.sun_dir.cast<float>();
  daylight.sun_rgb = impl_->sky.sun_rgb.cast<float>();
  daylight.sky_rgb = impl_->sky.ambient_rgb.cast<float>();
  daylight.canopy_rgb = impl_->CanopyRgb();
  daylight.winter = world.spec().season == worlds::Season::kWinter;
  daylight.spring = world.spec().season == worlds::Season::kSpring;
  daylight.crown_openness = static_cast<float>(world.spec().appearance.crown_openness);
  // Bare crowns: spring's, and winter's where they are open (its solid
  // crowns keep their dry leaves).
  daylight.twigs = world.spec().appearance.bare_twigs && (daylight.spring || (daylight.winter && daylight.crown_openness > 0));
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
const worlds::World::TrailField& Renderer::trail_field() const { return impl_->field_; }
const std::vector<float>& Renderer::arc_length() const { return impl_->arc_length_; }
double Renderer::trail_field_radius_m() const { return kTrailFieldRadius; }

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
