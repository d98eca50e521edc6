#include "trail/report/run_json.hpp"

#include <nlohmann/json.hpp>

#include "trail/common/json_text.hpp"

namespace trail::report {

std::string RunJson(const RunResult& result, const specs::Scenario& scenario, const RunFacts& facts) {
  nlohmann::json j;
  j["scenario"] = scenario.name;
  j["seed"] = scenario.seed;
  j["world_hash"] = result.world_hash;
  // Every metric of the registry the run has.
  for (const specs::MetricInfo& m : specs::Metrics()) {
    const std::optional<double> value = MetricValue(result, m.metric);
    if (!value) continue;
    if (m.integral)
      j[std::string(m.name)] = static_cast<long long>(*value);
    else
      j[std::string(m.name)] = *value;
  }
  j["failure_reason"] = std::string(specs::Name(result.failure_reason));
  if (!result.collision_with.empty()) {
    j["collision_with"] = result.collision_with;
    j["collision_at_m"] = {result.collision_at_m.x(), result.collision_at_m.y(), result.collision_at_m.z()};
    j["collision_speed_mps"] = result.collision_speed_mps;
  }
  j["mode"] = std::string(specs::Name(scenario.run.mode));
  nlohmann::json segments = nlohmann::json::array();
  for (const Segment& seg : result.segments) {
    nlohmann::json js = {{"start_s_m", seg.start_s_m}, {"end_s_m", seg.end_s_m},
                         {"distance_m", seg.distance_m()}, {"start_t_s", seg.start_t_s},
                         {"end_t_s", seg.end_t_s},     {"reason", std::string(specs::Name(seg.reason))}};
    if (!seg.collision_with.empty()) js["collision_with"] = seg.collision_with;
    segments.push_back(js);
  }
  j["segments"] = segments;
  j["wall_time_s"] = result.wall_time_s;
  j["real_time_factor"] = result.real_time_factor;
  j["lidar_scans"] = result.scans;
  j["fisheye_frames"] = result.fisheye_frames;
  j["kinect_frames"] = result.kinect_frames;
  j["trail_length_m"] = facts.trail_length_m;
  j["stage_wall_time_s"] = {{"world", result.stages.world_s},
                            {"render", result.stages.render_s},
                            {"tracker", result.stages.tracker_s},
                            {"physics", result.stages.physics_s},
                            {"lidar", result.stages.lidar_s},
                            {"fisheye", result.stages.fisheye_s},
                            {"kinect", result.stages.kinect_s},
                            {"waiting_for_tracker", result.stages.waiting_for_tracker_s}};
  j["renderer"] = facts.renderer;
  j["scenario_files"] = scenario.files;
  j["passed"] = result.passed();
  nlohmann::json expectations = nlohmann::json::array();
  for (const ExpectationOutcome& e : result.expectations)
    expectations.push_back({{"metric", e.metric}, {"passed", e.passed}, {"message", e.message}});
  j["expectations"] = expectations;
  return common::JsonText(j);
}

}  // namespace trail::report
