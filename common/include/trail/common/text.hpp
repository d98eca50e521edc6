#pragma once
/// Numbers and lists as the bed prints them.

#include <string>
#include <vector>

namespace trail::common {

/// Shortest text that reads back as the same double ("%.17g"): traces,
/// logs and CSV files, so that they compare bit for bit.
std::string Exact(double value);

/// A number as a person reads it in a message: up to 4 significant digits.
std::string Short(double value);

/// A parameter's value as file names and plot labels carry it: up to 6
/// significant digits ("%.6g").
std::string Label(double value);

/// "a, b, c".
std::string Join(const std::vector<std::string>& items, const std::string& separator = ", ");

}  // namespace trail::common
