#pragma once
/// Progress of a long command on standard error: on a terminal one line
/// redrawn in place (at most four times a second), otherwise (a CI log, a
/// suite's log file) a plain line every 30 s; events (a finished run) are
/// always printed.

#include <chrono>
#include <string>

namespace trail::common {

class ProgressPrinter {
 public:
  ProgressPrinter();
  ~ProgressPrinter();
  ProgressPrinter(const ProgressPrinter&) = delete;
  ProgressPrinter& operator=(const ProgressPrinter&) = delete;

  /// `line`: the progress as it stands; `event`: a line that must be seen,
  /// printed above the progress line on a terminal and always in a log.
  void Update(const std::string& line, const std::string& event = "");
  /// Ends the redrawn line.
  void Done();

 private:
  bool terminal_;
  bool printed_{false}, dirty_{false};
  std::chrono::steady_clock::time_point last_{};
};

/// A duration for a person: "4m05s", "1h02m"; "--" for a negative or
/// unknown one.
std::string Duration(double seconds);

/// "[#####-----]": `fraction` (0-1) of `width` characters filled.
std::string Bar(double fraction, int width);

}  // namespace trail::common
