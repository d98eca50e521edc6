// trailbed: the command line of the test bed. `trailbed --help` lists the
// subcommands; each is in a file of its own beside this one.

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "commands.hpp"
#include "trail/common/output.hpp"
#include "trail/common/validation.hpp"

int main(int argc, char** argv) {
  CLI::App app{"trailbed: closed-loop test bed for vision-based trail following"};
  app.require_subcommand(1);
  using namespace trail::app;
  std::vector<Command> commands{AddRun(app),       AddReplay(app),     AddWorld(app),   AddView(app),
                                AddRender(app),    AddFindTrail(app),  AddEvalImages(app), AddRealism(app),
                                AddDataset(app),   AddEval(app),      AddCheck(app),      AddReference(app)};
  for (Command& c : AddBatch(app)) commands.push_back(c);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help is not an error; every other misuse of the command line is
    // bad input.
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  trail::common::InstallInterruptHandlers();
  trail::common::InstallCrashReporter();
  // Errors are prefixed with the subcommand that met them.
  std::string who = "trailbed";
  try {
    for (const Command& c : commands)
      if (*c.cli) {
        who += " " + c.cli->get_name();
        return c.run();
      }
  } catch (const trail::common::Interrupted& e) {
    // Partial output is gone by now (the output folders' destructors).
    std::fprintf(stderr, "%s: interrupted (%s); unfinished output removed\n", who.c_str(), strsignal(e.signal()));
    return 128 + e.signal();
  } catch (const trail::common::InputError& e) {
    std::fprintf(stderr, "%s: %s\n", who.c_str(), e.what());
    return 2;
  } catch (const trail::common::ValidationError& e) {
    std::fprintf(stderr, "%s: %s\n", who.c_str(), e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: %s\n", who.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", who.c_str(), e.what());
    return 1;
  }
  return 0;
}
