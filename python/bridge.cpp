// The Python bridge: a robot software plugin (trail/robot/plugin.hpp) that
// runs a Python class inside the bed's own loop (`robot_software.python:
// module:Class`, `trailbed run --robot python:module:Class`). The
// interpreter is embedded once per process and never finalised; every call
// takes the GIL on the loop's software thread.
//
// The class: Class(config: dict, rig: dict) with step(obs) returning
// (v_mps, omega_radps) or {"command": (v, omega), "trail": bool,
// "likelihood": float, "trace": [...]}; optional reset(), overlap(truth)
// -> float, and the attributes frames ("camera", "fisheye" or "kinects")
// and trace_columns (docs/your-robot-software.md).

#include <dlfcn.h>
#include <pybind11/embed.h>
#include <pybind11/stl.h>

#include <mutex>
#include <stdexcept>
#include <string>

#include "observation.hpp"
#include "trail/robot/plugin.hpp"

namespace {

namespace py = pybind11;
using trail::robot::FrameSource;

void EnsureInterpreter() {
  static std::once_flag once;
  std::call_once(once, [] {
    // numpy's and OpenCV's extension modules find Python's symbols in the
    // global scope; the bed loads this bridge with local symbols.
    dlopen(TRAILBED_LIBPYTHON, RTLD_NOW | RTLD_GLOBAL);
    py::initialize_interpreter(false);
    PyEval_SaveThread();  // the GIL is taken by each call, on its thread
  });
}

py::list Matrix(const Eigen::Isometry3d& X) {
  py::list rows;
  for (int r = 0; r < 4; ++r) {
    py::list row;
    for (int c = 0; c < 4; ++c) row.append(X.matrix()(r, c));
    rows.append(row);
  }
  return rows;
}

py::dict CameraDict(const trail::robot::CameraInfo& c) {
  py::dict d;
  d["width"] = c.width;
  d["height"] = c.height;
  d["fx"] = c.fx;
  d["fy"] = c.fy;
  d["cx"] = c.cx;
  d["cy"] = c.cy;
  d["X_VC"] = Matrix(c.X_VC);
  return d;
}

class PythonSoftware final : public trail::robot::RobotSoftware {
 public:
  explicit PythonSoftware(const trail::robot::PluginContext& context)
      : entry_(context.entry), scenario_(context.scenario_name) {
    EnsureInterpreter();
    py::gil_scoped_acquire gil;
    Guard("import", [&] {
      const size_t colon = entry_.find(':');
      const std::string module = entry_.substr(0, colon), name = entry_.substr(colon + 1);
      py::module_ sys = py::module_::import("sys");
      py::list path = sys.attr("path");
      // The scenario's folders first, nearest first (a suite's world file
      // sits in its output; the module beside the user's file).
      for (auto d = context.scenario_dirs.rbegin(); d != context.scenario_dirs.rend(); ++d)
        if (!d->empty()) path.insert(0, *d);
      py::object config = py::module_::import("json").attr("loads")(context.config_json);
      py::dict rig;
      rig["scenario"] = context.scenario_name;
      rig["rate_hz"] = context.rate_hz;
      rig["seed"] = context.seed;
      if (context.camera) rig["camera"] = CameraDict(*context.camera);
      py::list kinects, lidars;
      for (const auto& k : context.kinects) kinects.append(CameraDict(k));
      for (const auto& l : context.lidars) {
        py::dict d;
        d["name"] = l.name;
        d["sagittal"] = l.sagittal;
        d["X_VS"] = Matrix(l.X_VS);
        lidars.append(d);
      }
      rig["kinects"] = kinects;
      rig["lidars"] = lidars;
      object_ = py::module_::import(module.c_str()).attr(name.c_str())(config, rig);
      const std::string frames = py::str(py::getattr(object_, "frames", py::str("camera")));
      if (frames == "camera") frames_ = FrameSource::kForwardCamera;
      else if (frames == "fisheye") frames_ = FrameSource::kFisheyePair;
      else if (frames == "kinects") frames_ = FrameSource::kKinects;
      else throw std::invalid_argument("frames = '" + frames + "' is invalid: must be camera, fisheye or kinects");
      columns_ = py::getattr(object_, "trace_columns", py::list()).cast<std::vector<std::string>>();
      return 0;
    });
  }
  ~PythonSoftware() override {
    py::gil_scoped_acquire gil;
    object_ = py::object();
  }

  FrameSource Frames() const override { return frames_; }
  std::vector<std::string> TraceColumns() const override { return columns_; }

  trail::robot::SoftwareOutput Step(const trail::robot::Measurements& m) override {
    py::gil_scoped_acquire gil;
    return Guard("step", [&] {
      trail::robot::SoftwareOutput out;
      out.cue = "python";
      out.trail = true;
      out.likelihood = 1;
      py::object r = object_.attr("step")(trail::python::Observation(m));
      py::object command = r;
      if (py::isinstance<py::dict>(r)) {
        py::dict d = r;
        command = d["command"];
        if (d.contains("trail")) out.trail = d["trail"].cast<bool>();
        if (d.contains("likelihood")) out.likelihood = d["likelihood"].cast<double>();
        if (d.contains("trace")) out.trace = d["trace"].cast<std::vector<double>>();
      }
      const auto [v, omega] = command.cast<std::pair<double, double>>();
      out.command = {v, omega};
      if (out.trace.size() != columns_.size())
        throw std::invalid_argument("step returned " + std::to_string(out.trace.size()) + " trace values for " +
                                    std::to_string(columns_.size()) + " trace_columns");
      return out;
    });
  }
  void Reset() override {
    py::gil_scoped_acquire gil;
    Guard("reset", [&] {
      if (py::hasattr(object_, "reset")) object_.attr("reset")();
      return 0;
    });
  }
  double Overlap(const trail::robot::Truth& truth) const override {
    py::gil_scoped_acquire gil;
    return Guard("overlap", [&] {
      if (!py::hasattr(object_, "overlap")) return 0.0;
      py::dict t;
      if (!truth.camera_mask.empty()) t["mask"] = trail::python::ArrayOf(truth.camera_mask);
      py::dict state;
      state["w"] = truth.state.w;
      state["kappa"] = truth.state.kappa;
      state["dx"] = truth.state.dx;
      state["theta"] = truth.state.theta;
      t["trail_state"] = state;
      return object_.attr("overlap")(t).cast<double>();
    });
  }
  cv::Mat Overlay(const trail::robot::Measurements&, const trail::robot::Truth&, const std::string&) const override {
    return {};
  }

 private:
  // A Python exception as an error naming the scenario, the class and the
  // call, with Python's own message and traceback.
  template <class F>
  auto Guard(const char* call, F&& f) const -> decltype(f()) {
    try {
      return f();
    } catch (py::error_already_set& e) {
      throw std::runtime_error("scenario " + scenario_ + ": " + entry_ + "." + call + " raised " + e.what());
    } catch (const py::cast_error& e) {
      throw std::runtime_error("scenario " + scenario_ + ": " + entry_ + "." + call +
                               " returned something else than documented (" + e.what() + ")");
    }
  }

  std::string entry_, scenario_;
  py::object object_;
  FrameSource frames_{FrameSource::kForwardCamera};
  std::vector<std::string> columns_;
};

}  // namespace

TRAILBED_PLUGIN(PythonSoftware)
