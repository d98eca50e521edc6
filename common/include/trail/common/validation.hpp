#pragma once
/// Bad configuration as one structured error: the key path of the value
/// (e.g. "camera.width", "lidars[1].rate_hz"), the value as given and the
/// rule it breaks. Built where the rule is checked, with the key relative
/// to the struct being checked; each enclosing struct puts its own key in
/// front (Under), so the scenario reader finds the file and line of the key
/// from the path itself.

#include <stdexcept>
#include <string>

namespace trail::common {

class ValidationError : public std::invalid_argument {
 public:
  /// `rule` completes "<key> = <value> is invalid: ", e.g. "must be in [16, 4096]".
  ValidationError(std::string key, std::string value, std::string rule);

  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& rule() const { return rule_; }

  /// The same error with `prefix` in front of its key ("tracker.arc" and
  /// "particles" give "tracker.arc.particles"; a prefix ending in ']' or an
  /// empty key takes no dot).
  ValidationError Under(const std::string& prefix) const;

 private:
  std::string key_, value_, rule_;
};

/// A number as a message shows it: integers without a fraction, others with
/// up to 10 significant digits ("640", "0.25", "1e+30", "nan").
std::string ValueText(double value);

/// Throws ValidationError(key, ValueText(value), rule) unless `ok`.
void Require(bool ok, const std::string& key, double value, const std::string& rule);
/// The same for a text value (shown in quotes).
void Require(bool ok, const std::string& key, const std::string& value, const std::string& rule);

/// True when `name` can be one component of an output path (a run's
/// folder, a sensor's file): 1-100 characters of letters, digits and
/// ._+=-, not starting with '.' or '-' (so never "", ".", ".." or a path).
bool IsSafeName(const std::string& name);
/// The rule IsSafeName checks, as ValidationError's `rule`.
inline constexpr const char* kSafeNameRule =
    "must be 1-100 characters of letters, digits and ._+=- not starting with '.' or '-' (it names output files and "
    "folders)";

/// True when lo <= v <= hi (false for NaN).
inline bool InRange(double v, double lo, double hi) { return v >= lo && v <= hi; }

/// Calls `check()`; a ValidationError from it gets `prefix` in front of its key.
template <class F>
void Within(const std::string& prefix, F&& check) {
  try {
    check();
  } catch (const ValidationError& e) {
    throw e.Under(prefix);
  }
}

}  // namespace trail::common

namespace trail::common {

/// Bad input from a file or the command line, for a person to fix: the
/// message names the file (and line), the key and what is allowed. The
/// command line reports it and exits 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace trail::common
