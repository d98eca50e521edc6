#pragma once
// Shared by the libFuzzer targets: a scratch folder of this process, files
// written into it, and what counts as a clean rejection. A target calls the
// reader a user's file reaches; bad input must come back as
// common::InputError (or ValidationError) — anything else, a crash, a leak
// or a hang is a finding.

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "trail/common/validation.hpp"

namespace trail::fuzz {

/// This process's scratch folder (made on first use, under $TMPDIR).
inline const std::filesystem::path& Scratch() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("trailbed-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(std::filesystem::temp_directory_path() /
                                      ("trailbed-fuzz-" + std::to_string(::getpid())),
                                  ignored);
    });
    return d;
  }();
  return dir;
}

inline std::filesystem::path Write(const std::string& name, const std::string& bytes) {
  const std::filesystem::path p = Scratch() / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
  return p;
}

inline std::string Text(const std::uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// Calls `f`; a clean rejection of bad input is fine, anything else escapes.
template <class F>
void Rejected(F&& f) {
  try {
    f();
  } catch (const common::InputError&) {
  } catch (const common::ValidationError&) {
  }
}

}  // namespace trail::fuzz
