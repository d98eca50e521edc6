#pragma once
// One tick of the robot software, as the closed loop, the replay and the
// evaluations all take it: the step, then the bed's score of its estimate
// against the frame's truth and, when asked, its overlay. Private to
// trail::loop.

#include <chrono>
#include <cstdio>
#include <string>

#include "trail/robot/robot_software.hpp"

namespace trail::loop::detail {

struct TickResult {
  robot::SoftwareOutput output;
  double overlap{0};
  cv::Mat overlay;
  /// Wall time of the step (s), for the report's stage times.
  double wall_s{0};
};

// "t=12.3s s=8.1m LAB L=0.74 overlap=0.91": an overlay's caption.
inline std::string Caption(double t_s, double s_m, const robot::SoftwareOutput& out, double overlap) {
  char caption[160];
  std::snprintf(caption, sizeof caption, "t=%.1fs s=%.1fm %s L=%.2f overlap=%.2f", t_s, s_m, out.cue.c_str(),
                out.likelihood, overlap);
  return caption;
}

// `s_m`: the frame's arc length, for the overlay's caption (drawn when
// `overlay`).
inline TickResult Tick(robot::RobotSoftware& software, const robot::Measurements& m, const robot::Truth& truth,
                       bool overlay, double s_m = 0) {
  TickResult r;
  const auto t0 = std::chrono::steady_clock::now();
  r.output = software.Step(m);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.overlap = software.Overlap(truth);
  if (overlay) r.overlay = software.Overlay(m, truth, Caption(m.t_s, s_m, r.output, r.overlap));
  return r;
}

}  // namespace trail::loop::detail
