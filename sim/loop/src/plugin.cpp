#include "trail/loop/plugin.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include "trail/common/random.hpp"
#include "trail/common/validation.hpp"
#include "trail/robot/plugin.hpp"

namespace trail::loop {
namespace {

using common::InputError;
using robot::PluginAbi;
using robot::RobotSoftware;

using AbiFn = void (*)(PluginAbi*);
using CreateFn = RobotSoftware* (*)(const robot::PluginContext*);
using DestroyFn = void (*)(RobotSoftware*);

const char* SourceName(robot::FrameSource f) {
  switch (f) {
    case robot::FrameSource::kForwardCamera: return "the forward camera (tracker.kind: triangle)";
    case robot::FrameSource::kFisheyePair: return "the fisheye pair (tracker.kind: arc)";
    case robot::FrameSource::kKinects: return "the Kinects (tracker.kind: kinect)";
  }
  return "?";
}

std::string AbiText(const PluginAbi& a) {
  return "interface " + std::to_string(a.interface_version) + ", C++ ABI " + std::to_string(a.cxx_abi) +
         ", C++ library " + std::to_string(a.stdlib) + ", OpenCV " + std::to_string(a.opencv_major) + "." +
         std::to_string(a.opencv_minor) + ", type sizes " + std::to_string(a.measurements_size) + "/" +
         std::to_string(a.truth_size) + "/" + std::to_string(a.output_size) + "/" + std::to_string(a.context_size);
}

bool SameAbi(const PluginAbi& a, const PluginAbi& b) {
  return a.interface_version == b.interface_version && a.cxx_abi == b.cxx_abi && a.stdlib == b.stdlib &&
         a.opencv_major == b.opencv_major && a.opencv_minor == b.opencv_minor &&
         a.measurements_size == b.measurements_size && a.truth_size == b.truth_size &&
         a.output_size == b.output_size && a.context_size == b.context_size;
}

robot::CameraInfo InfoOf(const tracker::PinholeCamera& c) {
  robot::CameraInfo i;
  i.width = c.width;
  i.height = c.height;
  i.fx = c.fx;
  i.fy = c.fy;
  i.cx = c.cx;
  i.cy = c.cy;
  i.X_VC = c.X_VC;
  return i;
}

// The plugin's software behind the bed's interface: every call guarded, so
// that what the plugin throws names it; the library stays loaded while the
// software lives.
class PluginSoftware final : public RobotSoftware {
 public:
  PluginSoftware(std::shared_ptr<void> library, RobotSoftware* inner, DestroyFn destroy, std::string path)
      : library_(std::move(library)), inner_(inner), destroy_(destroy), path_(std::move(path)) {}
  ~PluginSoftware() override { destroy_(inner_); }

  robot::FrameSource Frames() const override {
    return Guard("Frames", [&] { return inner_->Frames(); });
  }
  std::vector<std::string> TraceColumns() const override {
    return Guard("TraceColumns", [&] { return inner_->TraceColumns(); });
  }
  robot::SoftwareOutput Step(const robot::Measurements& m) override {
    return Guard("Step", [&] { return inner_->Step(m); }, m.t_s);
  }
  void Reset() override {
    Guard("Reset", [&] {
      inner_->Reset();
      return 0;
    });
  }
  double Overlap(const robot::Truth& truth) const override {
    return Guard("Overlap", [&] { return inner_->Overlap(truth); });
  }
  cv::Mat Overlay(const robot::Measurements& m, const robot::Truth& truth, const std::string& caption) const override {
    return Guard("Overlay", [&] { return inner_->Overlay(m, truth, caption); });
  }

 private:
  // The call's name (and the frame's time) are put into words only when it
  // throws: nothing is formatted on the way of a tick.
  template <class F>
  auto Guard(const char* call, F&& f, double t_s = -1) const -> decltype(f()) {
    auto where = [&] {
      std::string w = path_ + ": the robot software plugin threw in " + call;
      if (t_s >= 0) {
        char at[48];
        std::snprintf(at, sizeof at, " at t = %.3f s", t_s);
        w += at;
      }
      return w;
    };
    try {
      return f();
    } catch (const std::exception& e) {
      throw std::runtime_error(where() + ": " + e.what());
    } catch (...) {
      throw std::runtime_error(where() + " (not a std::exception)");
    }
  }
  std::shared_ptr<void> library_;
  RobotSoftware* inner_;
  DestroyFn destroy_;
  std::string path_;
};

}  // namespace

namespace {

// The Python bridge beside this trailbed: build/python in a build tree,
// lib/trailbed when installed (TRAILBED_PYTHON_BRIDGE overrides).
std::string PythonBridge() {
  if (const char* env = std::getenv("TRAILBED_PYTHON_BRIDGE")) return env;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe").parent_path();
  const char* name = "libtrailbed_python_bridge.so";
  for (const std::filesystem::path& p : {exe / ".." / ".." / "python" / name, exe / ".." / "lib" / "trailbed" / name,
                                         exe / ".." / "lib64" / "trailbed" / name})
    if (std::filesystem::is_regular_file(p)) return p.lexically_normal().string();
  throw InputError(std::string("robot_software.python: the bed's Python bridge (") + name +
                   ") is not beside this trailbed: build it with TRAIL_PYTHON=ON (pybind11), or set "
                   "TRAILBED_PYTHON_BRIDGE to it");
}

}  // namespace

std::unique_ptr<RobotSoftware> LoadPlugin(const specs::Scenario& s, const RigCalibration& c) {
  const bool python = !s.robot_software.python.empty();
  const std::string path = python ? PythonBridge() : s.robot_software.plugin;
  const std::string key = python ? "robot_software.python " + s.robot_software.python + " (through " + path + "): "
                                 : path + ": robot_software.plugin: ";
  // RTLD_LOCAL: two plugins (or a plugin and the bed) never see each
  // other's symbols; RTLD_NOW: a missing symbol is found here, not mid-run.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    throw InputError(key + "cannot be loaded (" + std::string(why ? why : "unknown reason") + ")");
  }
  std::shared_ptr<void> library(handle, [](void* h) { dlclose(h); });
  auto symbol = [&](const char* name) {
    dlerror();
    void* p = dlsym(handle, name);
    if (!p)
      throw InputError(key + "not a trailbed plugin: no symbol " + name +
                       " (export the software with TRAILBED_PLUGIN(Class) from trail/robot/plugin.hpp)");
    return p;
  };
  const auto abi_of = reinterpret_cast<AbiFn>(symbol("trailbed_plugin_abi"));
  const auto create = reinterpret_cast<CreateFn>(symbol("trailbed_plugin_create"));
  const auto destroy = reinterpret_cast<DestroyFn>(symbol("trailbed_plugin_destroy"));
  PluginAbi theirs;
  abi_of(&theirs);
  const PluginAbi ours = robot::CurrentPluginAbi();
  if (!SameAbi(theirs, ours))
    throw InputError(key + "built for another trailbed (" + AbiText(theirs) + "; this one: " + AbiText(ours) +
                     "): rebuild it against this trailbed's installed package");

  robot::PluginContext context;
  context.config_json = s.robot_software.config.json;
  context.entry = s.robot_software.python;
  context.scenario_name = s.name;
  context.scenario_dir = s.files.empty() ? std::string() : std::filesystem::path(s.files.front()).parent_path().string();
  for (const std::string& f : s.files) {
    const std::string dir = std::filesystem::path(f).parent_path().string();
    if (std::find(context.scenario_dirs.begin(), context.scenario_dirs.end(), dir) == context.scenario_dirs.end())
      context.scenario_dirs.push_back(dir);
  }
  context.rate_hz = s.tracker_rate_hz;
  context.seed = common::StreamSeed(s.seed, "robot_software");
  if (c.camera) context.camera = InfoOf(*c.camera);
  for (const tracker::PinholeCamera& k : c.kinects) context.kinects.push_back(InfoOf(k));
  context.lidars = c.lidars;
  RobotSoftware* made = nullptr;
  try {
    made = create(&context);
  } catch (const std::exception& e) {
    throw InputError(key + "its software could not be made from robot_software.config: " + e.what());
  } catch (...) {
    throw InputError(key + "its software could not be made (it threw something that is not a std::exception)");
  }
  if (!made) throw InputError(key + "its factory returned no software");
  auto software = std::make_unique<PluginSoftware>(library, made, destroy, path);
  const robot::FrameSource wanted = FrameSourceOf(s.tracker_kind);
  if (software->Frames() != wanted)
    throw InputError(key + "it runs on " + SourceName(software->Frames()) + ", but the scenario's rig gives " +
                     SourceName(wanted) + ": set tracker.kind to match");
  return software;
}

}  // namespace trail::loop
