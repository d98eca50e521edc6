#pragma once
/// The registry of a run's metrics: every number a run reports that does not
/// depend on the machine (never wall time), with its unit, meaning and
/// direction. `expect` bounds them, report.json carries them, the suite's
/// summary lists them and the scenario reference documents them, all from
/// this one table.

#include <optional>
#include <string_view>
#include <vector>

namespace trail::specs {

enum class Metric {
  kAutonomousDistance,
  kTotalAutonomousDistance,
  kLongestSegment,
  kInterventions,
  kInterventionsPerKm,
  kMedianOverlap,
  kMedianAbsLateral,
  kMedianAbsHeadingError,
  kTrailReportedFraction,
  kOdometryDriftPerM,
  kSimTime,
  kFrames,
  kKinectValidDepthFraction,
  kKinectStructureWeightMean,
};

struct MetricInfo {
  Metric metric;
  /// The key in report.json and `expect` ("autonomous_distance_m").
  std::string_view name;
  /// SI unit, "1/km", or "" for a pure number.
  std::string_view unit;
  /// What it measures, one line.
  std::string_view meaning;
  /// Whether a larger value is the better one.
  bool higher_is_better;
  /// A count (written as an integer).
  bool integral{false};
};

/// Every metric, in report order.
const std::vector<MetricInfo>& Metrics();
const MetricInfo& Info(Metric metric);
/// The metric named `name`, or nullopt.
std::optional<Metric> ParseMetric(std::string_view name);

}  // namespace trail::specs
