// trailbed check FILE... | scenario-reference [--out FILE].

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "trail/batch/check.hpp"
#include "trail/common/files.hpp"
#include "trail/common/validation.hpp"
#include "trail/render/mesh_library.hpp"
#include "trail/scenario/load.hpp"

namespace trail::app {

Command AddCheck(CLI::App& app) {
  auto files = std::make_shared<std::vector<std::string>>();
  CLI::App* cli = app.add_subcommand("check", "Validate scenario, sweep and tuning files (exit 2 when any is bad)");
  cli->add_option("files", *files, "YAML files")->required();
  return {cli, [files] {
            int bad = 0;
            for (const std::string& f : *files) {
              try {
                const std::string what = batch::CheckFile(f);
                // A prop's mesh is read as a run reads it.
                if (batch::KindOf(f) == batch::FileKind::kScenario) {
                  const specs::Scenario s = scenario::LoadScenario(f);
                  for (size_t i = 0; i < s.world.props.size(); ++i) try {
                      render::LoadMesh(s.world.props[i].mesh);
                    } catch (const render::MeshError& e) {
                      throw common::InputError(f + ": key 'world.props[" + std::to_string(i) + "].mesh': " + e.what());
                    }
                }
                std::printf("ok: %s (%s)\n", f.c_str(), what.c_str());
              } catch (const common::InputError& e) {
                std::fprintf(stderr, "trailbed check: %s\n", e.what());
                ++bad;
              }
            }
            if (bad > 0) std::fprintf(stderr, "trailbed check: %d of %zu files are bad\n", bad, files->size());
            return bad > 0 ? 2 : 0;
          }};
}

Command AddReference(CLI::App& app) {
  auto out = std::make_shared<std::string>();
  CLI::App* cli = app.add_subcommand("scenario-reference",
                                     "Write the scenario keys' reference (docs/scenario-reference.md) from the structs");
  cli->add_option("--out", *out, "Output file (default: standard output)");
  return {cli, [out] {
            if (out->empty())
              std::fputs(scenario::ScenarioReference().c_str(), stdout);
            else
              common::WriteFileAtomically(*out, scenario::ScenarioReference());
            return 0;
          }};
}

}  // namespace trail::app
