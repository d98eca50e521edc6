// `import trailbed`: the bed's closed loop stepped from Python, one tick of
// the robot software at a time (trail/loop/stepped_loop.hpp):
//   sim = trailbed.Sim("scenario.yaml")
//   obs = sim.reset(seed=1)
//   obs, info = sim.step((v_mps, omega_radps))
// Pictures reach Python as numpy arrays over the bed's own buffers, not
// copies.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "trail/common/validation.hpp"
#include "trail/loop/stepped_loop.hpp"
#include "trail/scenario/load.hpp"
#include "observation.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace {

namespace fs = std::filesystem;
using trail::loop::SteppedLoop;
using trail::loop::SteppedTick;
using trail::python::ArrayOf;

py::dict Observation(const SteppedTick& t) { return trail::python::Observation(t.measurements); }

py::dict Info(const SteppedTick& t) {
  py::dict info;
  const trail::tracker::TrailState& x = t.truth.state;
  info["trail_state"] = py::dict("w"_a = x.w, "kappa"_a = x.kappa, "dx"_a = x.dx, "theta"_a = x.theta);
  if (!t.truth.camera_mask.empty()) info["mask"] = ArrayOf(t.truth.camera_mask);
  info["pose"] = py::make_tuple(t.frame.x_m, t.frame.y_m, t.frame.yaw_rad);
  info["s_m"] = t.frame.s_m;
  info["lateral_m"] = t.frame.lateral_m;
  info["heading_error_rad"] = t.frame.heading_error_rad;
  info["segment"] = t.frame.segment;
  info["done"] = false;
  info["failure_reason"] = py::none();
  return info;
}

class Sim {
 public:
  explicit Sim(std::string scenario) : path_(std::move(scenario)) {
    if (!fs::is_regular_file(path_)) throw trail::common::InputError(path_ + ": scenario file not found");
    trail::scenario::LoadScenario(path_);  // bad input now, not at reset
  }

  // Starts a run on world `seed` (None: the file's own seed).
  py::dict Reset(std::optional<std::uint64_t> seed) {
    py::gil_scoped_release unlocked;
    loop_.reset();
    trail::specs::Scenario s;
    if (seed) {
      s = trail::scenario::LoadPopulationWorld(path_, *seed);
    } else {
      s = trail::scenario::LoadScenario(path_);
    }
    loop_ = std::make_unique<SteppedLoop>(s);
    last_ = loop_->Next();
    if (!last_) throw std::runtime_error(path_ + ": the run ended before its first tick");
    py::gil_scoped_acquire locked;
    return Observation(*last_);
  }

  py::dict Current() const {
    if (!last_) throw std::runtime_error("trailbed.Sim.observation: no tick (call reset(), or the run is over)");
    return Observation(*last_);
  }

  // One tick: the command for the last observation; the next observation
  // and what is true of it.
  py::tuple Step(std::pair<double, double> action) {
    if (!loop_) throw std::runtime_error("trailbed.Sim.step: call reset() first");
    if (!last_) throw std::runtime_error("trailbed.Sim.step: the run is over (info['done']); call reset()");
    std::optional<SteppedTick> next;
    {
      py::gil_scoped_release unlocked;
      loop_->Answer({{action.first, action.second}, true, 1.0});
      next = loop_->Next();
    }
    if (!next) {
      py::dict info = Info(*last_);
      info["done"] = true;
      const auto& r = loop_->result();
      if (r) {
        info["failure_reason"] = std::string(trail::specs::Name(r->failure_reason));
        info["autonomous_distance_m"] = r->autonomous_distance_m;
      }
      py::dict obs = Observation(*last_);
      last_.reset();
      return py::make_tuple(obs, info);
    }
    last_ = std::move(next);
    return py::make_tuple(Observation(*last_), Info(*last_));
  }

 private:
  std::string path_;
  std::unique_ptr<SteppedLoop> loop_;
  std::optional<SteppedTick> last_;
};

}  // namespace

PYBIND11_MODULE(trailbed, m) {
  m.doc() = "trailbed: the closed-loop trail-following test bed, stepped from Python";
  py::register_exception<trail::common::InputError>(m, "InputError", PyExc_ValueError);
  py::class_<Sim>(m, "Sim", "A scenario's closed loop, one tick of the robot software per step")
      .def(py::init<std::string>(), "scenario"_a)
      .def("reset", &Sim::Reset, "seed"_a = py::none(),
           "Start a run (on world `seed`, else the file's); returns the first observation")
      .def("step", &Sim::Step, "action"_a,
           "(v_mps, omega_radps) for the last observation; returns (observation, info)")
      .def("observation", &Sim::Current, "The last observation again (its pictures as views, not copies)");
}
