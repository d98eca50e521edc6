// Linked into every test executable: on a fatal signal the crashing
// thread's stack goes to stderr (which ctest keeps in its log) before the
// process dies of the signal as it would have. A crash seen once in a long
// run then says where it happened. Function names need the executable's
// symbols exported (ENABLE_EXPORTS) or come from the shared libraries.
#include <execinfo.h>
#include <unistd.h>

#include <csignal>
#include <initializer_list>

namespace {

constexpr int kMaxFrames = 64;

void PrintStackAndDie(int signal_number) {
  // Only async-signal-safe calls here: backtrace() was called once at start
  // up, so that its first call's loading of libgcc does not happen now.
  void* frames[kMaxFrames];
  const int n = backtrace(frames, kMaxFrames);
  static const char kHeader[] = "\n*** fatal signal; the crashing thread's stack:\n";
  [[maybe_unused]] const ssize_t written = write(STDERR_FILENO, kHeader, sizeof kHeader - 1);
  backtrace_symbols_fd(frames, n, STDERR_FILENO);
  std::signal(signal_number, SIG_DFL);
  std::raise(signal_number);
}

[[maybe_unused]] const bool kInstalled = [] {
  void* warm_up[1];
  backtrace(warm_up, 1);
  for (int s : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(s, PrintStackAndDie);
  return true;
}();

}  // namespace
