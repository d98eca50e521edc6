// Linked into every test executable: a crash prints the crashing thread's
// stack to stderr (which ctest keeps in its log) before the process dies of
// the signal as it would have, as trailbed itself does.
#include "trail/common/output.hpp"

namespace {

[[maybe_unused]] const bool kInstalled = [] {
  trail::common::InstallCrashReporter();
  return true;
}();

}  // namespace
