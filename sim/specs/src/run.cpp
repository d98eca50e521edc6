#include "trail/specs/run.hpp"

#include <cmath>

#include "trail/common/validation.hpp"

namespace trail::specs {

void RunSpec::Validate() const {
  auto check = [](bool ok, const std::string& key, double v, const std::string& rule) {
    common::Require(ok, key, v, "must be " + rule);
  };
  check(physics_rate_hz >= 200 && physics_rate_hz <= 5000, "physics_rate_hz", physics_rate_hz,
        "in [200, 5000]");
  check(max_time_s > 0 && max_time_s <= 1e6, "max_time_s", max_time_s, "in (0, 1e6]");
  const double latency_steps = command_latency_s * physics_rate_hz;
  check(command_latency_s >= 0 && command_latency_s <= 2 &&
            std::abs(latency_steps - std::round(latency_steps)) < 1e-6,
        "command_latency_s", command_latency_s, "in [0, 2] and a multiple of 1 / physics_rate_hz");
  check(start_s_m >= 0 && std::isfinite(start_s_m), "start_s_m", start_s_m, ">= 0");
  check(off_trail_margin_m >= 0 && off_trail_margin_m < 100, "off_trail_margin_m", off_trail_margin_m, "in [0, 100)");
  check(no_progress_time_s > 0, "no_progress_time_s", no_progress_time_s, "> 0");
  check(no_progress_distance_m >= 0, "no_progress_distance_m", no_progress_distance_m, ">= 0");
  check(lost_time_s >= 0, "lost_time_s", lost_time_s, ">= 0");
  check(end_margin_m >= 0, "end_margin_m", end_margin_m, ">= 0");
  check(tip_over_deg > 0 && tip_over_deg <= 90, "tip_over_deg", tip_over_deg, "in (0, 90]");
  check(overlay_every_s >= 0, "overlay_every_s", overlay_every_s, ">= 0");
  check(distance_m >= 0 && std::isfinite(distance_m), "distance_m", distance_m, ">= 0");
  if (mode == RunMode::kFixedDistance) check(distance_m > 0, "distance_m", distance_m, "> 0 with mode fixed_distance");
  check(restart_advance_m >= 0 && restart_advance_m <= 50, "restart_advance_m", restart_advance_m, "in [0, 50]");
  check(max_interventions >= 1, "max_interventions", max_interventions, ">= 1");
  check(settle_s >= 0 && settle_s <= 30, "settle_s", settle_s, "in [0, 30]");
}

void PopulationSpec::Validate() const {
  common::Require(worlds >= 1 && worlds <= 1000, "worlds", worlds, "in [1, 1000]");
  common::Require(pass_fraction > 0 && pass_fraction <= 1, "pass_fraction", pass_fraction, "in (0, 1]");
}

}  // namespace trail::specs
