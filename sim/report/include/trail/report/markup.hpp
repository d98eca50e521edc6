#pragma once
// Text for HTML, SVG and XML reports. Used by the report and batch layers.

#include <string>

namespace trail::report::markup {

// `text` with &, <, >, " and ' escaped (element text and attribute values).
inline std::string Escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace trail::report::markup
