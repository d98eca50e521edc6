#include "workers.hpp"

#include <filesystem>
#include <stdexcept>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "trail/common/output.hpp"
#include "trail/common/validation.hpp"

namespace trail::loop::detail {

int ThreadsOfThisProcess() {
  std::error_code e;
  int n = 0;
  for (std::filesystem::directory_iterator it("/proc/self/task", e), end; !e && it != end; it.increment(e)) ++n;
  return n > 0 ? n : 1;
}

void RunWorkers(int jobs, const std::string& command,
                const std::function<void(int, const std::function<void()>&, const std::function<void()>&)>& work,
                const std::function<void()>& frame_done, const std::function<void()>& world_done,
                const std::string& failure_hint) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(command + ": pipe: " + std::strerror(errno));
  std::fflush(nullptr);
  std::vector<pid_t> pids;
  for (int j = 0; j < jobs; ++j) {
    const pid_t pid = ::fork();
    if (pid < 0) {
      for (pid_t p : pids) ::kill(p, SIGTERM);
      throw std::runtime_error(command + ": fork: " + std::strerror(errno));
    }
    if (pid == 0) {
      ::close(fds[0]);
      const int fd = fds[1];
      auto say = [fd](char c) {
        while (::write(fd, &c, 1) < 0 && errno == EINTR) {
        }
      };
      int code = 0;
      try {
        work(j, [&] { say('f'); }, [&] { say('w'); });
      } catch (const common::Interrupted& e) {
        code = 128 + e.signal();
      } catch (const common::InputError& e) {
        std::fprintf(stderr, "trailbed %s: %s\n", command.c_str(), e.what());
        code = 2;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "trailbed %s: error: %s\n", command.c_str(), e.what());
        code = 1;
      }
      std::fflush(nullptr);
      ::_exit(code);
    }
    pids.push_back(pid);
  }
  ::close(fds[1]);
  bool forwarded = false;
  for (;;) {
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, 250);
    if (common::InterruptSignal() != 0 && !forwarded) {
      for (pid_t pid : pids) ::kill(pid, common::InterruptSignal());
      forwarded = true;
    }
    if (ready <= 0) continue;
    char buf[256];
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // every worker has closed its end
    for (ssize_t i = 0; i < n; ++i) (buf[i] == 'f' ? frame_done : world_done)();
  }
  ::close(fds[0]);
  int failed = 0;
  for (pid_t pid : pids) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed;
  }
  common::ThrowIfInterrupted();
  if (failed > 0)
    throw std::runtime_error(std::to_string(failed) + " of " + std::to_string(jobs) +
                             " worker processes failed (their errors above)" + failure_hint);
}


}  // namespace trail::loop::detail
