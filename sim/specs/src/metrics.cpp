#include "trail/specs/metrics.hpp"

#include <cstdio>
#include <cstdlib>

namespace trail::specs {

const std::vector<MetricInfo>& Metrics() {
  static const std::vector<MetricInfo> table{
      {Metric::kAutonomousDistance, "autonomous_distance_m", "m",
       "arc length driven on its own before the first failure", true},
      {Metric::kTotalAutonomousDistance, "total_autonomous_distance_m", "m",
       "the sum over the segments between restarts", true},
      {Metric::kLongestSegment, "longest_segment_m", "m", "the longest segment driven on its own", true},
      {Metric::kInterventions, "interventions", "", "restarts (run.mode restarts or fixed_distance)", false, true},
      {Metric::kInterventionsPerKm, "interventions_per_km", "1/km", "restarts per km of autonomous distance", false},
      {Metric::kMedianOverlap, "median_overlap", "",
       "median per-frame overlap of the estimate with the true trail, in [0, 1]", true},
      {Metric::kMedianAbsLateral, "median_abs_lateral_m", "m",
       "median per-frame distance of the robot from the trail's centreline", false},
      {Metric::kMedianAbsHeadingError, "median_abs_heading_error_deg", "deg",
       "median per-frame angle between the robot's heading and the trail's direction", false},
      {Metric::kTrailReportedFraction, "trail_reported_fraction", "",
       "fraction of frames in which the robot software reported a trail", true},
      {Metric::kOdometryDriftPerM, "odometry_drift_per_m", "",
       "wheel odometry's position error per metre driven (m/m)", false},
      {Metric::kSimTime, "sim_time_s", "s", "simulated time when the run ended", false},
      {Metric::kFrames, "frames", "", "frames the robot software took", true, true},
      {Metric::kKinectValidDepthFraction, "kinect_valid_depth_fraction", "",
       "mean valid-depth fraction of the Kinects' frames", true},
      {Metric::kKinectStructureWeightMean, "kinect_structure_weight_mean", "",
       "mean weight the Kinect tracker gave its structural cues (0: colour alone, 1: structure alone)", false},
  };
  return table;
}

const MetricInfo& Info(Metric metric) {
  for (const MetricInfo& m : Metrics())
    if (m.metric == metric) return m;
  // A bug: a Metric the table does not list.
  std::fprintf(stderr, "trailbed: bug: metric %d not in the registry\n", static_cast<int>(metric));
  std::abort();
}

std::optional<Metric> ParseMetric(std::string_view name) {
  for (const MetricInfo& m : Metrics())
    if (m.name == name) return m.metric;
  return std::nullopt;
}

}  // namespace trail::specs
