// Lanes: four independent doubles in one vector (GCC's and Clang's vector
// extension), and the handful of operations the hand-written math of
// common/fast_math.h and the closed-form arm need on them.
//
// Why: robust tuning, validation and compare's draws run one candidate on
// many plants; the simulator advances four of them together, one plant per
// lane (sim/simulator.cc). Every operation here is the IEEE operation the
// scalar code performs, lane by lane (add, multiply, divide, compare, bit
// operations; armtune builds with -ffp-contract=off, so nothing is fused),
// which is what makes a lane's result equal the scalar path's bit for bit.
// tests/common/lanes_test checks that for every function written on lanes.
//
// LaneOps<T> gives the same names for T = double and T = Lane4, so one
// template body serves both. The lane forms are always inlined: a Lane4
// passed to an out-of-line function would change the calling convention
// between the target_clones variants that use them (AVX register or memory).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

// Function multi-versioning (an AVX-512, an AVX2 and the baseline variant of
// a function, picked at load time) needs x86-64 and the loader's ifunc
// support (ELF with glibc); elsewhere, or when the build targets the host
// CPU anyway (ARMTUNE_NATIVE), each function is compiled once for the target.
#if defined(__x86_64__) && defined(__ELF__) && defined(__GLIBC__) && !defined(ARMTUNE_NO_CLONES)
#define ARMTUNE_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define ARMTUNE_CLONES
#endif

namespace armtune {

inline constexpr int kLanes = 4;
typedef double Lane4 __attribute__((vector_size(32)));
typedef long long LaneMask4 __attribute__((vector_size(32)));
typedef unsigned long long LaneBits4 __attribute__((vector_size(32)));

#define ARMTUNE_LANE_INLINE [[gnu::always_inline]] inline

template <class T>
struct LaneOps;

template <>
struct LaneOps<double> {
  using Bits = std::uint64_t;
  ARMTUNE_LANE_INLINE static Bits ToBits(double x) { return std::bit_cast<Bits>(x); }
  ARMTUNE_LANE_INLINE static double FromBits(Bits b) { return std::bit_cast<double>(b); }
  // The comparisons stay inside these functions: a bool passed to a
  // function, even an inlined one, keeps GCC from vectorizing a loop over it.
  // 1.0 where a > b (a >= b), else 0.0.
  ARMTUNE_LANE_INLINE static double OneIfGreater(double a, double b) { return static_cast<double>(a > b); }
  ARMTUNE_LANE_INLINE static double OneIfAtLeast(double a, double b) { return static_cast<double>(a >= b); }
  // a >= b ? x : y
  ARMTUNE_LANE_INLINE static double SelectAtLeast(double a, double b, double x, double y) { return a >= b ? x : y; }
  ARMTUNE_LANE_INLINE static double Splat(double x) { return x; }
  ARMTUNE_LANE_INLINE static double Abs(double x) { return std::abs(x); }
  ARMTUNE_LANE_INLINE static double CopySign(double magnitude, double sign) { return std::copysign(magnitude, sign); }
  // std::max and std::min: (a < b) ? b : a and (b < a) ? b : a, NaN and signed zeros included.
  ARMTUNE_LANE_INLINE static double Max(double a, double b) { return (a < b) ? b : a; }
  ARMTUNE_LANE_INLINE static double Min(double a, double b) { return (b < a) ? b : a; }
  ARMTUNE_LANE_INLINE static double Sqrt(double x) { return std::sqrt(x); }
};

template <>
struct LaneOps<Lane4> {
  using Bits = LaneBits4;
  ARMTUNE_LANE_INLINE static Bits ToBits(Lane4 x) { return reinterpret_cast<Bits>(x); }
  ARMTUNE_LANE_INLINE static Lane4 FromBits(Bits b) { return reinterpret_cast<Lane4>(b); }
  ARMTUNE_LANE_INLINE static Lane4 OneIf(LaneMask4 c) {
    return FromBits(reinterpret_cast<Bits>(c) & 0x3ff0000000000000ULL);  // the bits of 1.0, or of 0.0
  }
  ARMTUNE_LANE_INLINE static Lane4 OneIfGreater(Lane4 a, Lane4 b) { return OneIf(a > b); }
  ARMTUNE_LANE_INLINE static Lane4 OneIfAtLeast(Lane4 a, Lane4 b) { return OneIf(a >= b); }
  ARMTUNE_LANE_INLINE static Lane4 SelectAtLeast(Lane4 a, Lane4 b, Lane4 x, Lane4 y) { return Select(a >= b, x, y); }
  ARMTUNE_LANE_INLINE static Lane4 Splat(double x) { return Lane4{x, x, x, x}; }
  ARMTUNE_LANE_INLINE static Lane4 Select(LaneMask4 c, Lane4 a, Lane4 b) {
    const Bits m = reinterpret_cast<Bits>(c);
    return FromBits((m & ToBits(a)) | (~m & ToBits(b)));
  }
  ARMTUNE_LANE_INLINE static Lane4 Abs(Lane4 x) { return FromBits(ToBits(x) & 0x7fffffffffffffffULL); }
  ARMTUNE_LANE_INLINE static Lane4 CopySign(Lane4 magnitude, Lane4 sign) {
    return FromBits((ToBits(magnitude) & 0x7fffffffffffffffULL) | (ToBits(sign) & 0x8000000000000000ULL));
  }
  ARMTUNE_LANE_INLINE static Lane4 Max(Lane4 a, Lane4 b) { return Select(a < b, b, a); }
  ARMTUNE_LANE_INLINE static Lane4 Min(Lane4 a, Lane4 b) { return Select(b < a, b, a); }
  // Correctly rounded in IEEE arithmetic, so lane by lane it is the scalar's.
  ARMTUNE_LANE_INLINE static Lane4 Sqrt(Lane4 x) {
    return Lane4{std::sqrt(x[0]), std::sqrt(x[1]), std::sqrt(x[2]), std::sqrt(x[3])};
  }
};

// The four doubles at p (any alignment), and back.
ARMTUNE_LANE_INLINE Lane4 LoadLanes(const double* p) {
  Lane4 v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
ARMTUNE_LANE_INLINE void StoreLanes(Lane4 v, double* p) { __builtin_memcpy(p, &v, sizeof v); }

}  // namespace armtune
