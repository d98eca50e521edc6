#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "trail/common/validation.hpp"
#include "trail/scenario/strict_yaml.hpp"

namespace trail::scenario::strict {
namespace {

using common::InputError;

std::string At(const std::string& source, int line) {
  return line < 0 ? source : source + ":" + std::to_string(line + 1);
}

// The line (0-based) of the first byte that is not UTF-8, or -1.
int FirstBadUtf8Line(const std::string& text) {
  int line = 0;
  for (size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') ++line;
    size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n == 0 || i + n > text.size()) return line;
    for (size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) return line;
    // Overlong forms and surrogates are not UTF-8 either.
    const auto c1 = n > 1 ? static_cast<unsigned char>(text[i + 1]) : 0;
    if ((n == 2 && c < 0xC2) || (n == 3 && c == 0xE0 && c1 < 0xA0) || (n == 3 && c == 0xED && c1 >= 0xA0) ||
        (n == 4 && c == 0xF0 && c1 < 0x90) || (n == 4 && (c > 0xF4 || (c == 0xF4 && c1 >= 0x90))))
      return line;
    i += n;
  }
  return -1;
}

// YAML 1.2's plain forms of infinity and not-a-number.
bool NonFinite(const std::string& s) {
  static const std::set<std::string> forms{".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF", "-.inf",
                                           "-.Inf", "-.INF", ".nan", ".NaN", ".NAN"};
  if (forms.count(s)) return true;
  // A number too large for a double (1e999) reads as infinity.
  try {
    size_t used = 0;
    const double v = std::stod(s, &used);
    return used == s.size() && !std::isfinite(v);
  } catch (const std::out_of_range&) {
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

void Walk(const YAML::Node& n, const std::string& source, const std::string& key, int depth) {
  if (depth > kMaxYamlDepth)
    throw InputError(At(source, n.Mark().line) + ": nested deeper than " + std::to_string(kMaxYamlDepth) +
                     " levels (under '" + key + "')");
  if (n.IsScalar()) {
    if (n.Tag() == "?" && NonFinite(n.Scalar()))
      throw InputError(At(source, n.Mark().line) + ": key '" + key + "': value '" + n.Scalar() +
                       "' is not a finite number (infinity and NaN are never accepted)");
    return;
  }
  if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i) Walk(n[i], source, key + "[" + std::to_string(i) + "]", depth + 1);
    return;
  }
  if (!n.IsMap()) return;
  std::set<std::string> seen;
  for (const auto& kv : n) {
    if (!kv.first.IsScalar())
      throw InputError(At(source, kv.first.Mark().line) + ": a key under '" + (key.empty() ? "(top level)" : key) +
                       "' is a " + (kv.first.IsSequence() ? "list" : kv.first.IsMap() ? "map" : "null") +
                       "; keys are names");
    const std::string name = kv.first.Scalar();
    const std::string path = key.empty() ? name : key + "." + name;
    if (!seen.insert(name).second)
      throw InputError(At(source, kv.first.Mark().line) + ": key '" + path +
                       "' is given twice in the same map (which one was meant?)");
    Walk(kv.second, source, path, depth + 1);
  }
}

}  // namespace

YAML::Node LoadDocument(const std::string& text, const std::string& source) {
  if (text.size() > kMaxYamlBytes)
    throw InputError(source + ": " + std::to_string(text.size() >> 10) + " KB; a YAML file of the bed may hold at most " +
                     std::to_string(kMaxYamlBytes >> 20) + " MB");
  if (const int line = FirstBadUtf8Line(text); line >= 0)
    throw InputError(At(source, line) + ": the text is not UTF-8");
  // One document: yaml-cpp 0.7's LoadAll loops forever on a stray ','
  // (yaml-cpp issue 1040, fixed upstream after 0.8), so the document
  // markers are counted here, at the start of their lines as YAML requires.
  int markers = 0, line_no = 0, second_at = -1;
  bool content = false, ended = false;
  for (size_t start = 0; start < text.size(); ++line_no) {
    const size_t end = std::min(text.find('\n', start), text.size());
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    const bool start_marker = line.rfind("---", 0) == 0 && (line.size() == 3 || line[3] == ' ' || line[3] == '\t' || line[3] == '\r');
    const bool end_marker = line.rfind("...", 0) == 0 && (line.size() == 3 || line[3] == ' ' || line[3] == '\t' || line[3] == '\r');
    const size_t first = line.find_first_not_of(" \t\r");
    const bool blank = first == std::string::npos || line[first] == '#';
    if (start_marker) {
      ++markers;
      if ((markers > 1 || content || ended) && second_at < 0) second_at = line_no;
      content = true;
    } else if (end_marker) {
      ended = true;
    } else if (!blank && line[0] != '%') {
      if (ended && second_at < 0) second_at = line_no;
      content = true;
    }
  }
  if (second_at >= 0)
    throw InputError(At(source, second_at) + ": a second YAML document (after '---' or '...'); a file holds one document");
  std::vector<YAML::Node> docs(1);
  try {
    docs[0] = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw InputError(At(source, e.mark.line) + ": nested too deeply to read");
  } catch (const YAML::ParserException& e) {
    throw InputError(source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                     ": YAML syntax error: " + e.msg);
  }
  if (docs[0].IsNull() && content && text.find_first_not_of(" \t\r\n") != std::string::npos) {
    // Text that reads as no document at all (a stray ',') or as a null.
    const std::string trimmed = text.substr(text.find_first_not_of(" \t\r\n"));
    if (trimmed.rfind("~", 0) != 0 && trimmed.rfind("null", 0) != 0 && trimmed.rfind("---", 0) != 0)
      throw InputError(source + ": YAML syntax error: no document could be read from the text");
  }
  if (docs[0].IsNull())
    throw InputError(source + ": the file holds no keys (an empty file is refused; write {} for all defaults)");
  Walk(docs[0], source, "", 0);
  return docs[0];
}

}  // namespace trail::scenario::strict
