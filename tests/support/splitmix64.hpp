#pragma once

// A seeded generator that gives the same numbers on every platform (unlike the standard
// distributions): the random models of the tests and of the benchmarks' generator.

#include <cstdint>

namespace hrisk::testing {

/// SplitMix64 (Steele, Lea & Flood 2014): tiny, fast, identical on every platform.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi] (inclusive; lo <= hi).
  std::uint64_t between(std::uint64_t lo, std::uint64_t hi) { return lo + next() % (hi - lo + 1); }
  bool chance(double p) { return uniform() < p; }
};

}  // namespace hrisk::testing
