#pragma once
/// A thread of its own that runs jobs one after another, in the order they
/// are given. The loop's second core works through one: std::async starts
/// a new thread for every job, and libraries that keep state per thread
/// keep it for every thread that ever called them — OpenCV's parallel_for_
/// keeps about 800 bytes of thread-local data per thread, which over the
/// 118 k tracker frames of a 10 km run was 94 MB (docs/reliability.md).

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>
#include <utility>

namespace trail::common {

class Worker {
 public:
  Worker() : thread_([this] { Loop(); }) {}
  /// Runs what is still queued, then ends the thread.
  ~Worker() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  /// Queues `job`; its result (or its exception) comes through the future.
  template <class F>
  std::future<std::invoke_result_t<std::decay_t<F>&>> Submit(F&& job) {
    using R = std::invoke_result_t<std::decay_t<F>&>;
    auto task = std::make_shared<std::packaged_task<R()>>(std::forward<F>(job));
    std::future<R> result = task->get_future();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      jobs_.emplace_back([task] { (*task)(); });
    }
    wake_.notify_one();
    return result;
  }

 private:
  void Loop() {
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
        if (jobs_.empty()) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
      job();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  bool stopping_{false};
  std::thread thread_;  // last: it starts once the rest is built
};

}  // namespace trail::common
