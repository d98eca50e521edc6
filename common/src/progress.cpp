#include "trail/common/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace trail::common {

ProgressPrinter::ProgressPrinter() : terminal_(isatty(fileno(stderr)) != 0) {}
ProgressPrinter::~ProgressPrinter() { Done(); }

void ProgressPrinter::Update(const std::string& line, const std::string& event) {
  if (!event.empty()) {
    std::fprintf(stderr, terminal_ ? "\r\033[K%s\n" : "%s\n", event.c_str());
    dirty_ = false;
  }
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since < (terminal_ ? 0.25 : 30.0) && printed_ && event.empty()) return;
  last_ = now;
  printed_ = true;
  if (terminal_) {
    std::fprintf(stderr, "\r\033[K%s", line.c_str());
    dirty_ = true;
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

void ProgressPrinter::Done() {
  if (dirty_) std::fprintf(stderr, "\n");
  dirty_ = false;
}

std::string Duration(double seconds) {
  if (!(seconds >= 0) || !std::isfinite(seconds)) return "--";
  const long total = std::lround(seconds);
  char buf[32];
  if (total >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", total / 3600, total / 60 % 60);
  else
    std::snprintf(buf, sizeof buf, "%ldm%02lds", total / 60, total % 60);
  return buf;
}

std::string Bar(double fraction, int width) {
  const int filled = static_cast<int>(std::lround(std::clamp(fraction, 0.0, 1.0) * width));
  std::string bar(static_cast<size_t>(width) + 2, '-');
  bar.front() = '[';
  bar.back() = ']';
  std::fill(bar.begin() + 1, bar.begin() + 1 + filled, '#');
  return bar;
}

}  // namespace trail::common
