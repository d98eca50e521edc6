#pragma once
/// JSON files as the bed writes them: indented, one trailing newline, and
/// text that is not UTF-8 (a file name from a user's folder) replaced by
/// U+FFFD instead of throwing after the work is done.

#include <nlohmann/json.hpp>
#include <string>

namespace trail::common {

inline std::string JsonText(const nlohmann::json& j) {
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace trail::common
