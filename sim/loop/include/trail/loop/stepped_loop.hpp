#pragma once
/// The closed loop stepped from outside, one tick of the robot software at
/// a time (the Python client's `trailbed.Sim`): the bed's own loop runs on
/// a thread of its own with a robot software that hands each tick's
/// measurements out and waits for the command to come back. Everything
/// else is the loop's: the modelled rate and latency, the failure rules,
/// restarts, the report. The loop runs in simulated time only, so a client
/// that answers deterministically gets bit-identical runs, however long it
/// takes to answer.

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "trail/loop/closed_loop.hpp"
#include "trail/report/run_result.hpp"
#include "trail/robot/robot_software.hpp"
#include "trail/specs/scenario.hpp"

namespace trail::loop {

/// One tick as the client sees it.
struct SteppedTick {
  robot::Measurements measurements;
  /// The frame's truth and where the robot truly was (for the client's
  /// info; a robot software under test must not need it).
  robot::Truth truth;
  report::FrameRecord frame;
};

/// What the client answers for a tick.
struct SteppedAnswer {
  tracker::Command command;
  bool trail{true};
  double likelihood{1};
};

class SteppedLoop {
 public:
  /// Starts the scenario's run (its world built, its sensors made) on a
  /// thread; `out_dir` as ClosedLoop's (empty: nothing written). Throws
  /// what ClosedLoop's constructor throws.
  SteppedLoop(const specs::Scenario& scenario, const std::string& out_dir = "");
  /// Ends the run where it is (its report is not written).
  ~SteppedLoop();
  SteppedLoop(const SteppedLoop&) = delete;
  SteppedLoop& operator=(const SteppedLoop&) = delete;

  /// Waits for the next tick; nullopt once the run has ended (result()).
  /// Rethrows what the run threw.
  std::optional<SteppedTick> Next();
  /// The answer to the tick Next() returned.
  void Answer(const SteppedAnswer& answer);
  /// The run's result once Next() has returned nullopt.
  const std::optional<report::RunResult>& result() const { return result_; }

  /// Between the loop's thread and the client's (stepped_loop.cpp).
  class Channel;

 private:
  std::shared_ptr<Channel> channel_;
  std::unique_ptr<ClosedLoop> loop_;
  std::thread thread_;
  std::optional<report::RunResult> result_;
  bool waiting_answer_{false};
};

}  // namespace trail::loop
