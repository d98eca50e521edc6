#include "trail/report/run_result.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "trail/common/angles.hpp"
#include "trail/common/statistics.hpp"
#include "trail/common/text.hpp"

namespace trail::report {

std::optional<double> FrameRecord::Software(const std::vector<std::string>& columns, const std::string& column) const {
  const auto it = std::find(columns.begin(), columns.end(), column);
  if (it == columns.end()) return std::nullopt;
  const size_t i = static_cast<size_t>(it - columns.begin());
  if (i >= software.size()) return std::nullopt;
  return software[i];
}

bool RunResult::passed() const {
  return std::all_of(expectations.begin(), expectations.end(), [](const ExpectationOutcome& e) { return e.passed; });
}

std::optional<double> MetricValue(const RunResult& r, specs::Metric metric) {
  using specs::Metric;
  switch (metric) {
    case Metric::kAutonomousDistance: return r.autonomous_distance_m;
    case Metric::kTotalAutonomousDistance: return r.total_autonomous_distance_m;
    case Metric::kLongestSegment: return r.longest_segment_m;
    case Metric::kInterventions: return r.interventions;
    case Metric::kInterventionsPerKm: return r.interventions_per_km;
    case Metric::kMedianOverlap: return r.median_overlap;
    case Metric::kMedianAbsLateral:
    case Metric::kMedianAbsHeadingError: {
      if (r.frames.empty()) return std::nullopt;
      std::vector<double> v;
      v.reserve(r.frames.size());
      for (const FrameRecord& f : r.frames)
        v.push_back(metric == Metric::kMedianAbsLateral ? std::abs(f.lateral_m)
                                                        : std::abs(f.heading_error_rad) / common::kDeg);
      return common::Median(v);
    }
    case Metric::kTrailReportedFraction: return r.trail_reported_fraction;
    case Metric::kOdometryDriftPerM: return r.odometry_drift_per_m;
    case Metric::kSimTime: return r.sim_time_s;
    case Metric::kFrames: return static_cast<double>(r.frames.size());
    case Metric::kKinectValidDepthFraction:
      if (r.kinect_frames == 0) return std::nullopt;
      return r.kinect_valid_sum / static_cast<double>(r.kinect_frames);
    case Metric::kKinectStructureWeightMean: {
      // The Kinect tracker's weighting, frame by frame (its trace column).
      double sum = 0;
      long n = 0;
      for (const FrameRecord& f : r.frames)
        if (const auto w = f.Software(r.software_columns, "structure_weight")) {
          sum += *w;
          ++n;
        }
      if (n == 0) return std::nullopt;
      return sum / static_cast<double>(n);
    }
  }
  return std::nullopt;
}

std::vector<ExpectationOutcome> CheckExpectations(const specs::Expectations& expect, const RunResult& result) {
  using common::Short;
  std::vector<ExpectationOutcome> out;
  char buf[256];
  for (const specs::MetricBound& b : expect.bounds) {
    const std::string name(specs::Info(b.metric).name);
    const std::optional<double> value = MetricValue(result, b.metric);
    ExpectationOutcome o{name, false, ""};
    std::string wanted;
    if (b.min) wanted += ">= " + Short(*b.min);
    if (b.max) wanted += std::string(wanted.empty() ? "" : " and ") + "<= " + Short(*b.max);
    if (!value) {
      o.message = name + ": the run has no such value, expected " + wanted;
    } else {
      o.passed = (!b.min || *value >= *b.min) && (!b.max || *value <= *b.max);
      std::snprintf(buf, sizeof buf, "%s = %s, expected %s", name.c_str(), Short(*value).c_str(), wanted.c_str());
      o.message = buf;
      if (b.min && *value < *b.min) o.message += " (" + Short(*b.min - *value) + " short)";
      if (b.max && *value > *b.max) o.message += " (" + Short(*value - *b.max) + " over)";
    }
    out.push_back(o);
  }
  if (!expect.failure_reasons.empty()) {
    const auto& r = expect.failure_reasons;
    ExpectationOutcome o{"failure_reason", std::find(r.begin(), r.end(), result.failure_reason) != r.end(), ""};
    std::vector<std::string> allowed;
    for (const specs::FailureReason reason : r) allowed.emplace_back(specs::Name(reason));
    o.message = "failure_reason = " + std::string(specs::Name(result.failure_reason)) +
                ", expected one of: " + common::Join(allowed);
    out.push_back(o);
  }
  return out;
}

}  // namespace trail::report
