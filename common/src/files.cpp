#include "trail/common/files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace trail::common {
namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

namespace {

// Writes all of `text` to the open descriptor; false with errno on failure.
bool WriteAll(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

std::string Reason() { return std::strerror(errno); }

}  // namespace

void WriteFileAtomically(const fs::path& given, const std::string& text) {
  std::error_code error;
  fs::path path = given;
  // A symbolic link is followed: the file it points to is replaced, the
  // link stays.
  if (fs::is_symlink(fs::symlink_status(path, error))) {
    path = fs::weakly_canonical(path, error);
    if (error) throw std::runtime_error(given.string() + ": cannot follow the symbolic link (" + error.message() + ")");
  }
  const fs::file_status status = fs::status(path, error);
  if (fs::exists(status) && fs::is_directory(status))
    throw std::runtime_error(given.string() + ": is a folder, not a file");
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    // A device, a FIFO, a terminal (/dev/stdout): written in place.
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) throw std::runtime_error(given.string() + ": cannot open (" + Reason() + ")");
    const bool ok = WriteAll(fd, text);
    const std::string why = ok ? "" : Reason();
    if (::close(fd) != 0 && ok) throw std::runtime_error(given.string() + ": cannot write (" + Reason() + ")");
    if (!ok) throw std::runtime_error(given.string() + ": cannot write (" + why + ")");
    return;
  }
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(given.string() + ": cannot write (" + Reason() + ")");
  bool ok = WriteAll(fd, text);
  std::string why = ok ? "" : Reason();
  if (::close(fd) != 0 && ok) {
    ok = false;
    why = Reason();
  }
  if (ok && ::rename(tmp.c_str(), path.c_str()) != 0) {
    ok = false;
    why = Reason();
  }
  if (!ok) {
    ::unlink(tmp.c_str());
    throw std::runtime_error(given.string() + ": cannot write (" + why + ")");
  }
}

}  // namespace trail::common
