#include "trail/loop/dataset.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <mutex>
#include <numbers>
#include <atomic>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "png_encoder.hpp"
#include "workers.hpp"
#include "trail/common/files.hpp"
#include "trail/common/json_text.hpp"
#include "trail/common/output.hpp"
#include "trail/common/random.hpp"
#include "trail/common/validation.hpp"
#include "trail/render/renderer.hpp"
#include "trail/scenario/load.hpp"
#include "trail/scenario/overrides.hpp"
#include "trail/scenario/strict_yaml.hpp"
#include "trail/sensors/camera.hpp"
#include "trail/sensors/camera_effects.hpp"
#include "trail/sensors/snapshot.hpp"
#include "trail/worlds/world.hpp"

namespace trail::loop {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kCommand = "dataset";

// The mask colours, in the Freiburg Forest palette (RGB). The renderer
// knows the trail's tread exactly; the rest is told apart by geometry: no
// depth is the sky, a surface on the terrain is ground, anything standing
// above it (trees, bushes, rocks, logs, the bridge's timbers) vegetation.
const MaskClass kTrail{"trail", 170, 170, 170, "the trail's tread, as the renderer draws it"};
const MaskClass kSky{"sky", 0, 120, 255, "no surface within the camera's far plane"};
const MaskClass kGround{"grass", 0, 255, 0, "the terrain beside the trail (grass, leaf litter, snow)"};
const MaskClass kAbove{"vegetation", 102, 102, 51,
                       "anything standing above the terrain: trees, bushes, rocks, logs, the bridge"};

double WallSeconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

std::uint64_t TextDigest(const std::string& text, std::uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

// The build that renders: the executable's bytes (the bed's libraries are
// linked into it), so a set resumed by another build is made again.
std::uint64_t ExecutableDigest() {
  std::ifstream in("/proc/self/exe", std::ios::binary);
  std::uint64_t h = 1469598103934665603ull;
  std::vector<char> chunk(1 << 20);
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    for (std::streamsize i = 0; i < in.gcount(); ++i) h = (h ^ static_cast<unsigned char>(chunk[static_cast<size_t>(i)])) * 1099511628211ull;
  }
  return h;
}

std::string HexDigest(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// The keys drawn for each world, read from the vary file.
using Variation = scenario::VaryFile;

Variation ReadVariation(const std::string& path) { return path.empty() ? Variation{} : scenario::ReadVaryFile(path); }

// World i of the set.
struct WorldPlan {
  int index{0};
  std::string name;      // w00012_summer_forest
  std::string base;      // the scenario file it is made from
  std::uint64_t seed{0};
  std::vector<std::string> values;  // one per varied key
  int frames{0};
};

std::vector<WorldPlan> PlanWorlds(const DatasetOptions& o, const std::vector<std::string>& names,
                                  const Variation& variation) {
  const long total_worlds = (o.frames + o.frames_per_world - 1) / o.frames_per_world;
  std::vector<WorldPlan> plan;
  for (long i = 0; i < total_worlds; ++i) {
    WorldPlan w;
    w.index = static_cast<int>(i);
    const size_t f = static_cast<size_t>(i) % o.scenarios.size();
    char name[160];
    std::snprintf(name, sizeof name, "w%05ld_%s", i, names[f].c_str());
    w.name = name;
    w.base = o.scenarios[f];
    const std::string id = std::to_string(i);
    // World seeds below 2^31 (any YAML reader's integer), from the set's seed.
    w.seed = common::StreamSeed(o.seed, "dataset/world/" + id) >> 33;
    common::Rng draws(common::StreamSeed(o.seed, "dataset/draw/" + id));
    w.values = scenario::DrawValues(variation.keys, draws);
    w.frames = static_cast<int>(std::min<long>(o.frames_per_world, o.frames - i * o.frames_per_world));
    plan.push_back(w);
  }
  return plan;
}

// The keys written into world w's scenario.
std::vector<std::pair<std::string, std::string>> WorldKeys(const DatasetOptions& o, const Variation& variation,
                                                           const std::vector<std::string>& values, std::uint64_t seed) {
  std::vector<std::pair<std::string, std::string>> keys;
  if (o.width > 0) {
    keys.emplace_back("camera.width", std::to_string(o.width));
    keys.emplace_back("camera.height", std::to_string(o.height));
  }
  for (size_t k = 0; k < variation.keys.size(); ++k) keys.emplace_back(variation.keys[k].key, values[k]);
  keys.emplace_back("world.seed", std::to_string(seed));
  return keys;
}

// What decides a world's frames besides its scenario: the options that
// reach its pictures (not --frames, so a set grows by more worlds).
nlohmann::json FramePlan(const DatasetOptions& o) {
  return {{"frames_per_world", o.frames_per_world},
          {"size", {o.width, o.height}},
          {"seed", o.seed},
          {"max_lateral_m", o.max_lateral_m},
          {"max_heading_deg", o.max_heading_deg},
          {"settle_frames", o.settle_frames},
          {"image_format", o.image_format},
          {"jpeg_quality", o.jpeg_quality}};
}

void CheckOptions(const DatasetOptions& o) {
  if (o.scenarios.empty()) throw common::InputError("dataset: give at least one scenario file");
  common::Require(o.frames >= 1 && o.frames <= 10000000, "--frames", static_cast<double>(o.frames),
                  "must be in [1, 10000000]");
  common::Require(o.frames_per_world >= 1 && o.frames_per_world <= 10000, "--frames-per-world", o.frames_per_world,
                  "must be in [1, 10000]");
  common::Require(o.max_lateral_m >= 0 && o.max_lateral_m <= 5, "--lateral", o.max_lateral_m, "must be in [0, 5]");
  common::Require(o.max_heading_deg >= 0 && o.max_heading_deg <= 60, "--heading", o.max_heading_deg,
                  "must be in [0, 60]");
  common::Require(o.settle_frames >= 1 && o.settle_frames <= 200, "--settle", o.settle_frames, "must be in [1, 200]");
  common::Require(o.image_format == "jpg" || o.image_format == "png", "--format", o.image_format,
                  "must be one of: jpg, png");
  common::Require(o.jpeg_quality >= 1 && o.jpeg_quality <= 100, "--jpeg-quality", o.jpeg_quality,
                  "must be in [1, 100]");
  common::Require((o.width == 0 && o.height == 0) || (o.width >= 16 && o.width <= 4096 && o.height >= 16 &&
                                                      o.height <= 4096),
                  "--size", std::to_string(o.width) + "x" + std::to_string(o.height),
                  "must be WxH, each in [16, 4096]");
  common::Require(o.shard_count >= 1 && o.shard_index >= 0 && o.shard_index < o.shard_count, "--shard",
                  std::to_string(o.shard_index + 1) + "/" + std::to_string(o.shard_count), "must be K/N, 1 <= K <= N");
}

// Every scenario with the vary file's extremes (each range's low and high
// end, each listed value) written and read in a scratch folder: a bad key
// or value stops the set before anything is written.
void CheckVariation(const DatasetOptions& o, const Variation& v) {
  const common::ScratchFolder scratch("dataset");
  int n = 0;
  for (const std::string& file : o.scenarios) {
    const std::vector<std::vector<std::string>> corners = scenario::VaryCorners(v.keys);
    for (const auto& values : corners) {
      const std::string name = "check_" + std::to_string(n++);
      scenario::WriteOverrideScenario(file, scratch.path().string(), name, 1, WorldKeys(o, v, values, 1), v.overrides,
                                      o.vary_file.empty() ? "--size" : o.vary_file, "a check of the data set's keys");
    }
  }
}

// One frame, rendered; labelled and written on a writer thread.
struct FrameTruth {
  std::string name;
  int frame{0};
  double s_m{0}, lateral_m{0}, heading_offset_rad{0};
  Eigen::Isometry3d X_WV{Eigen::Isometry3d::Identity()}, X_WC{Eigen::Isometry3d::Identity()};
  double width_m{0}, kappa_per_m{0}, dx_m{0}, theta_rad{0};
  double exposure{1};
  double trail_fraction{0}, sky_fraction{0};
};

// A world ready to render: its scenario and its generated world.
struct Prepared {
  WorldPlan plan;
  std::string file;  // its scenario in the set
  specs::Scenario scenario;
  std::unique_ptr<worlds::World> world;
};

std::string EncodeImage(const cv::Mat& image, const std::string& ext, const std::vector<int>& params, const fs::path& file) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(ext, image, bytes, params)) throw std::runtime_error(file.string() + ": cannot encode");
  return std::string(bytes.begin(), bytes.end());
}

// The Freiburg-palette mask (BGR) and the 16-bit depth (mm) of a view.
void LabelView(const render::RenderedView& view, const cv::Mat& rays, const Eigen::Isometry3d& X_WC,
           const worlds::Heightfield& terrain, cv::Mat* mask, cv::Mat* depth_mm, FrameTruth* t) {
  const int h = view.bgr.rows, w = view.bgr.cols;
  mask->create(h, w, CV_8UC3);
  depth_mm->create(h, w, CV_16UC1);
  long trail = 0, sky = 0;
  const Eigen::Matrix3d R = X_WC.linear();
  const Eigen::Vector3d o = X_WC.translation();
  for (int y = 0; y < h; ++y) {
    const float* d = view.depth.ptr<float>(y);
    const unsigned char* tread = view.trail_mask.ptr<unsigned char>(y);
    const cv::Vec2f* ray = rays.ptr<cv::Vec2f>(y);
    cv::Vec3b* m = mask->ptr<cv::Vec3b>(y);
    std::uint16_t* mm = depth_mm->ptr<std::uint16_t>(y);
    for (int x = 0; x < w; ++x) {
      const double z = d[x];
      // 0: the sky, or farther than 16 bits of millimetres hold.
      mm[x] = z > 0 && z < 65.5345 ? static_cast<std::uint16_t>(std::lround(z * 1000.0)) : 0;
      const MaskClass* c;
      if (tread[x]) {
        c = &kTrail;
        ++trail;
      } else if (z <= 0) {
        c = &kSky;
        ++sky;
      } else {
        const Eigen::Vector3d p = o + R * Eigen::Vector3d(ray[x][0] * z, ray[x][1] * z, z);
        // The terrain is drawn coarser with distance: a tolerance that grows.
        c = p.z() - terrain.HeightAt(p.x(), p.y()) < 0.08 + 0.01 * z ? &kGround : &kAbove;
      }
      m[x] = cv::Vec3b(c->b, c->g, c->r);
    }
  }
  t->trail_fraction = static_cast<double>(trail) / (static_cast<double>(w) * h);
  t->sky_fraction = static_cast<double>(sky) / (static_cast<double>(w) * h);
}

// Each pixel's ray as (x/z, y/z) in the camera frame: the lens's
// distortion undone (the tracker's calibrated model, OpenCV's inversion).
cv::Mat PixelRays(const tracker::PinholeCamera& cam) {
  cv::Mat rays(cam.height, cam.width, CV_32FC2);
  std::vector<cv::Point2f> pixels;
  pixels.reserve(static_cast<size_t>(cam.width) * cam.height);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) pixels.emplace_back(static_cast<float>(x), static_cast<float>(y));
  const cv::Matx33d k(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  std::vector<cv::Point2f> undistorted;
  cv::undistortPoints(pixels, undistorted, k, cam.distortion);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const cv::Point2f& p = undistorted[static_cast<size_t>(y) * cam.width + x];
      rays.at<cv::Vec2f>(y, x) = cv::Vec2f(p.x, p.y);
    }
  return rays;
}

// The robot stands upright on the trail (sensors::StandingPose): its
// position and heading (REP 103: x forward, y left, z up).
nlohmann::json RobotPoseJson(const Eigen::Isometry3d& X_WV) {
  const Eigen::Vector3d x = X_WV.linear().col(0);
  return {{"x_m", X_WV.translation().x()},
          {"y_m", X_WV.translation().y()},
          {"z_m", X_WV.translation().z()},
          {"yaw_rad", std::atan2(x.y(), x.x())}};
}

// The camera (OpenCV's frame: z along the optical axis): its position, the
// axis's heading and its downward tilt.
nlohmann::json CameraPoseJson(const Eigen::Isometry3d& X_WC) {
  const Eigen::Vector3d z = X_WC.linear().col(2);
  return {{"x_m", X_WC.translation().x()},
          {"y_m", X_WC.translation().y()},
          {"z_m", X_WC.translation().z()},
          {"yaw_rad", std::atan2(z.y(), z.x())},
          {"tilt_rad", std::asin(std::clamp(-z.z(), -1.0, 1.0))}};
}

nlohmann::json FrameJson(const FrameTruth& t, const std::string& image_ext, const tracker::PinholeCamera& cam) {
  nlohmann::json matrix = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) matrix.push_back(t.X_WC.matrix()(r, c));
  return {{"name", t.name},
          {"frame", t.frame},
          {"rgb", "rgb/" + t.name + image_ext},
          {"mask", "masks/" + t.name + ".png"},
          {"depth", "depth/" + t.name + ".png"},
          {"s_m", t.s_m},
          {"lateral_m", t.lateral_m},
          {"heading_offset_rad", t.heading_offset_rad},
          {"robot", RobotPoseJson(t.X_WV)},
          {"camera", CameraPoseJson(t.X_WC)},
          {"T_world_camera", matrix},
          {"intrinsics", {{"width", cam.width}, {"height", cam.height}, {"fx", cam.fx}, {"fy", cam.fy}, {"cx", cam.cx}, {"cy", cam.cy}}},
          {"trail_state", {{"w_m", t.width_m}, {"kappa_per_m", t.kappa_per_m}, {"dx_m", t.dx_m}, {"theta_rad", t.theta_rad}}},
          {"exposure", t.exposure},
          {"trail_fraction", t.trail_fraction},
          {"sky_fraction", t.sky_fraction}};
}

// Renders world `p`'s frames; writes its files through `writers`; returns
// its frames' records in order.
class WorldWriter {
 public:
  WorldWriter(const DatasetOptions& o, const fs::path& out) : o_(o), out_(out) {
    ext_ = o.image_format == "jpg" ? ".jpg" : ".png";
    if (o.image_format == "jpg")
      rgb_params_ = {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality};
    else
      rgb_params_ = {cv::IMWRITE_PNG_COMPRESSION, 1};
    // Each writer is a thread of its own; rendering has the others.
    in_flight_ = std::max(2u, std::thread::hardware_concurrency());
  }

  nlohmann::json Write(const Prepared& p, const std::function<void()>& frame_done) {
    const specs::Scenario& sc = p.scenario;
    const worlds::World& world = *p.world;
    const worlds::Trail& trail = world.trail();
    const tracker::PinholeCamera calibration = sensors::CalibrationOf(sc.camera);
    fs::create_directories(out_ / "calibration");
    calibration.Save((out_ / "calibration" / (p.plan.name + ".yaml")).string());
    const cv::Mat rays = PixelRays(calibration);
    render::Renderer renderer(world, sc.light);
    sensors::PerspectiveCamera camera(sc.camera);
    // The exposure settles on a quarter-size view of the first place: what
    // it meters (the lower two thirds' mean level, the red/blue balance)
    // does not depend on the size; a sixteenth of the pixels to render.
    specs::CameraSpec small_spec = sc.camera;
    small_spec.width = std::max(16, sc.camera.width / 4);
    small_spec.height = std::max(16, sc.camera.height / 4);
    sensors::PerspectiveCamera small(small_spec);
    sensors::CameraEffects effects(sc.camera.effects, common::StreamSeed(sc.seed, "camera"));
    const Eigen::Isometry3d X_VC = specs::CameraMount(sc.camera);
    common::Rng places(common::StreamSeed(o_.seed, "dataset/places/" + std::to_string(p.plan.index)));
    // Places in even strata along the trail, 5 m from either end, in order
    // (the exposure carried from one to the next as when driving).
    const double first = std::min(5.0, 0.5 * trail.length());
    const double last = std::max(first, trail.length() - 5.0);
    std::vector<FrameTruth> truths(static_cast<size_t>(p.plan.frames));
    std::deque<std::future<void>> pending;
    for (int k = 0; k < p.plan.frames; ++k) {
      FrameTruth& t = truths[static_cast<size_t>(k)];
      char name[200];
      std::snprintf(name, sizeof name, "%s_%03d", p.plan.name.c_str(), k);
      t.name = name;
      t.frame = k;
      t.s_m = first + (last - first) * (k + places.Uniform()) / p.plan.frames;
      t.lateral_m = o_.max_lateral_m * places.Uniform(-1, 1);
      t.heading_offset_rad = o_.max_heading_deg * std::numbers::pi / 180.0 * places.Uniform(-1, 1);
      t.X_WV = sensors::StandingPose(world, t.s_m, t.lateral_m) *
               Eigen::Isometry3d(Eigen::AngleAxisd(t.heading_offset_rad, Eigen::Vector3d::UnitZ()));
      t.X_WC = t.X_WV * X_VC;
      const Eigen::Vector3d forward = t.X_WV.linear().col(0);
      const double yaw = std::atan2(forward.y(), forward.x());
      const worlds::TrailPoint here = trail.Nearest(t.X_WV.translation().head<2>(), t.s_m - 6.0, t.s_m + 6.0);
      const worlds::Trail::LocalState state = trail.StateSeenFrom(here, yaw);
      t.width_m = here.width;
      t.kappa_per_m = state.kappa_per_m;
      t.dx_m = state.dx_m;
      t.theta_rad = state.theta_rad;
      renderer.SetRobotPose(t.X_WV);
      renderer.SetHeadlightPose(t.X_WV);
      auto view = std::make_shared<render::RenderedView>();
      auto picture = std::make_shared<cv::Mat>();
      if (k == 0)
        for (int n = 1; n < o_.settle_frames; ++n) effects.Apply(small.Render(renderer, t.X_WC, effects.exposure()).bgr);
      t.exposure = effects.exposure();
      *view = camera.Render(renderer, t.X_WC, effects.exposure(), true);
      *picture = effects.Apply(view->bgr);
      while (pending.size() >= in_flight_) {
        pending.front().get();
        pending.pop_front();
      }
      pending.push_back(std::async(std::launch::async, [this, view, picture, &rays, &t, &world, frame_done] {
        cv::Mat mask, depth_mm;
        LabelView(*view, rays, t.X_WC, world.terrain(), &mask, &depth_mm, &t);
        const fs::path rgb = out_ / "rgb" / (t.name + ext_), mk = out_ / "masks" / (t.name + ".png"),
                       dp = out_ / "depth" / (t.name + ".png");
        common::WriteFileAtomically(rgb, ext_ == ".png" ? detail::EncodePng(*picture, detail::PngContent::kSmooth)
                                                        : EncodeImage(*picture, ext_, rgb_params_, rgb));
        common::WriteFileAtomically(mk, detail::EncodePng(mask, detail::PngContent::kLabels));
        common::WriteFileAtomically(dp, detail::EncodePng(depth_mm, detail::PngContent::kSmooth));
        if (frame_done) frame_done();
      }));
      common::ThrowIfInterrupted();
    }
    // Every frame written (or the first error) before the world's record.
    for (auto& f : pending) f.wait();
    for (auto& f : pending) f.get();
    nlohmann::json frames = nlohmann::json::array();
    for (const FrameTruth& t : truths) frames.push_back(FrameJson(t, ext_, calibration));
    return frames;
  }

 private:
  const DatasetOptions& o_;
  fs::path out_;
  std::string ext_;
  std::vector<int> rgb_params_;
  size_t in_flight_{2};
};

// The CSV index: one row a frame, the varied keys last.
std::string IndexCsv(const nlohmann::json& worlds) {
  std::ostringstream csv;
  csv.precision(9);
  std::vector<std::string> keys;
  for (const auto& w : worlds)
    for (const auto& [key, value] : w["values"].items())
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
  csv << "name,world,scenario,world_seed,frame,rgb,mask,depth,s_m,lateral_m,heading_offset_rad,"
         "x_m,y_m,z_m,yaw_rad,camera_x_m,camera_y_m,camera_z_m,camera_yaw_rad,camera_tilt_rad,"
         "fx,fy,cx,cy,width,height,trail_w_m,trail_kappa_per_m,trail_dx_m,trail_theta_rad,exposure,"
         "trail_fraction,sky_fraction";
  for (const std::string& k : keys) csv << ',' << k;
  csv << '\n';
  for (const auto& w : worlds)
    for (const auto& f : w["frames"]) {
      const auto& r = f["robot"];
      const auto& c = f["camera"];
      const auto& k = f["intrinsics"];
      const auto& s = f["trail_state"];
      csv << f["name"].get<std::string>() << ',' << w["name"].get<std::string>() << ','
          << w["scenario"].get<std::string>() << ',' << w["seed"].get<std::uint64_t>() << ',' << f["frame"].get<int>()
          << ',' << f["rgb"].get<std::string>() << ',' << f["mask"].get<std::string>() << ','
          << f["depth"].get<std::string>();
      for (const auto* v : {&f["s_m"], &f["lateral_m"], &f["heading_offset_rad"], &r["x_m"], &r["y_m"], &r["z_m"],
                            &r["yaw_rad"], &c["x_m"], &c["y_m"], &c["z_m"], &c["yaw_rad"], &c["tilt_rad"], &k["fx"], &k["fy"], &k["cx"], &k["cy"], &k["width"], &k["height"],
                            &s["w_m"], &s["kappa_per_m"], &s["dx_m"], &s["theta_rad"], &f["exposure"],
                            &f["trail_fraction"], &f["sky_fraction"]})
        csv << ',' << v->get<double>();
      for (const std::string& key : keys) {
        csv << ',';
        if (w["values"].contains(key)) {
          const std::string value = w["values"][key].get<std::string>();
          csv << (value.find_first_of(",\"") == std::string::npos ? value : '"' + value + '"');
        }
      }
      csv << '\n';
    }
  return csv.str();
}

// index.csv, index.json and dataset.json from the worlds' records.
void WriteIndex(const fs::path& out, const nlohmann::json& plan, const nlohmann::json& worlds, long frames_planned,
                int worlds_planned) {
  long frames = 0;
  for (const auto& w : worlds) frames += static_cast<long>(w["frames"].size());
  nlohmann::json classes = nlohmann::json::array();
  for (const MaskClass& c : DatasetMaskClasses())
    classes.push_back({{"name", c.name}, {"rgb", {c.r, c.g, c.b}}, {"what", c.what}});
  common::WriteFileAtomically(out / "index.csv", IndexCsv(worlds));
  common::WriteFileAtomically(out / "index.json", common::JsonText({{"worlds", worlds}}));
  nlohmann::json d = plan;
  d["mask_classes"] = classes;
  d["depth"] = {{"unit", "mm"}, {"format", "16-bit PNG"}, {"along", "the camera's optical axis"},
                {"zero", "the sky, or beyond 65.5 m"}};
  d["frames_written"] = frames;
  d["worlds_written"] = worlds.size();
  d["frames_planned"] = frames_planned;
  d["worlds_planned"] = worlds_planned;
  d["complete"] = frames == frames_planned;
  common::WriteFileAtomically(out / "dataset.json", common::JsonText(d));
}

// A world's scenario in a merged set: its include (relative to where it
// was written) made relative to where it goes.
void PlaceScenario(const fs::path& from, const fs::path& to) {
  std::string text = common::ReadFile(from);
  const std::string tag = "\ninclude: ";
  const size_t at = text.find(tag);
  if (at != std::string::npos) {
    const size_t b = at + tag.size(), e = std::min(text.find('\n', b), text.size());
    const fs::path target = fs::absolute(from.parent_path() / text.substr(b, e - b)).lexically_normal();
    text.replace(b, e - b, target.lexically_relative(fs::absolute(to.parent_path()).lexically_normal()).string());
  }
  common::WriteFileAtomically(to, text);
}


// A world of this shard: its plan, its scenario in the set, the digest of
// what makes its frames, and whether an earlier run finished it.
struct Todo {
  WorldPlan plan;
  std::string file, digest;
  bool kept{false};
};

// Makes the worlds `order` (indices into `todo`) in this process, the next
// one generated on a thread of its own while this one renders; each
// world's record (parts/<name>.json) written once all its frames are.
void MakeWorlds(const DatasetOptions& o, const fs::path& out, const Variation& variation, const std::vector<Todo>& todo,
                const std::vector<size_t>& order, const std::function<void()>& frame_done,
                const std::function<void()>& world_done) {
  auto prepare = [](const Todo& t) {
    Prepared p;
    p.plan = t.plan;
    p.file = t.file;
    p.scenario = scenario::LoadScenario(t.file);
    p.world = std::make_unique<worlds::World>(worlds::World::Generate(p.scenario.world));
    return p;
  };
  WorldWriter writer(o, out);
  std::future<Prepared> next;
  if (!order.empty()) next = std::async(std::launch::async, prepare, std::cref(todo[order[0]]));
  for (size_t n = 0; n < order.size(); ++n) {
    Prepared p = next.get();
    if (n + 1 < order.size()) next = std::async(std::launch::async, prepare, std::cref(todo[order[n + 1]]));
    const nlohmann::json frames = writer.Write(p, frame_done);
    const Todo& t = todo[order[n]];
    nlohmann::json values = nlohmann::json::object();
    for (size_t k = 0; k < variation.keys.size(); ++k) values[variation.keys[k].key] = t.plan.values[k];
    const nlohmann::json record = {{"digest", t.digest},
                                   {"name", t.plan.name},
                                   {"index", t.plan.index},
                                   {"scenario", "scenarios/" + t.plan.name + ".yaml"},
                                   {"base", t.plan.base},
                                   {"seed", t.plan.seed},
                                   {"calibration", "calibration/" + t.plan.name + ".yaml"},
                                   {"values", values},
                                   {"frames", frames}};
    common::WriteFileAtomically(out / "parts" / (t.plan.name + ".json"), common::JsonText(record));
    if (world_done) world_done();
  }
}

}  // namespace

const std::vector<MaskClass>& DatasetMaskClasses() {
  static const std::vector<MaskClass> classes{kTrail, kSky, kGround, kAbove};
  return classes;
}

bool IsDatasetFolder(const std::string& dir) { return common::OutputCommand(dir) == kCommand; }

DatasetSummary WriteDataset(const DatasetOptions& given, const std::function<void(const DatasetProgress&)>& progress) {
  const Clock::time_point start = Clock::now();
  DatasetOptions o = given;
  CheckOptions(o);
  for (std::string& s : o.scenarios) {
    if (!fs::is_regular_file(s)) throw common::InputError(s + ": scenario file not found");
    s = fs::absolute(s).lexically_normal().string();
  }
  // Every input read and checked before anything is written.
  std::vector<std::string> names;
  for (const std::string& s : o.scenarios) names.push_back(scenario::LoadScenario(s).name);
  const Variation variation = ReadVariation(o.vary_file);
  CheckVariation(o, variation);
  common::ClaimOutput(o.out_dir, kCommand);
  const fs::path out(o.out_dir);

  const std::vector<WorldPlan> all = PlanWorlds(o, names, variation);
  std::vector<WorldPlan> mine;
  for (const WorldPlan& w : all)
    if (w.index % o.shard_count == o.shard_index) mine.push_back(w);
  nlohmann::json vary = nlohmann::json::array();
  for (const scenario::VariedKey& k : variation.keys) {
    nlohmann::json key = {{"key", k.key}};
    if (k.has_range)
      key["range"] = {k.lo, k.hi};
    else
      key["values"] = k.values;
    vary.push_back(key);
  }
  nlohmann::json plan = {{"command", kCommand}, {"scenarios", o.scenarios}, {"vary_file", o.vary_file},
                         {"vary", vary},        {"frames", o.frames},       {"shard", {o.shard_index + 1, o.shard_count}},
                         {"frame_plan", FramePlan(o)}};
  const std::string frame_plan = FramePlan(o).dump();
  const std::uint64_t build = ExecutableDigest();

  // Each world's scenario first (they are the set's own files), then
  // which worlds an earlier run finished with the same inputs and build.
  std::vector<Todo> todo;
  for (const WorldPlan& w : mine) {
    Todo t;
    t.plan = w;
    std::string comment = "Written by `trailbed dataset`: world " + std::to_string(w.index) + " (seed " +
                          std::to_string(w.seed) + ") of the set's " + std::to_string(all.size()) + ".";
    t.file = scenario::WriteOverrideScenario(w.base, (out / "scenarios").string(), w.name, w.seed,
                                             WorldKeys(o, variation, w.values, w.seed), variation.overrides,
                                             o.vary_file.empty() ? w.base : o.vary_file, comment);
    t.digest = HexDigest(TextDigest(frame_plan + "\n" + std::to_string(w.frames) + "\n" +
                                  scenario::ResolvedScenarioYaml(t.file),
                              build));
    const fs::path part = out / "parts" / (w.name + ".json");
    if (!o.rerun && fs::is_regular_file(part)) {
      try {
        const nlohmann::json j = nlohmann::json::parse(common::ReadFile(part));
        t.kept = j.value("digest", "") == t.digest && j.contains("frames") &&
                 j["frames"].size() == static_cast<size_t>(w.frames);
      } catch (const std::exception&) {
        t.kept = false;
      }
    }
    todo.push_back(t);
  }

  DatasetSummary summary;
  DatasetProgress state;
  for (const Todo& t : todo) {
    state.frames_total += t.plan.frames;
    if (t.kept) {
      state.frames_done += t.plan.frames;
      ++state.worlds_kept;
      ++state.worlds_done;
    }
  }
  state.worlds_total = static_cast<int>(todo.size());
  summary.worlds = state.worlds_total;
  summary.worlds_kept = state.worlds_kept;
  summary.frames = state.frames_total;
  const long kept_frames = state.frames_done;
  std::atomic<long> made{0};
  std::mutex progress_mutex;
  auto report = [&] {
    std::lock_guard<std::mutex> lock(progress_mutex);
    state.frames_done = kept_frames + made.load();
    state.elapsed_s = WallSeconds(start, Clock::now());
    const long m = made.load();
    state.eta_s = m > 0 ? state.elapsed_s / static_cast<double>(m) * static_cast<double>(state.frames_total - state.frames_done) : -1;
    if (progress) progress(state);
  };

  std::vector<size_t> order;
  for (size_t i = 0; i < todo.size(); ++i)
    if (!todo[i].kept) order.push_back(i);
  int jobs = static_cast<int>(std::min<size_t>(
      static_cast<size_t>(o.jobs > 0 ? o.jobs : std::max(1u, std::thread::hardware_concurrency())), order.size()));
  // A process with threads of its own (a renderer made earlier leaves
  // llvmpipe's) cannot fork safely: a lock one of them holds stays held in
  // the child. It makes the worlds itself, the same files.
  if (jobs > 1 && detail::ThreadsOfThisProcess() > 1) jobs = 1;
  summary.processes = std::max(1, jobs);
  if (jobs <= 1) {
    MakeWorlds(o, out, variation, todo, order, [&] { ++made; report(); }, [&] { ++state.worlds_done; report(); });
  } else {
    detail::RunWorkers(
        jobs, "dataset",
        [&](int job, const std::function<void()>& frame_done, const std::function<void()>& world_done) {
          std::vector<size_t> stripe;
          for (size_t n = static_cast<size_t>(job); n < order.size(); n += static_cast<size_t>(jobs))
            stripe.push_back(order[n]);
          MakeWorlds(o, out, variation, todo, stripe, frame_done, world_done);
        },
        [&] { ++made; report(); }, [&] { ++state.worlds_done; report(); },
        "; the worlds finished are kept: the same command again resumes");
  }
  summary.frames_made = made.load();

  nlohmann::json worlds = nlohmann::json::array();
  for (const Todo& t : todo) {
    nlohmann::json record = nlohmann::json::parse(common::ReadFile(out / "parts" / (t.plan.name + ".json")));
    record.erase("digest");
    worlds.push_back(record);
  }
  long shard_frames = 0;
  for (const Todo& t : todo) shard_frames += t.plan.frames;
  WriteIndex(out, plan, worlds, shard_frames, static_cast<int>(todo.size()));
  summary.wall_s = WallSeconds(start, Clock::now());
  return summary;
}

DatasetSummary MergeDatasets(const std::vector<std::string>& shard_dirs, const std::string& out_dir) {
  if (shard_dirs.empty()) throw common::InputError("merge: give the shards' folders");
  nlohmann::json first_plan;
  std::map<int, std::pair<fs::path, nlohmann::json>> worlds;  // by index
  std::set<int> shards_seen;
  int shard_count = 0;
  for (const std::string& dir : shard_dirs) {
    if (!IsDatasetFolder(dir)) throw common::InputError(dir + ": not a data set's folder (no dataset manifest)");
    const fs::path d(dir);
    if (!fs::is_regular_file(d / "dataset.json") || !fs::is_regular_file(d / "index.json"))
      throw common::InputError(dir + ": the data set is not finished (no dataset.json or index.json)");
    nlohmann::json plan = nlohmann::json::parse(common::ReadFile(d / "dataset.json"));
    const int index = plan["shard"][0].get<int>();
    const int count = plan["shard"][1].get<int>();
    nlohmann::json same = plan;
    for (const char* k : {"shard", "frames_written", "worlds_written", "frames_planned", "worlds_planned", "complete"})
      same.erase(k);
    if (first_plan.is_null()) {
      first_plan = same;
      shard_count = count;
    } else if (same != first_plan || count != shard_count) {
      throw common::InputError(dir + ": a shard of another data set (its options or inputs differ from " +
                               shard_dirs.front() + "'s)");
    }
    if (!shards_seen.insert(index).second) throw common::InputError(dir + ": shard " + std::to_string(index) + " given twice");
    const nlohmann::json index_json = nlohmann::json::parse(common::ReadFile(d / "index.json"));
    for (const auto& w : index_json["worlds"]) {
      const int i = w["index"].get<int>();
      if (worlds.count(i)) throw common::InputError(dir + ": world " + w["name"].get<std::string>() + " is in two shards");
      worlds[i] = {d, w};
    }
  }
  common::ClaimOutput(out_dir, kCommand);
  const fs::path out(out_dir);
  auto place = [](const fs::path& from, const fs::path& to) {
    fs::create_directories(to.parent_path());
    std::error_code e;
    fs::remove(to, e);
    fs::create_hard_link(from, to, e);
    if (e) fs::copy_file(from, to, fs::copy_options::overwrite_existing);
  };
  nlohmann::json merged = nlohmann::json::array();
  long frames = 0;
  for (const auto& [i, entry] : worlds) {
    const auto& [dir, w] = entry;
    PlaceScenario(dir / w["scenario"].get<std::string>(), out / w["scenario"].get<std::string>());
    place(dir / w["calibration"].get<std::string>(), out / w["calibration"].get<std::string>());
    for (const auto& f : w["frames"]) {
      for (const char* k : {"rgb", "mask", "depth"}) place(dir / f[k].get<std::string>(), out / f[k].get<std::string>());
      ++frames;
    }
    place(dir / "parts" / (w["name"].get<std::string>() + ".json"), out / "parts" / (w["name"].get<std::string>() + ".json"));
    merged.push_back(w);
  }
  nlohmann::json plan = first_plan;
  plan["shard"] = {1, 1};
  const long planned = first_plan["frames"].get<long>();
  const int per_world = first_plan["frame_plan"]["frames_per_world"].get<int>();
  WriteIndex(out, plan, merged, planned, static_cast<int>((planned + per_world - 1) / per_world));
  DatasetSummary s;
  s.worlds = static_cast<int>(merged.size());
  s.frames = frames;
  return s;
}

}  // namespace trail::loop
