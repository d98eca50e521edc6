#include "trail/common/validation.hpp"

#include <cmath>
#include <cstdio>

namespace trail::common {

ValidationError::ValidationError(std::string key, std::string value, std::string rule)
    : std::invalid_argument(key + (value.empty() ? "" : " = " + value) + " is invalid: " + rule),
      key_(std::move(key)),
      value_(std::move(value)),
      rule_(std::move(rule)) {}

ValidationError ValidationError::Under(const std::string& prefix) const {
  if (prefix.empty()) return *this;
  const bool dot = !key_.empty() && key_.front() != '[';
  return ValidationError(prefix + (dot ? "." : "") + key_, value_, rule_);
}

std::string ValueText(double value) {
  char buf[40];
  if (std::isfinite(value) && value == std::floor(value) && std::abs(value) < 1e15)
    std::snprintf(buf, sizeof buf, "%.0f", value);
  else
    std::snprintf(buf, sizeof buf, "%.10g", value);
  return buf;
}

bool IsSafeName(const std::string& name) {
  return !name.empty() && name.size() <= 100 && name[0] != '.' && name[0] != '-' &&
         name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._+=-") ==
             std::string::npos;
}

void Require(bool ok, const std::string& key, double value, const std::string& rule) {
  if (!ok) throw ValidationError(key, ValueText(value), rule);
}

void Require(bool ok, const std::string& key, const std::string& value, const std::string& rule) {
  if (!ok) throw ValidationError(key, "'" + value + "'", rule);
}

}  // namespace trail::common
