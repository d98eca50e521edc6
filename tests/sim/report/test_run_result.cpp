#include <gtest/gtest.h>

#include "trail/report/run_result.hpp"

namespace trail::report {
namespace {
using specs::FailureReason;
using specs::Metric;

TEST(Expectations, AreCheckedAgainstARunsResult) {
  RunResult r;
  r.autonomous_distance_m = 212.4;
  r.median_overlap = 0.8;
  r.failure_reason = FailureReason::kOffTrail;
  specs::Expectations expect;
  expect.bounds = {{Metric::kAutonomousDistance, 300.0, std::nullopt},
                   {Metric::kMedianOverlap, 0.6, 1.0},
                   {Metric::kKinectValidDepthFraction, 0.5, std::nullopt}};
  expect.failure_reasons = {FailureReason::kEndOfTrail, FailureReason::kTimeLimit};
  const std::vector<ExpectationOutcome> got = CheckExpectations(expect, r);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_FALSE(got[0].passed);
  EXPECT_EQ(got[0].message, "autonomous_distance_m = 212.4, expected >= 300 (87.6 short)");
  EXPECT_TRUE(got[1].passed) << got[1].message;
  EXPECT_FALSE(got[2].passed);  // a run without Kinects has no valid fraction
  EXPECT_NE(got[2].message.find("no such value"), std::string::npos);
  EXPECT_FALSE(got[3].passed);
  EXPECT_EQ(got[3].message, "failure_reason = off_trail, expected one of: end_of_trail, time_limit");
  r.expectations = got;
  EXPECT_FALSE(r.passed());
  r.expectations =
      CheckExpectations(specs::Expectations{{{Metric::kMedianOverlap, std::nullopt, 0.9}}, {FailureReason::kOffTrail}}, r);
  EXPECT_TRUE(r.passed());
}

// Every metric of the registry has a value in the result of a run that
// has what it measures (Kinect frames; the Kinect tracker's weighting).
TEST(Metrics, EveryMetricOfTheRegistryHasAValue) {
  RunResult with_kinects;
  with_kinects.kinect_frames = 2;
  with_kinects.software_columns = {"est_w_m", "structure_weight"};
  FrameRecord f;
  f.software = {1.2, 0.25};
  with_kinects.frames = {f, f};
  f.software = {1.2, 0.75};
  with_kinects.frames.push_back(f);
  for (const specs::MetricInfo& m : specs::Metrics())
    EXPECT_TRUE(MetricValue(with_kinects, m.metric).has_value()) << m.name;
  EXPECT_DOUBLE_EQ(*MetricValue(with_kinects, Metric::kKinectStructureWeightMean), (0.25 + 0.25 + 0.75) / 3);
  EXPECT_EQ(*MetricValue(with_kinects, Metric::kFrames), 3);
  // Without them, none.
  EXPECT_FALSE(MetricValue(RunResult{}, Metric::kKinectStructureWeightMean).has_value());
  // Names are unique and parse back.
  for (const specs::MetricInfo& m : specs::Metrics()) EXPECT_EQ(specs::ParseMetric(m.name), m.metric) << m.name;
}

}  // namespace
}  // namespace trail::report
