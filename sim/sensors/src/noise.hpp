#pragma once
// Counter-based random numbers for per-pixel sensor noise (internal to
// sim/): the noise of a pixel depends only on (seed, frame, pixel), so any
// loop order gives the same image, and a table makes a normal deviate cost
// one lookup.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace trail::sensors::noise {

// splitmix64's finaliser.
inline std::uint64_t Mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Uniform in [0, 1) from the low 24 bits.
inline float Unit(std::uint64_t bits) { return static_cast<float>(bits & 0xffffff) * (1.0f / 16777216.0f); }

// Entry i is the standard normal quantile at (i + 0.5) / 4096: a uniform
// 12-bit index gives a normal deviate (4096 values, tails to 3.5 sigma).
// 16 KB, so it stays in the first-level cache beside a frame's pixels (a
// 64k-entry table, missing the cache after each render, cost three times
// as much).
constexpr int kNormalBits = 12;
const std::array<float, 1 << kNormalBits>& NormalTable();
// The normal deviate of the 12 bits of `bits` from bit `at` on.
inline float Normal(std::uint64_t bits, int at) { return NormalTable()[(bits >> at) & ((1u << kNormalBits) - 1)]; }

// Branch-free clamp and square root for the per-pixel loops: near black
// the noise's sign is a coin toss, and the branches GCC makes of std::clamp
// and of sqrt's errno check (mispredicted half the time) cost four times the
// arithmetic.
inline float Clamp(float v, float lo, float hi) {
#if defined(__SSE2__)
  return _mm_cvtss_f32(_mm_min_ss(_mm_max_ss(_mm_set_ss(v), _mm_set_ss(lo)), _mm_set_ss(hi)));
#else
  return std::min(std::max(v, lo), hi);
#endif
}
inline float Sqrt(float v) {
#if defined(__SSE2__)
  return _mm_cvtss_f32(_mm_sqrt_ss(_mm_set_ss(v)));
#else
  return std::sqrt(v);
#endif
}

}  // namespace trail::sensors::noise
