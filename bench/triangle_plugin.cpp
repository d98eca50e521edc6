// The built-in triangle tracker wrapped as a plugin (trail/robot/plugin.hpp),
// for bench_loop: the loop's speed with a plugin against the built-in one
// doing the same work. Takes the scenario's tracker options from its
// config: {"seed": S} (the rest default, as the default scenario's).
#include <nlohmann/json.hpp>

#include "trail/robot/plugin.hpp"
#include "trail/robot/rigs.hpp"

namespace {

trail::tracker::PinholeCamera CameraOf(const trail::robot::CameraInfo& c) {
  trail::tracker::PinholeCamera p;
  p.width = c.width;
  p.height = c.height;
  p.fx = c.fx;
  p.fy = c.fy;
  p.cx = c.cx;
  p.cy = c.cy;
  p.X_VC = c.X_VC;
  return p;
}

trail::tracker::TriangleTrackerOptions OptionsOf(const trail::robot::PluginContext& context) {
  trail::tracker::TriangleTrackerOptions o;
  o.seed = nlohmann::json::parse(context.config_json).value("seed", o.seed);
  return o;
}

class TrianglePlugin final : public trail::robot::TriangleRig {
 public:
  explicit TrianglePlugin(const trail::robot::PluginContext& context)
      : TriangleRig(OptionsOf(context), trail::tracker::PlannerOptions{}, CameraOf(*context.camera)) {}
};

}  // namespace

TRAILBED_PLUGIN(TrianglePlugin)
