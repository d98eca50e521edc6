#include <filesystem>

#include "commands.hpp"
#include "trail/scenario/load.hpp"

namespace trail::app {

specs::Scenario ScenarioAt(const std::string& path) {
  return path.empty() ? scenario::DefaultScenario() : scenario::LoadScenario(path);
}

std::string OutputDir(const std::string& dir, const std::string& a, const std::string& b) {
  if (!dir.empty()) return dir;
  std::filesystem::path p = std::filesystem::path("trailbed-out") / a;
  if (!b.empty()) p /= b;
  return p.string();
}

}  // namespace trail::app
