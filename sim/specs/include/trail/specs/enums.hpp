#pragma once
/// The kinds, modes and reasons of a run, as enums with the spellings the
/// scenario files, report.json and trace.csv use.

#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trail/specs/light.hpp"

namespace trail::specs {

/// Which robot software steers (`tracker.kind`).
enum class TrackerKind {
  kTriangle,  ///< "triangle": the triangle tracker of Rasmussen et al. 2009 on the forward camera
  kArc,       ///< "arc": the arc tracker of Rasmussen et al. 2011 on the left fisheye
  kKinect,    ///< "kinect": the Kinect tracker (Rasmussen et al., Kinects for low- and no-sunlight trail-following) on the Kinect pair
};

/// How a run goes on after a failure (`run.mode`).
enum class RunMode {
  kUntilFailure,   ///< "until_failure": the run ends at the first failure
  kRestarts,       ///< "restarts": a person puts the robot back past where it got to
  kFixedDistance,  ///< "fixed_distance": restarts over a route of exactly run.distance_m
};

/// Why a run (or one of its segments) ended.
enum class FailureReason {
  kNone,               ///< "": still going
  kOffTrail,           ///< "off_trail": a footprint corner beyond the margin outside the trail
  kCollision,          ///< "collision": the body touched a solid, or a wheel one too high to climb
  kNoProgress,         ///< "no_progress": too little arc length gained for too long
  kTrackerLost,        ///< "tracker_lost": the software reported no trail for too long
  kTippedOver,         ///< "tipped_over": roll or pitch beyond the limit
  kEndOfTrail,         ///< "end_of_trail": the end of the route
  kTimeLimit,          ///< "time_limit": run.max_time_s of simulated time
  kInterventionLimit,  ///< "intervention_limit": run.max_interventions restarts
};

std::string_view Name(TrackerKind kind);
std::string_view Name(RunMode mode);
std::string_view Name(FailureReason reason);
/// The spelling, for messages and test output.
std::ostream& operator<<(std::ostream& out, TrackerKind kind);
std::ostream& operator<<(std::ostream& out, RunMode mode);
std::ostream& operator<<(std::ostream& out, FailureReason reason);
std::ostream& operator<<(std::ostream& out, SkyModel model);

/// The value spelt `name`, or nullopt.
template <class E>
std::optional<E> Parse(std::string_view name);
template <>
std::optional<TrackerKind> Parse<TrackerKind>(std::string_view name);
template <>
std::optional<RunMode> Parse<RunMode>(std::string_view name);
template <>
std::optional<FailureReason> Parse<FailureReason>(std::string_view name);
template <>
std::optional<SkyModel> Parse<SkyModel>(std::string_view name);

/// Every spelling, in declaration order (FailureReason without kNone).
template <class E>
const std::vector<std::string>& Names();
template <>
const std::vector<std::string>& Names<TrackerKind>();
template <>
const std::vector<std::string>& Names<RunMode>();
template <>
const std::vector<std::string>& Names<FailureReason>();
template <>
const std::vector<std::string>& Names<SkyModel>();

}  // namespace trail::specs
