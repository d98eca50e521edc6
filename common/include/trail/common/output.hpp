#pragma once
/// Output folders as the bed writes them: a command's result appears whole
/// or not at all, and the bed only ever replaces a folder it made itself.
///
/// A command writes into a fresh staging folder beside the final one
/// (".NAME.partial-PID"); Commit() marks it complete with a manifest
/// (.trailbed-output.json: the command that made it) and swaps it into
/// place in one rename, then removes what it replaced. A folder that is
/// not empty may only be replaced when its manifest names the same
/// command; anything else is refused before any work is done. A run that
/// fails, throws or is interrupted removes its staging folder on the way
/// out (a SIGKILL cannot; the next command on the same folder removes
/// stale staging folders whose process is gone).

#include <atomic>
#include <filesystem>
#include <string>

namespace trail::common {

/// The manifest's file name inside every output folder.
inline constexpr const char* kOutputManifest = ".trailbed-output.json";

/// The command named in `dir`'s manifest, or "" when it has none (or it
/// cannot be read).
std::string OutputCommand(const std::filesystem::path& dir);

/// Throws InputError unless `dir` may be used as `command`'s output:
/// missing, an empty folder, or a folder whose manifest names `command`.
void RequireReplaceable(const std::filesystem::path& dir, const std::string& command);

/// For commands whose output grows and resumes (suite, sweep, tune): checks
/// `dir` (RequireReplaceable), makes it when missing and marks it as
/// `command`'s. What is inside is then the command's to replace, file by
/// file and run folder by run folder.
void ClaimOutput(const std::filesystem::path& dir, const std::string& command);

/// Makes a fresh, empty folder of ours under the system's temporary folder
/// ("trailbed-WHAT-XXXXXX"), removed with everything in it when the object
/// goes.
class ScratchFolder {
 public:
  explicit ScratchFolder(const std::string& what);
  ~ScratchFolder();
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

class OutputFolder {
 public:
  /// Checks `final_dir` (RequireReplaceable) and makes the staging folder.
  OutputFolder(std::filesystem::path final_dir, std::string command);
  /// Removes the staging folder unless committed.
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  /// Where to write until Commit().
  const std::filesystem::path& path() const { return staging_; }
  /// Where the result will be.
  const std::filesystem::path& final_path() const { return final_; }

  /// Writes the manifest and moves the staging folder into place,
  /// replacing the earlier result as a whole. Throws on failure (the
  /// earlier result then stays).
  void Commit();

 private:
  std::filesystem::path final_, staging_;
  std::string command_;
  bool committed_{false};
};

/// Ctrl-C and `kill`: InstallInterruptHandlers() makes SIGINT and SIGTERM
/// set a flag instead of killing the process (a second one kills it);
/// long loops call ThrowIfInterrupted() at safe points, and the command
/// line turns the Interrupted exception into exit 128 + signal after the
/// destructors have removed partial output.
void InstallInterruptHandlers();
/// A crash (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT) prints the signal and
/// the call stack to stderr (addresses resolve with `addr2line -e BINARY
/// -f -C ADDRESS`), then dies of the same signal, so that a rare crash in
/// CI says where it was. Not installed under a sanitizer (its own report is
/// better).
void InstallCrashReporter();
/// The signal received (SIGINT, SIGTERM) or 0.
int InterruptSignal();
/// Throws Interrupted when a signal was received.
void ThrowIfInterrupted();

class Interrupted : public std::exception {
 public:
  explicit Interrupted(int signal) : signal_(signal) {}
  int signal() const { return signal_; }
  const char* what() const noexcept override { return "interrupted"; }

 private:
  int signal_;
};

}  // namespace trail::common
