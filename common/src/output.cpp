#include "trail/common/output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>
#include <system_error>

#include "trail/common/files.hpp"
#include "trail/common/validation.hpp"

namespace trail::common {
namespace fs = std::filesystem;

namespace {

const char* const kStagingTag = ".partial-";

// ".NAME" + tag: a hidden sibling's name. (Appended piece by piece: GCC 12
// warns falsely on "." + std::string&&, -Wrestrict.)
std::string Hidden(const fs::path& final, const std::string& tag) {
  std::string name(".");
  name += final.filename().string();
  name += tag;
  return name;
}

nlohmann::json Manifest(const fs::path& dir) {
  std::error_code error;
  if (!fs::is_regular_file(dir / kOutputManifest, error)) return nullptr;
  try {
    return nlohmann::json::parse(ReadFile(dir / kOutputManifest));
  } catch (const std::exception&) {
    return nullptr;
  }
}

void WriteManifest(const fs::path& dir, const std::string& command, bool complete) {
  const nlohmann::json m = {{"command", command}, {"complete", complete}};
  WriteFileAtomically(dir / kOutputManifest, m.dump(2) + "\n");
}

// Staging folders of `final` left by processes that are gone (a SIGKILL,
// a power cut): ours by name and manifest, so ours to remove.
void RemoveStaleStaging(const fs::path& final) {
  const fs::path parent = final.parent_path().empty() ? fs::path(".") : final.parent_path();
  const std::string prefix = Hidden(final, kStagingTag);
  std::error_code error;
  for (fs::directory_iterator it(parent, error), end; !error && it != end; it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string pid_text = name.substr(prefix.size());
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(pid_text));
    if (pid == getpid() || kill(pid, 0) == 0 || errno != ESRCH) continue;
    if (Manifest(it->path()).is_null()) continue;
    std::error_code ignored;
    fs::remove_all(it->path(), ignored);
  }
}

// rename(2) that swaps two existing paths in one step (Linux renameat2
// RENAME_EXCHANGE); false where the file system cannot.
bool Exchange(const fs::path& a, const fs::path& b) {
#ifdef SYS_renameat2
  constexpr unsigned kRenameExchange = 1U << 1;
  return syscall(SYS_renameat2, AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), kRenameExchange) == 0;
#else
  (void)a;
  (void)b;
  return false;
#endif
}

std::atomic<int> g_signal{0};

extern "C" void OnInterrupt(int signal) {
  g_signal.store(signal);
  // A second Ctrl-C is not to be ignored: back to the default action.
  ::signal(signal, SIG_DFL);
}

}  // namespace

std::string OutputCommand(const fs::path& dir) {
  const nlohmann::json m = Manifest(dir);
  if (!m.is_object() || !m.contains("command") || !m["command"].is_string()) return "";
  return m["command"].get<std::string>();
}

void RequireReplaceable(const fs::path& dir, const std::string& command) {
  std::error_code error;
  const fs::file_status status = fs::symlink_status(dir, error);
  if (!fs::exists(status)) return;
  if (fs::is_symlink(status))
    throw InputError(dir.string() + ": is a symbolic link; the bed writes output folders only where it can replace "
                                    "them whole (give the folder it points to, or another --out)");
  if (!fs::is_directory(status))
    throw InputError(dir.string() + ": exists and is not a folder; choose another --out");
  if (fs::is_empty(dir, error)) return;
  const std::string made_by = OutputCommand(dir);
  if (made_by == command) return;
  throw InputError(dir.string() + ": exists, is not empty and " +
                   (made_by.empty() ? std::string("was not written by trailbed")
                                    : "was written by `trailbed " + made_by + "`") +
                   " (no " + kOutputManifest + " of `trailbed " + command +
                   "`); the bed replaces only its own results: choose another --out or empty it yourself");
}

void ClaimOutput(const fs::path& dir, const std::string& command) {
  RequireReplaceable(dir, command);
  fs::create_directories(dir);
  if (OutputCommand(dir) != command) WriteManifest(dir, command, false);
}

ScratchFolder::ScratchFolder(const std::string& what) {
  std::string pattern = (fs::temp_directory_path() / ("trailbed-" + what + "-XXXXXX")).string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error(pattern + ": cannot make a temporary folder (" + std::strerror(errno) + ")");
  path_ = pattern;
}

ScratchFolder::~ScratchFolder() {
  std::error_code ignored;
  fs::remove_all(path_, ignored);
}

OutputFolder::OutputFolder(fs::path final_dir, std::string command)
    : final_(std::move(final_dir)), command_(std::move(command)) {
  if (final_.filename().empty()) final_ = final_.parent_path();  // "out/" names "out"
  if (final_.filename() == "." || final_.filename() == "..") final_ = fs::absolute(final_).lexically_normal();
  if (final_.filename().empty()) final_ = final_.parent_path();
  RequireReplaceable(final_, command_);
  if (final_.has_parent_path()) fs::create_directories(final_.parent_path());
  RemoveStaleStaging(final_);
  staging_ = final_.parent_path() / Hidden(final_, kStagingTag + std::to_string(getpid()));
  std::error_code error;
  fs::remove_all(staging_, error);  // ours: this process's own name
  fs::create_directory(staging_);
  WriteManifest(staging_, command_, false);
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ignored;
  fs::remove_all(staging_, ignored);
}

void OutputFolder::Commit() {
  RequireReplaceable(final_, command_);  // still ours to replace
  WriteManifest(staging_, command_, true);
  std::error_code error;
  if (!fs::exists(fs::symlink_status(final_, error))) {
    fs::rename(staging_, final_);
  } else if (Exchange(staging_, final_)) {
    // The staging name now holds what was replaced.
  } else {
    const fs::path old = final_.parent_path() / Hidden(final_, ".old-" + std::to_string(getpid()));
    fs::remove_all(old, error);
    fs::rename(final_, old);
    fs::rename(staging_, final_);
    fs::rename(old, staging_);
  }
  committed_ = true;
  fs::remove_all(staging_, error);
}

void InstallInterruptHandlers() {
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int InterruptSignal() { return g_signal.load(); }

void ThrowIfInterrupted() {
  if (const int s = g_signal.load()) throw Interrupted(s);
}

}  // namespace trail::common
