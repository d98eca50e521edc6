// Plugins that go wrong, one per TRAILBED_TEST_FAULT, for the loader's
// errors (tests/integration/plugin/test_plugin.sh): built for another
// interface version, exporting nothing, throwing in Step.
#include <stdexcept>

#include "trail/robot/plugin.hpp"

namespace {

class Straight final : public trail::robot::RobotSoftware {
 public:
  explicit Straight(const trail::robot::PluginContext&) {}
  trail::robot::FrameSource Frames() const override { return trail::robot::FrameSource::kForwardCamera; }
  std::vector<std::string> TraceColumns() const override { return {}; }
  trail::robot::SoftwareOutput Step(const trail::robot::Measurements& m) override {
#if TRAILBED_TEST_FAULT == 3
    if (m.t_s > 1.0) throw std::runtime_error("the planted fault after 1 s");
#endif
    trail::robot::SoftwareOutput out;
    out.command = {0.5, 0.0};
    out.trail = true;
    (void)m;
    return out;
  }
  void Reset() override {}
  double Overlap(const trail::robot::Truth&) const override { return 0; }
  cv::Mat Overlay(const trail::robot::Measurements&, const trail::robot::Truth&, const std::string&) const override {
    return {};
  }
};

}  // namespace

#if TRAILBED_TEST_FAULT == 1
// Built for an interface one version ahead.
extern "C" __attribute__((visibility("default"))) void trailbed_plugin_abi(trail::robot::PluginAbi* out) {
  *out = trail::robot::CurrentPluginAbi();
  out->interface_version += 1;
}
extern "C" __attribute__((visibility("default"))) trail::robot::RobotSoftware* trailbed_plugin_create(
    const trail::robot::PluginContext* context) {
  return new Straight(*context);
}
extern "C" __attribute__((visibility("default"))) void trailbed_plugin_destroy(trail::robot::RobotSoftware* s) {
  delete s;
}
#elif TRAILBED_TEST_FAULT == 2
// A library, but no plugin: nothing exported.
extern "C" __attribute__((visibility("default"))) int not_a_plugin() { return 0; }
#else
TRAILBED_PLUGIN(Straight)
#endif
