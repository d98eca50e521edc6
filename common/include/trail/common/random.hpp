#pragma once
/// Seeded random streams. The engine (mt19937_64) is specified bit for bit
/// by the standard and the transforms below are ours, so a stream gives the
/// same numbers on every standard library (std::*_distribution does not).
/// One scenario seed is split into named streams by StreamSeed; every
/// consumer (the world, each sensor's noise, the tracker's particles) owns
/// its own Rng, passed by reference, never a global one.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string_view>

namespace trail::common {

/// An independent 64-bit seed for the stream `name` of `seed` (FNV-1a of the
/// name mixed into the seed by splitmix64's finaliser).
inline std::uint64_t StreamSeed(std::uint64_t seed, std::string_view name) {
  std::uint64_t h = 1469598103934665603ull;
  for (char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  std::uint64_t z = seed ^ h;
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/// One named random stream.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

  /// Standard normal by the Box-Muller transform (two uniforms a value).
  /// The worlds and the sensors draw theirs this way.
  double Normal() {
    const double u1 = 1.0 - Uniform();  // in (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

  /// Standard normal by Marsaglia's polar method (rejection; one value a
  /// call). The trackers' particle filters draw theirs this way; both
  /// transforms are kept because each fixes every run made with it.
  double NormalPolar() {
    double u, v, r2;
    do {
      u = 2.0 * Uniform() - 1.0;
      v = 2.0 * Uniform() - 1.0;
      r2 = u * u + v * v;
    } while (r2 >= 1.0 || r2 == 0.0);
    return u * std::sqrt(-2.0 * std::log(r2) / r2);
  }

  /// Raw 64 random bits.
  std::uint64_t Bits() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace trail::common
