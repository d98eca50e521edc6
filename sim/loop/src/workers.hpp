#pragma once
// Worker processes for the offline commands that make many worlds
// (`dataset`, `eval --worlds`): a renderer's GL context is one thread's and
// most of a frame's work is on that thread, so parallel worlds are
// processes, each making its worlds from their own seeds alone (the files
// are the same whatever the number of jobs).

#include <functional>
#include <string>

namespace trail::loop::detail {

/// The threads this process runs (Linux: /proc/self/task). A process with
/// threads of its own (a renderer made earlier leaves llvmpipe's) cannot
/// fork safely: a lock one of them holds stays held in the child.
int ThreadsOfThisProcess();

/// Runs `work(job, frame_done, world_done)` for jobs 0..jobs-1, each in a
/// process of its own, forked before any thread or GL context exists; the
/// workers report frames and worlds through a pipe, and `frame_done` /
/// `world_done` are called here for each. A worker's error is printed on
/// standard error as "trailbed COMMAND: ..." (exit 2 for bad input).
/// Throws when a worker failed (the message ends with `failure_hint`) or
/// on an interrupt (passed on to the workers).
void RunWorkers(int jobs, const std::string& command,
                const std::function<void(int, const std::function<void()>&, const std::function<void()>&)>& work,
                const std::function<void()>& frame_done, const std::function<void()>& world_done,
                const std::string& failure_hint);

}  // namespace trail::loop::detail
