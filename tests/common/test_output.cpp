// Output folders and files: the bed replaces only what it made, whole or
// not at all, and writes devices and links without replacing them.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>

#include "trail/common/files.hpp"
#include "trail/common/output.hpp"
#include "trail/common/validation.hpp"

namespace trail::common {
namespace {
namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path dir = fs::path(TRAIL_BINARY_DIR) / "test_out" / ("output_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

size_t Entries(const fs::path& dir) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(OutputFolder, AFolderAppearsOnlyWhenCommittedAndReplacesItsOwnWhole) {
  const fs::path dir = Fresh("commit");
  const fs::path out = dir / "run";
  {
    OutputFolder folder(out, "run");
    WriteFileAtomically(folder.path() / "old_only.txt", "1");
    WriteFileAtomically(folder.path() / "report.json", "old");
    EXPECT_FALSE(fs::exists(out));  // nothing there until complete
    folder.Commit();
  }
  EXPECT_EQ(ReadFile(out / "report.json"), "old");
  EXPECT_EQ(OutputCommand(out), "run");
  {
    OutputFolder folder(out, "run");
    WriteFileAtomically(folder.path() / "report.json", "new");
    EXPECT_EQ(ReadFile(out / "report.json"), "old");  // the earlier result stays while the new one is made
    folder.Commit();
  }
  EXPECT_EQ(ReadFile(out / "report.json"), "new");
  EXPECT_FALSE(fs::exists(out / "old_only.txt"));  // replaced whole: nothing stale mixed in
  EXPECT_EQ(Entries(dir), 1u);                      // no staging or old folder left beside it
}

TEST(OutputFolder, AFailedRunLeavesTheEarlierResultAndNoStaging) {
  const fs::path dir = Fresh("fail");
  const fs::path out = dir / "run";
  {
    OutputFolder folder(out, "run");
    WriteFileAtomically(folder.path() / "report.json", "old");
    folder.Commit();
  }
  try {
    OutputFolder folder(out, "run");
    WriteFileAtomically(folder.path() / "report.json", "half");
    throw std::runtime_error("the run failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(ReadFile(out / "report.json"), "old");
  EXPECT_EQ(Entries(dir), 1u);
}

TEST(OutputFolder, AFolderTheBedDidNotMakeIsRefusedUntouched) {
  const fs::path dir = Fresh("foreign");
  const fs::path mine = dir / "photos";
  WriteFileAtomically(mine / "holiday.jpg", "precious");
  EXPECT_THROW(OutputFolder(mine, "render"), InputError);
  EXPECT_EQ(ReadFile(mine / "holiday.jpg"), "precious");
  // Another command's output is not this one's to replace either.
  {
    OutputFolder folder(dir / "world", "world");
    WriteFileAtomically(folder.path() / "map.png", "m");
    folder.Commit();
  }
  try {
    OutputFolder folder(dir / "world", "run");
    FAIL() << "replaced another command's output";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trailbed world"), std::string::npos) << e.what();
  }
  // A file, and a link, are not folders to replace.
  WriteFileAtomically(dir / "notes.txt", "n");
  EXPECT_THROW(OutputFolder(dir / "notes.txt", "run"), InputError);
  fs::create_directory_symlink(mine, dir / "link");
  EXPECT_THROW(OutputFolder(dir / "link", "run"), InputError);
  EXPECT_EQ(ReadFile(dir / "notes.txt"), "n");
  // An empty folder is fine to use.
  fs::create_directory(dir / "empty");
  {
    OutputFolder folder(dir / "empty", "run");
    WriteFileAtomically(folder.path() / "report.json", "r");
    folder.Commit();
  }
  EXPECT_EQ(ReadFile(dir / "empty" / "report.json"), "r");
}

TEST(OutputFolder, StagingOfAKilledProcessIsRemovedByTheNextCommand) {
  const fs::path dir = Fresh("stale");
  const fs::path out = dir / "run";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    OutputFolder folder(out, "run");
    WriteFileAtomically(folder.path() / "half.txt", "h");
    ::kill(::getpid(), SIGKILL);  // no destructor runs
    _exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(Entries(dir), 1u);  // the killed one's staging folder
  // A folder that merely looks like staging (no manifest) is not ours.
  fs::create_directory(dir / ".run.partial-999999999");
  {
    OutputFolder folder(out, "run");
    folder.Commit();
  }
  EXPECT_TRUE(fs::exists(out));
  EXPECT_TRUE(fs::exists(dir / ".run.partial-999999999"));
  EXPECT_EQ(Entries(dir), 2u);
}

TEST(OutputFolder, ClaimMarksAGrowingOutputAndRefusesAForeignOne) {
  const fs::path dir = Fresh("claim");
  ClaimOutput(dir / "suite", "suite");
  WriteFileAtomically(dir / "suite" / "summary.json", "{}");
  EXPECT_NO_THROW(ClaimOutput(dir / "suite", "suite"));  // resuming
  EXPECT_THROW(ClaimOutput(dir / "suite", "sweep"), InputError);
  WriteFileAtomically(dir / "mine" / "a.txt", "a");
  EXPECT_THROW(ClaimOutput(dir / "mine", "suite"), InputError);
  EXPECT_FALSE(fs::exists(dir / "mine" / kOutputManifest));
}

TEST(SafeName, OnlyOnePlainPathComponentIsANameForAnOutput) {
  for (const char* good : {"low_sun", "a", "sweep_001_s3", "x-1.5", "k=2+3"}) EXPECT_TRUE(IsSafeName(good)) << good;
  for (const char* bad : {"", ".", "..", "../x", "/tmp/x", "a/b", ".hidden", "-rf", "a b", "a\nb", "\xc3\xa9"})
    EXPECT_FALSE(IsSafeName(bad)) << bad;
  EXPECT_FALSE(IsSafeName(std::string(101, 'a')));
}

TEST(Files, ALinkIsFollowedAndADeviceOrFifoWrittenInPlace) {
  const fs::path dir = Fresh("special");
  WriteFileAtomically(dir / "target.json", "old");
  fs::create_symlink("target.json", dir / "link.json");
  WriteFileAtomically(dir / "link.json", "new");
  EXPECT_TRUE(fs::is_symlink(dir / "link.json"));  // the link stays a link
  EXPECT_EQ(ReadFile(dir / "target.json"), "new");
  EXPECT_EQ(Entries(dir), 2u);
  // A full device is a clear error, and the device is still a device.
  if (fs::exists("/dev/full")) {
    try {
      WriteFileAtomically("/dev/full", "x");
      FAIL() << "a write to /dev/full succeeded";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(fs::is_character_file("/dev/full"));
  }
  // A FIFO is written through, not replaced by a file.
  const fs::path fifo = dir / "pipe";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::string read_back;
  std::thread reader([&] { read_back = ReadFile(fifo); });
  WriteFileAtomically(fifo, "through the pipe");
  reader.join();
  EXPECT_EQ(read_back, "through the pipe");
  EXPECT_TRUE(fs::is_fifo(fifo));
}

}  // namespace
}  // namespace trail::common

#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
TEST(CrashReporter, ACrashPrintsItsStackAndDiesOfItsSignal) {
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    dup2(pipe_fds[1], STDERR_FILENO);
    close(pipe_fds[0]);
    trail::common::InstallCrashReporter();
    volatile int* nowhere = nullptr;
    *nowhere = 1;  // SIGSEGV
    _exit(0);
  }
  close(pipe_fds[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = read(pipe_fds[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<size_t>(n));
  close(pipe_fds[0]);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << text;
  EXPECT_EQ(WTERMSIG(status), SIGSEGV);
  EXPECT_NE(text.find("crashed (Segmentation fault)"), std::string::npos) << text;
  // At least the handler's and the crashing function's frames, one a line.
  EXPECT_GE(std::count(text.begin(), text.end(), '\n'), 3) << text;
  EXPECT_NE(text.find("test_common"), std::string::npos) << text;
}
#endif
