// Counter-based random numbers: a value is a pure function of (seed, index,
// channel), so runs are reproducible whatever order or thread draws them,
// and nothing is allocated. splitmix64 (Steele, Lea, Flood 2014) as the mixer.
#pragma once

#include <cmath>
#include <cstdint>

#include "common/fast_math.h"

namespace armtune {

inline std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Uniform in (0, 1).
inline double Uniform01(std::uint64_t seed, long index, int channel, std::uint64_t salt = 0) {
  const std::uint64_t key = SplitMix64(seed ^ salt) ^ (static_cast<std::uint64_t>(index) * 16 + static_cast<std::uint64_t>(channel));
  return (static_cast<double>(SplitMix64(key) >> 11) + 0.5) * 0x1.0p-53;
}

// Standard normal (Box-Muller on two independent uniforms).
inline double Gaussian(std::uint64_t seed, long index, int channel) {
  const double u1 = Uniform01(seed, index, channel, 0x6e6f697365ULL);
  const double u2 = Uniform01(seed, index, channel, 0x626f786d75ULL);
  return std::sqrt(-2.0 * FastLog(u1)) * FastCos(2.0 * 3.14159265358979323846 * u2);
}

}  // namespace armtune
