#include "trail/loop/stepped_loop.hpp"

#include <exception>
#include <stdexcept>

#include "trail/loop/robot_software_factory.hpp"

namespace trail::loop {

// Between the loop's thread (its software's Step) and the client's: one
// tick at a time, handed out and answered.
class SteppedLoop::Channel {
 public:
  // The loop's side: hand the tick out, wait for its answer. Throws
  // Stopped when the client has gone.
  SteppedAnswer Exchange(SteppedTick tick) {
    std::unique_lock lock(mutex_);
    tick_ = std::move(tick);
    answer_.reset();
    changed_.notify_all();
    changed_.wait(lock, [&] { return answer_.has_value() || stopped_; });
    if (stopped_) throw Stopped();
    SteppedAnswer a = *answer_;
    answer_.reset();
    return a;
  }
  void Tap(const report::FrameRecord& frame, const robot::Truth& truth) {
    std::lock_guard lock(mutex_);
    frame_ = frame;
    truth_ = truth;
  }
  // The client's side: the next tick, or nullopt when the run is over.
  std::optional<SteppedTick> Next() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return tick_.has_value() || finished_; });
    if (!tick_) {
      if (error_) std::rethrow_exception(error_);
      return std::nullopt;
    }
    SteppedTick t = std::move(*tick_);
    tick_.reset();
    t.truth = truth_;
    t.frame = frame_;
    return t;
  }
  void Answer(const SteppedAnswer& a) {
    std::lock_guard lock(mutex_);
    answer_ = a;
    changed_.notify_all();
  }
  void Finish(std::exception_ptr error) {
    std::lock_guard lock(mutex_);
    finished_ = true;
    error_ = error;
    changed_.notify_all();
  }
  void Stop() {
    std::lock_guard lock(mutex_);
    stopped_ = true;
    changed_.notify_all();
  }
  struct Stopped : std::exception {
    const char* what() const noexcept override { return "the stepped run was ended by its client"; }
  };

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<SteppedTick> tick_;
  std::optional<SteppedAnswer> answer_;
  report::FrameRecord frame_;
  robot::Truth truth_;
  bool finished_{false}, stopped_{false};
  std::exception_ptr error_;
};

namespace {

// The software the loop steps: each tick goes out through the channel.
class ChannelSoftware final : public robot::RobotSoftware {
 public:
  ChannelSoftware(std::shared_ptr<SteppedLoop::Channel> channel, robot::FrameSource frames)
      : channel_(std::move(channel)), frames_(frames) {}
  robot::FrameSource Frames() const override { return frames_; }
  std::vector<std::string> TraceColumns() const override { return {}; }
  robot::SoftwareOutput Step(const robot::Measurements& m) override {
    SteppedTick tick;
    tick.measurements = m;
    const SteppedAnswer a = channel_->Exchange(std::move(tick));
    robot::SoftwareOutput out;
    out.command = a.command;
    out.trail = a.trail;
    out.likelihood = a.likelihood;
    out.cue = "client";
    return out;
  }
  void Reset() override {}
  double Overlap(const robot::Truth&) const override { return 0; }
  cv::Mat Overlay(const robot::Measurements&, const robot::Truth&, const std::string&) const override { return {}; }

 private:
  std::shared_ptr<SteppedLoop::Channel> channel_;
  robot::FrameSource frames_;
};

}  // namespace

SteppedLoop::SteppedLoop(const specs::Scenario& scenario, const std::string& out_dir)
    : channel_(std::make_shared<Channel>()) {
  loop_ = std::make_unique<ClosedLoop>(scenario, out_dir,
                                       std::make_unique<ChannelSoftware>(channel_, FrameSourceOf(scenario.tracker_kind)));
  loop_->SetFrameTap([channel = channel_](const report::FrameRecord& f, const robot::Truth& t) { channel->Tap(f, t); });
  thread_ = std::thread([this] {
    try {
      result_ = loop_->Run();
      channel_->Finish(nullptr);
    } catch (const Channel::Stopped&) {
      channel_->Finish(nullptr);
    } catch (...) {
      channel_->Finish(std::current_exception());
    }
  });
}

SteppedLoop::~SteppedLoop() {
  channel_->Stop();
  if (thread_.joinable()) thread_.join();
}

std::optional<SteppedTick> SteppedLoop::Next() {
  if (waiting_answer_) throw std::logic_error("SteppedLoop::Next: the last tick has not been answered");
  std::optional<SteppedTick> t = channel_->Next();
  waiting_answer_ = t.has_value();
  return t;
}

void SteppedLoop::Answer(const SteppedAnswer& answer) {
  if (!waiting_answer_) throw std::logic_error("SteppedLoop::Answer: no tick to answer");
  waiting_answer_ = false;
  channel_->Answer(answer);
}

}  // namespace trail::loop
