#pragma once
/// Angle constants: `deg * kDeg` is in radians, `rad / kDeg` in degrees.

#include <numbers>

namespace trail::common {

inline constexpr double kPi = std::numbers::pi;
/// One degree in radians.
inline constexpr double kDeg = kPi / 180.0;

}  // namespace trail::common
