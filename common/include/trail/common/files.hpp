#pragma once
/// Files as the bed writes them: whole or not at all.

#include <filesystem>
#include <string>

namespace trail::common {

/// The whole file as bytes; throws std::runtime_error naming it when it
/// cannot be read.
std::string ReadFile(const std::filesystem::path& path);

/// Writes `text` to a temporary file beside `path` and renames it over
/// `path`, so a reader never meets half a file (the parent folder is made
/// when missing). Throws std::runtime_error naming the file when it cannot
/// be written; no temporary file is left behind.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace trail::common
