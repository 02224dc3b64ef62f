// Portable deterministic randomness for synth: counter-based hashing (splitmix64), so any
// frame's noise is a pure function of (seed, frame, item) and the same on every platform
// (no std:: distributions, whose output is implementation-defined).
#pragma once

#include <cstdint>

namespace t3dv::synth {

inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

inline std::uint64_t hash3(std::uint64_t a, std::uint64_t b, std::uint64_t c = 0) {
  return mix64(mix64(mix64(a) ^ b) ^ c);
}

/// Uniform double in [0, 1) from the top 53 bits.
inline double unit_double(std::uint64_t x) {
  return double(x >> 11) * 0x1.0p-53;
}

/// A small sequential generator (for shuffling and retiming the script).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(mix64(seed ^ 0x5eed5eed5eedull)) {}
  std::uint64_t next() { return mix64(state_++); }
  double uniform() { return unit_double(next()); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), n > 0 (rejection-free multiply-shift; bias < 2^-32 for small n).
  std::uint64_t below(std::uint64_t n) { return std::uint64_t((next() >> 32) * n >> 32); }

 private:
  std::uint64_t state_;
};

}  // namespace t3dv::synth
