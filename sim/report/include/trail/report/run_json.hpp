#pragma once
/// report.json: a run's outcome for programs (the suite, CI, a person's
/// script): every metric of the registry the run has, why it ended, its
/// segments, the expectations with what the run gave, and what it cost.

#include <string>

#include "trail/report/run_result.hpp"
#include "trail/specs/scenario.hpp"

namespace trail::report {

/// Facts of the run that the result does not hold.
struct RunFacts {
  /// The OpenGL implementation that rendered it.
  std::string renderer;
  /// The length of the world's trail (m).
  double trail_length_m{0};
};

/// The text of report.json.
std::string RunJson(const RunResult& result, const specs::Scenario& scenario, const RunFacts& facts);

}  // namespace trail::report
