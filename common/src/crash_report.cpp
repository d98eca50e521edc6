// The crash reporter: on a fatal signal, the stack to stderr, then the
// default action (the exit status still says which signal).

#include <execinfo.h>
#include <signal.h>
#include <string.h>
#include <unistd.h>

#include "trail/common/output.hpp"

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define TRAIL_UNDER_SANITIZER 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define TRAIL_UNDER_SANITIZER 1
#endif

namespace trail::common {
namespace {

void Write(const char* text) {
  // write(2) only: the handler may run with the heap corrupted.
  ssize_t ignored = ::write(STDERR_FILENO, text, strlen(text));
  (void)ignored;
}

extern "C" void OnCrash(int signal) {
  Write("\ntrailbed: crashed (");
  Write(strsignal(signal));
  Write("); the call stack, innermost first:\n");
  void* frames[64];
  const int n = backtrace(frames, 64);
  backtrace_symbols_fd(frames, n, STDERR_FILENO);
  ::signal(signal, SIG_DFL);
  ::raise(signal);
}

}  // namespace

void InstallCrashReporter() {
#ifndef TRAIL_UNDER_SANITIZER
  // backtrace() loads libgcc on its first call, which must not happen in
  // the handler.
  void* warm[1];
  backtrace(warm, 1);
  // Its own stack, so that a stack overflow is reported too.
  static char stack[64 * 1024];
  stack_t alt{};
  alt.ss_sp = stack;
  alt.ss_size = sizeof stack;
  sigaltstack(&alt, nullptr);
  struct sigaction action {};
  action.sa_handler = OnCrash;
  action.sa_flags = SA_ONSTACK | SA_RESETHAND;
  sigemptyset(&action.sa_mask);
  for (int s : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) sigaction(s, &action, nullptr);
#endif
}

}  // namespace trail::common
