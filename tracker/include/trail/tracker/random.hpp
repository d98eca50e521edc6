#pragma once
/// The tracker's own seeded random stream (particle sampling). The engine is
/// specified bit for bit by the standard and the transforms are ours, so runs
/// repeat exactly on every standard library.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace trail::tracker {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Standard normal; the polar form of Box-Muller, one value per call.
  double Gaussian() {
    double u, v, r2;
    do {
      u = 2.0 * Uniform() - 1.0;
      v = 2.0 * Uniform() - 1.0;
      r2 = u * u + v * v;
    } while (r2 >= 1.0 || r2 == 0.0);
    return u * std::sqrt(-2.0 * std::log(r2) / r2);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace trail::tracker
