#include "trail/batch/check.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "trail/batch/sweep.hpp"
#include "trail/common/output.hpp"
#include "trail/batch/tune.hpp"
#include "trail/common/files.hpp"
#include "trail/common/validation.hpp"
#include "trail/scenario/load.hpp"

namespace trail::batch {
namespace fs = std::filesystem;

FileKind KindOf(const std::string& path) {
  std::ifstream in(path);
  bool parameters = false, scenario = false, scenarios = false, vary = false;
  for (std::string line; std::getline(in, line);) {
    vary = vary || line.rfind("vary:", 0) == 0;
    parameters = parameters || line.rfind("parameters:", 0) == 0;
    scenario = scenario || line.rfind("scenario:", 0) == 0;
    scenarios = scenarios || line.rfind("scenarios:", 0) == 0;
  }
  if (vary) return FileKind::kVary;
  return !parameters ? FileKind::kScenario : scenarios ? FileKind::kTuning : scenario ? FileKind::kSweep : FileKind::kScenario;
}

std::string CheckFile(const std::string& path) {
  const FileKind kind = fs::is_regular_file(path) ? KindOf(path) : FileKind::kScenario;
  if (kind == FileKind::kScenario) {
    const specs::Scenario s = scenario::LoadScenario(path);
    return "scenario '" + s.name + "'" +
           (s.files.size() > 1 ? ", with " + std::to_string(s.files.size() - 1) + " included" : std::string());
  }
  // Every scenario it generates, written and read in a scratch folder.
  const common::ScratchFolder folder("check");
  const fs::path scratch = folder.path();
  size_t n = 0;
  if (kind == FileKind::kVary) {
    // Its keys' extremes on the embedded default scenario (a data set
    // checks them again on its own scenarios).
    const scenario::VaryFile vary = scenario::ReadVaryFile(path);
    const fs::path base = scratch / "default.yaml";
    common::WriteFileAtomically(base, scenario::DefaultScenarioText());
    for (const auto& values : scenario::VaryCorners(vary.keys)) {
      std::vector<std::pair<std::string, std::string>> keys;
      for (size_t k = 0; k < vary.keys.size(); ++k) keys.emplace_back(vary.keys[k].key, values[k]);
      try {
        WriteOverrideScenario(base.string(), scratch.string(), "corner_" + std::to_string(n++), std::nullopt, keys,
                              vary.overrides, path, "a check of " + path);
      } catch (const common::InputError& e) {
        std::string why = e.what();
        const size_t at = why.find(base.string());
        if (at != std::string::npos) why.replace(at, base.string().size(), "the default scenario");
        throw common::InputError(why);
      }
    }
    return "vary file of " + std::to_string(vary.keys.size()) + " keys (" + std::to_string(n) +
           " extremes on the default scenario)";
  }
  {
    if (kind == FileKind::kSweep) {
      const SweepSpec spec = LoadSweep(path);
      n = WriteSweepScenarios(spec, PlanSweep(spec), scratch.string()).size();
    } else {
      const TuneSpec spec = LoadTune(path);
      std::vector<std::pair<std::string, std::string>> keys;
      for (const auto& p : spec.parameters) keys.emplace_back(p.key, std::to_string(p.start));
      for (const std::string& s : spec.scenarios)
        WriteOverrideScenario(s, scratch.string(), "start_" + std::to_string(n++), std::nullopt, keys, spec.overrides,
                              path, "a check of " + path);
    }
  }
  return std::string(kind == FileKind::kSweep ? "sweep" : "tuning") + " of " + std::to_string(n) + " scenarios";
}

}  // namespace trail::batch
