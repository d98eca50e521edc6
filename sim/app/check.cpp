// trailbed check FILE... | scenario-reference [--out FILE].

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "trail/batch/check.hpp"
#include "trail/common/files.hpp"
#include "trail/common/validation.hpp"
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
                std::printf("ok: %s (%s)\n", f.c_str(), batch::CheckFile(f).c_str());
              } catch (const common::InputError& e) {
                std::fprintf(stderr, "trailbed: %s\n", e.what());
                ++bad;
              }
            }
            if (bad > 0) std::fprintf(stderr, "trailbed: %d of %zu scenario files are bad\n", bad, files->size());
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
