#include "trail/specs/enums.hpp"

#include <array>
#include <ostream>
#include <utility>

namespace trail::specs {
namespace {

// Each enum's spellings, in declaration order.
template <class E, size_t N>
using Table = std::array<std::pair<E, std::string_view>, N>;

constexpr Table<TrackerKind, 3> kTrackerKinds{
    {{TrackerKind::kTriangle, "triangle"}, {TrackerKind::kArc, "arc"}, {TrackerKind::kKinect, "kinect"}}};
constexpr Table<RunMode, 3> kRunModes{{{RunMode::kUntilFailure, "until_failure"},
                                       {RunMode::kRestarts, "restarts"},
                                       {RunMode::kFixedDistance, "fixed_distance"}}};
constexpr Table<FailureReason, 9> kFailureReasons{{{FailureReason::kNone, ""},
                                                   {FailureReason::kOffTrail, "off_trail"},
                                                   {FailureReason::kCollision, "collision"},
                                                   {FailureReason::kNoProgress, "no_progress"},
                                                   {FailureReason::kTrackerLost, "tracker_lost"},
                                                   {FailureReason::kTippedOver, "tipped_over"},
                                                   {FailureReason::kEndOfTrail, "end_of_trail"},
                                                   {FailureReason::kTimeLimit, "time_limit"},
                                                   {FailureReason::kInterventionLimit, "intervention_limit"}}};
constexpr Table<SkyModel, 2> kSkyModels{{{SkyModel::kManual, "manual"}, {SkyModel::kPreetham, "preetham"}}};

template <class E, size_t N>
std::string_view NameIn(const Table<E, N>& table, E value) {
  for (const auto& [e, name] : table)
    if (e == value) return name;
  return "?";
}

template <class E, size_t N>
std::optional<E> ParseIn(const Table<E, N>& table, std::string_view name) {
  for (const auto& [e, n] : table)
    if (n == name && !n.empty()) return e;
  return std::nullopt;
}

template <class E, size_t N>
std::vector<std::string> NamesIn(const Table<E, N>& table) {
  std::vector<std::string> names;
  for (const auto& entry : table)
    if (!entry.second.empty()) names.emplace_back(entry.second);
  return names;
}

}  // namespace

std::string_view Name(TrackerKind kind) { return NameIn(kTrackerKinds, kind); }
std::string_view Name(RunMode mode) { return NameIn(kRunModes, mode); }
std::string_view Name(FailureReason reason) { return NameIn(kFailureReasons, reason); }
std::string_view Name(SkyModel model) { return NameIn(kSkyModels, model); }

std::ostream& operator<<(std::ostream& out, TrackerKind kind) { return out << Name(kind); }
std::ostream& operator<<(std::ostream& out, RunMode mode) { return out << Name(mode); }
std::ostream& operator<<(std::ostream& out, FailureReason reason) { return out << Name(reason); }
std::ostream& operator<<(std::ostream& out, SkyModel model) { return out << Name(model); }

template <>
std::optional<TrackerKind> Parse<TrackerKind>(std::string_view name) {
  return ParseIn(kTrackerKinds, name);
}
template <>
std::optional<RunMode> Parse<RunMode>(std::string_view name) {
  return ParseIn(kRunModes, name);
}
template <>
std::optional<FailureReason> Parse<FailureReason>(std::string_view name) {
  return ParseIn(kFailureReasons, name);
}
template <>
std::optional<SkyModel> Parse<SkyModel>(std::string_view name) {
  return ParseIn(kSkyModels, name);
}

template <>
const std::vector<std::string>& Names<TrackerKind>() {
  static const std::vector<std::string> names = NamesIn(kTrackerKinds);
  return names;
}
template <>
const std::vector<std::string>& Names<RunMode>() {
  static const std::vector<std::string> names = NamesIn(kRunModes);
  return names;
}
template <>
const std::vector<std::string>& Names<FailureReason>() {
  static const std::vector<std::string> names = NamesIn(kFailureReasons);
  return names;
}
template <>
const std::vector<std::string>& Names<SkyModel>() {
  static const std::vector<std::string> names = NamesIn(kSkyModels);
  return names;
}

}  // namespace trail::specs
