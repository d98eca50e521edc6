// Renderer speed: one frame seen from the robot's camera at several places
// along the trail, in the default (field) world and in a forest world with
// its trees, bushes and grass.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include "trail/sensors/camera.hpp"
#include "trail/sensors/camera_effects.hpp"
#include "trail/sensors/fisheye.hpp"
#include "trail/render/gl_context.hpp"
#include "trail/sensors/kinect.hpp"
#include "trail/render/renderer.hpp"
#include "trail/scenario/load.hpp"

namespace {

trail::specs::Scenario ScenarioOf(int kind) {
  trail::specs::Scenario scenario = trail::scenario::DefaultScenario();
  if (kind == 1) {
    scenario.world.sections = {{trail::worlds::SectionType::kForest, 250, std::nullopt, std::nullopt}};
  }
  if (kind >= 2) {
    // A spring mixed wood with open crowns (as scenarios/realism/freiburg.yaml
    // has them): bare crowns and bushes as twig masses (2) or as holed shells (3).
    scenario.world.sections = {{trail::worlds::SectionType::kMixed, 250, std::nullopt, std::nullopt}};
    scenario.world.season = trail::worlds::Season::kSpring;
    scenario.world.appearance.crown_openness = 0.6;
    scenario.world.appearance.bare_twigs = kind == 2;
  }
  return scenario;
}

// Every run of a renderer benchmark draws the same frames: the first
// kWalkFrames poses, 100 m of trail (about five seconds of a forest view
// at 12 ms a frame). With a time-based iteration count a faster build or
// phase of the machine walked farther and drew other places, and a short
// run (Google Benchmark's default 0.5 s) only the first ~10 m.
constexpr int kWalkFrames = 400;

// The vehicle on the trail every 0.25 m.
std::vector<Eigen::Isometry3d> VehiclePoses(const trail::worlds::World& world) {
  std::vector<Eigen::Isometry3d> poses;
  for (double s = 5; s < world.trail().length() - 10; s += 0.25) {
    Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
    X_WV.translation() = world.GroundAt(world.trail().PointAt(s));
    X_WV.linear() = Eigen::AngleAxisd(world.trail().HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    poses.push_back(X_WV);
  }
  if (poses.size() < static_cast<size_t>(kWalkFrames))
    throw std::runtime_error("bench_renderer: the trail is shorter than the benchmarks' walk");
  return poses;
}

void BM_Render(benchmark::State& state) {
  const trail::specs::Scenario scenario = ScenarioOf(static_cast<int>(state.range(2)));
  const trail::worlds::World world = trail::worlds::World::Generate(scenario.world);
  trail::render::Renderer renderer(world, scenario.light);
  trail::specs::CameraSpec camera = scenario.camera;
  camera.width = static_cast<int>(state.range(0));
  camera.height = static_cast<int>(state.range(1));
  const trail::specs::Intrinsics k = trail::specs::IntrinsicsOf(camera);
  const Eigen::Isometry3d X_VC = trail::specs::CameraMount(scenario.camera);
  // The camera walks the trail 0.25 m per frame (2.5 m/s at 10 Hz), so the
  // cost of building mesh batches as they come into range is amortised as
  // in a run; the robot (and so its shadow's map) moves with it, as in a run.
  const std::vector<Eigen::Isometry3d> poses = VehiclePoses(world);
  size_t i = 0;
  long triangles = 0, mesh_triangles = 0, tiles = 0;
  for (auto _ : state) {
    const Eigen::Isometry3d& X_WV = poses[i++ % poses.size()];
    renderer.SetRobotPose(X_WV);
    auto view = renderer.Render(X_WV * X_VC, k, scenario.camera.near_m, scenario.camera.far_m);
    benchmark::DoNotOptimize(view.bgr.data);
    triangles += renderer.stats().triangles_drawn;
    mesh_triangles += renderer.stats().mesh_triangles_drawn;
    tiles += renderer.stats().tiles_drawn;
  }
  state.counters["terrain_tris"] = static_cast<double>(triangles) / static_cast<double>(state.iterations());
  state.counters["tiles"] = static_cast<double>(tiles) / static_cast<double>(state.iterations());
  state.counters["mesh_tris"] = static_cast<double>(mesh_triangles) / static_cast<double>(state.iterations());
  static const char* const kLabels[] = {"field (default)", "forest", "spring mixed wood, twigs",
                                        "spring mixed wood, shells"};
  state.SetLabel(kLabels[state.range(2)]);
}
// Arguments: image width, height (the issue's figure is 640x480), world
// (0: the default field scenario, 1: the same trail as one forest section,
// 2 / 3: a spring mixed wood, open crowns with and without twigs).
BENCHMARK(BM_Render)
    ->ArgNames({"w", "h", "world"})
    ->Args({640, 480, 0})
    ->Args({320, 240, 0})
    ->Args({640, 480, 1})
    ->Args({320, 240, 1})
    ->Args({640, 480, 2})
    ->Args({640, 480, 3})
    ->Iterations(kWalkFrames)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

}  // namespace

namespace {

// A renderer's set-up for a world (programs, textures, the sky's cube map
// of 6 x 256^2 texels with its clouds), without the first frame: the
// preetham sky clear (0) or 40 % cloud (40), as a data set pays it per world.
void BM_RendererSetUp(benchmark::State& state) {
  trail::specs::Scenario scenario = ScenarioOf(0);
  scenario.light.sky_model = trail::specs::SkyModel::kPreetham;
  scenario.light.cloud_cover = static_cast<double>(state.range(0)) / 100.0;
  const trail::worlds::World world = trail::worlds::World::Generate(scenario.world);
  for (auto _ : state) {
    trail::render::Renderer renderer(world, scenario.light);
    benchmark::DoNotOptimize(&renderer);
  }
}
BENCHMARK(BM_RendererSetUp)->ArgName("cloud_percent")->Arg(0)->Arg(40)->Unit(benchmark::kMillisecond);

// The camera stage on a rendered frame: decode, vignetting, Poisson-Gaussian
// noise, white balance, encoding, metering (one core).
void BM_CameraEffects(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  cv::Mat raw(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) raw.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(x % 256), static_cast<uchar>(y % 256), 128);
  trail::sensors::CameraEffects fx(trail::specs::CameraEffectsSpec{}, 1);
  for (auto _ : state) {
    cv::Mat out = fx.Apply(raw);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_CameraEffects)->ArgNames({"w", "h"})->Args({640, 480})->Args({320, 240})->Unit(benchmark::kMillisecond);

// Motion blur (optional camera stage) of a 640x480 view: the ground 2-20 m
// away below a sky, the camera driving 2.5 m/s and turning 0.3 rad/s during
// a 1/30 s shutter (one core).
void BM_MotionBlur(benchmark::State& state) {
  const int w = 640, h = 480;
  const trail::specs::Intrinsics k{w, h, 554.3, 554.3, 320, 240};
  cv::Mat bgr(h, w, CV_8UC3), depth(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>((x * 7) % 256), static_cast<uchar>((y * 5) % 256), 128);
      depth.at<float>(y, x) = y < h / 3 ? 0.0f : 20.0f - 18.0f * static_cast<float>(y - h / 3) / static_cast<float>(2 * h / 3);
    }
  Eigen::Isometry3d X_C0_C1 = Eigen::Isometry3d::Identity();
  X_C0_C1.translation() = Eigen::Vector3d(0, 0, 2.5 / 30.0);
  X_C0_C1.linear() = Eigen::AngleAxisd(0.3 / 30.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (auto _ : state) {
    cv::Mat out = trail::sensors::MotionBlur(bgr, depth, k, X_C0_C1);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_MotionBlur)->Unit(benchmark::kMillisecond);

}  // namespace

namespace {

// One fisheye view (Rasmussen et al. 2011's left lens: 185 degrees, 640x480, cube faces
// cropped to what the lens images), the robot's own mesh drawn, in the
// default field and in a forest; the raw view, before the camera effects.
void BM_Fisheye(benchmark::State& state) {
  const trail::specs::Scenario scenario = ScenarioOf(static_cast<int>(state.range(0)));
  const trail::worlds::World world = trail::worlds::World::Generate(scenario.world);
  trail::render::Renderer renderer(world, scenario.light);
  const trail::specs::FisheyeRigSpec& rig = scenario.fisheye;
  trail::sensors::FisheyeCamera lens(rig.lens, static_cast<int>(state.range(2)));
  const std::vector<Eigen::Isometry3d> poses = VehiclePoses(world);
  size_t i = 0;
  for (auto _ : state) {
    const Eigen::Isometry3d& X_WV = poses[i++ % poses.size()];
    renderer.SetRobotPose(X_WV);
    auto view = lens.Render(renderer, X_WV * rig.Mount(true), rig.near_m, static_cast<double>(state.range(1)), 1.6);
    benchmark::DoNotOptimize(view.bgr.data);
  }
  state.counters["face_px"] = static_cast<double>(lens.face_pixels());
  state.SetLabel(state.range(0) == 0 ? "field (default)" : "forest");
}
// Arguments: world (0 field, 1 forest), far plane (m), cube face edge (px).
BENCHMARK(BM_Fisheye)
    ->ArgNames({"world", "far", "face"})
    ->Args({0, 60, 288})
    ->Args({1, 60, 288})
    ->Args({1, 100, 384})
    ->Iterations(kWalkFrames)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

// The stereo pair as the bed renders it at each of its frames: both lenses'
// cube faces in one batch (ten views), then both remaps.
void BM_FisheyePair(benchmark::State& state) {
  const trail::specs::Scenario scenario = ScenarioOf(static_cast<int>(state.range(0)));
  const trail::worlds::World world = trail::worlds::World::Generate(scenario.world);
  trail::render::Renderer renderer(world, scenario.light);
  const trail::specs::FisheyeRigSpec& rig = scenario.fisheye;
  trail::sensors::FisheyeCamera lens(rig.lens, rig.cube_face_px);
  const std::vector<Eigen::Isometry3d> poses = VehiclePoses(world);
  size_t i = 0;
  for (auto _ : state) {
    const Eigen::Isometry3d& X_WV = poses[i++ % poses.size()];
    renderer.SetRobotPose(X_WV);
    const auto atlases =
        lens.RenderFaces(renderer, {X_WV * rig.Mount(true), X_WV * rig.Mount(false)}, rig.near_m, rig.far_m, {1.6, 1.6});
    for (const auto& atlas : atlases) benchmark::DoNotOptimize(lens.Remap(atlas).bgr.data);
  }
  state.SetLabel(state.range(0) == 0 ? "field (default)" : "forest");
}
BENCHMARK(BM_FisheyePair)
    ->ArgNames({"world"})
    ->Arg(0)
    ->Arg(1)
    ->Iterations(kWalkFrames)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

}  // namespace

namespace {

// A world of ScenarioOf at dusk (the Kinects' light).
trail::specs::Scenario DuskOf(int kind) {
  trail::specs::Scenario scenario = ScenarioOf(kind);
  scenario.light.sun_intensity = 0.05;
  scenario.light.sky_intensity = 0.1;
  return scenario;
}

// FNV-1a over a depth image's bits.
void DigestDepth(const cv::Mat& depth, std::uint64_t& digest) {
  for (int y = 0; y < depth.rows; ++y) {
    const float* row = depth.ptr<float>(y);
    for (int x = 0; x < depth.cols; ++x) {
      std::uint32_t bits;
      std::memcpy(&bits, &row[x], sizeof bits);
      digest = (digest ^ bits) * 0x100000001b3ull;
    }
  }
}

// The Kinect paper's Kinect pair: both colour views with depth read back, the depth
// stages (range, projector shadows, wash-out, interference, noise,
// disparity steps) and the colour camera effects, at 320x240 (what the Kinect paper
// recorded; the default) and 640x480 (the device's own), along the trail at
// dusk (the Kinects' light).
void BM_KinectPair(benchmark::State& state) {
  const trail::specs::Scenario scenario = DuskOf(static_cast<int>(state.range(0)));
  const trail::worlds::World world = trail::worlds::World::Generate(scenario.world);
  trail::render::Renderer renderer(world, scenario.light);
  trail::specs::KinectSpec ls = trail::specs::KinectLeft(), rs = trail::specs::KinectRight();
  ls.width = rs.width = static_cast<int>(state.range(1));
  ls.height = rs.height = ls.width * 3 / 4;
  trail::sensors::Kinect left(ls, 1), right(rs, 2);
  const std::vector<Eigen::Isometry3d> poses = VehiclePoses(world);
  size_t i = 0;
  double valid = 0;
  // FNV-1a over every 20th pair's measured depth: a change meant to be pure
  // speed must leave it as it was (--benchmark_format=json reads it whole).
  std::uint64_t digest = 0xcbf29ce484222325ull;
  for (auto _ : state) {
    const Eigen::Isometry3d& X_WV = poses[i++ % poses.size()];
    renderer.SetRobotPose(X_WV);
    const auto frames = trail::sensors::Kinect::CaptureTogether(renderer, X_WV, {&left, &right}, {&right, &left});
    valid += frames[0].valid_fraction + frames[1].valid_fraction;
    if (i % 20 == 1)
      for (const auto& frame : frames) DigestDepth(frame.depth, digest);
  }
  state.counters["valid"] = valid / (2.0 * static_cast<double>(state.iterations()));
  state.counters["depth_digest"] = static_cast<double>(digest & 0xffffffu);
  state.SetLabel(state.range(0) == 0 ? "field (default)" : "forest");
}
BENCHMARK(BM_KinectPair)
    ->ArgNames({"world", "w"})
    ->Args({0, 320})
    ->Args({1, 320})
    ->Args({1, 640})
    ->Iterations(kWalkFrames)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

// The depth stage alone (`Kinect::MeasureDepth`: range, projector shadows,
// wash-out, the other Kinect's interference, noise, disparity steps) on the
// left Kinect's views of 40 places of the dusk walk above (rendered before
// the clock starts), the right one interfering; one depth image an
// iteration. `depth_digest` as above, over every image.
void BM_KinectDepth(benchmark::State& state) {
  const trail::specs::Scenario scenario = DuskOf(static_cast<int>(state.range(0)));
  const trail::worlds::World world = trail::worlds::World::Generate(scenario.world);
  trail::render::Renderer renderer(world, scenario.light);
  const trail::specs::KinectSpec ls = trail::specs::KinectLeft(), rs = trail::specs::KinectRight();
  trail::sensors::Kinect left(ls, 1);
  const Eigen::Isometry3d X_CO = ls.Mount().inverse() * rs.Mount();
  const std::vector<Eigen::Isometry3d> poses = VehiclePoses(world);
  std::vector<trail::render::RenderedView> views;
  for (int i = 0; i < kWalkFrames; i += kWalkFrames / 40) {
    renderer.SetRobotPose(poses[static_cast<size_t>(i)]);
    trail::render::ViewRequest view;
    view.X_WC = poses[static_cast<size_t>(i)] * ls.Mount();
    view.k = ls.intrinsics();
    view.near_m = 0.05;
    view.far_m = 30.0;
    view.with_depth = true;
    views.push_back(renderer.Render({view}).front());
  }
  size_t i = 0;
  std::uint64_t digest = 0xcbf29ce484222325ull;
  for (auto _ : state) {
    const trail::render::RenderedView& v = views[i++ % views.size()];
    DigestDepth(left.MeasureDepth(v.depth, v.sun_ir, &X_CO, &rs), digest);
  }
  state.counters["depth_digest"] = static_cast<double>(digest & 0xffffffu);
  state.SetLabel(state.range(0) == 0 ? "field (default)" : "forest");
}
BENCHMARK(BM_KinectDepth)->ArgName("world")->Arg(0)->Arg(1)->Iterations(2000)->Unit(benchmark::kMicrosecond);

}  // namespace

namespace {

// The machine's phase, for reading the figures above: a fixed llvmpipe
// workload with no trailbed code in it but the context. An 80 x 80 grid of
// quads (12.8 k triangles of 8 x 6 pixels, each vertex's colour from its
// index) over a 640x480 framebuffer with a depth test, drawn and read
// back. Its time moves only with the machine (this host's CPUs are shared:
// in one session it ran at half its usual speed for minutes); a renderer
// figure is comparable to another one only where this one is too.
constexpr const char* kReferenceVs = R"(#version 330 core
out vec3 v_colour;
void main() {
  const ivec2 corner[6] = ivec2[6](ivec2(0, 0), ivec2(1, 0), ivec2(0, 1), ivec2(1, 0), ivec2(1, 1), ivec2(0, 1));
  int quad = gl_VertexID / 6;
  ivec2 p = ivec2(quad % 80, quad / 80) + corner[gl_VertexID % 6];
  gl_Position = vec4(vec2(p) / 40.0 - 1.0, float(quad % 7) / 7.0 - 0.5, 1.0);
  v_colour = fract(vec3(p.x, p.y, quad) * vec3(0.13, 0.29, 0.071));
}
)";
constexpr const char* kReferenceFs = R"(#version 330 core
in vec3 v_colour;
layout(location = 0) out vec4 o_colour;
void main() { o_colour = vec4(v_colour, 1.0); }
)";

GLuint CompiledShader(GLenum kind, const char* source) {
  const GLuint shader = glCreateShader(kind);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) throw std::runtime_error("bench_renderer: the reference workload's shader does not compile");
  return shader;
}

void BM_LlvmpipeReference(benchmark::State& state) {
  trail::render::GlContext context;
  const GLuint program = glCreateProgram();
  const GLuint vs = CompiledShader(GL_VERTEX_SHADER, kReferenceVs), fs = CompiledShader(GL_FRAGMENT_SHADER, kReferenceFs);
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) throw std::runtime_error("bench_renderer: the reference workload's program does not link");
  constexpr int kWidth = 640, kHeight = 480;
  GLuint fbo = 0, colour = 0, depth = 0, vao = 0;
  glGenRenderbuffers(1, &colour);
  glBindRenderbuffer(GL_RENDERBUFFER, colour);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, kWidth, kHeight);
  glGenRenderbuffers(1, &depth);
  glBindRenderbuffer(GL_RENDERBUFFER, depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, kWidth, kHeight);
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  glViewport(0, 0, kWidth, kHeight);
  glEnable(GL_DEPTH_TEST);
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glUseProgram(program);
  std::vector<unsigned char> pixels(4 * kWidth * kHeight);
  for (auto _ : state) {
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDrawArrays(GL_TRIANGLES, 0, 80 * 80 * 6);
    glReadPixels(0, 0, kWidth, kHeight, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
    benchmark::DoNotOptimize(pixels.data());
  }
  glDeleteVertexArrays(1, &vao);
  glDeleteFramebuffers(1, &fbo);
  glDeleteRenderbuffers(1, &colour);
  glDeleteRenderbuffers(1, &depth);
  glDeleteProgram(program);
}
BENCHMARK(BM_LlvmpipeReference)->Iterations(400)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
