// Branch-free pow, exp, log, tanh and sin/cos for the simulation hot path,
// and the only transcendental functions on any path that makes a number a
// report shows.
//
// Why hand-written, twice over:
// - Speed: the metric pass evaluates |s|^sigma twice and cos(q2) once at each
//   of 10 001 grid points, and the ODE right-hand side needs pow, sin and cos
//   at every evaluation. glibc's pow/cos are scalar calls, and Eigen 3.4's
//   vectorized log/exp for double (SSE2) measured no faster than scalar pow
//   here. These inline versions are plain arithmetic and integer bit
//   operations, so GCC vectorizes loops over them.
// - The same bits on every CPU: glibc picks its exp, log, pow, sin, cos,
//   expm1 (and so tanh) at load time among an SSE2, an FMA and an FMA4
//   build, and those round differently: measured on 200 000 arguments each,
//   about 1 result in 1 600 differs in the last bit between an AVX2 machine
//   and a baseline x86-64 one (qemu -cpu qemu64). These functions are
//   compiled with -ffp-contract=off like all of armtune, so every CPU (and
//   every target_clones variant) computes exactly the same operations.
// tests/common/fast_math_test checks them against libm (relative error
// <= 4e-15 for pow, exp, log, tanh; absolute <= 5e-16 for sin and cos), and
// tests/bench measures the gain.
//
// Domain: FastPowNonNeg(x, a) for x >= 0 finite and a in (0, 1] (the
// switching term, the step-size rule); FastSinCos(x) for |x| <= 1e5 rad (the
// simulator stops a run whose angles leave +-1e3 rad); FastLog for finite
// normal x > 0; FastExp and FastExpm1 for y <= 709; FastTanh for all finite x.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

#include "common/lanes.h"

namespace armtune {

namespace fast_math_detail {
inline constexpr double kLn2Hi = 6.93147180369123816490e-01;  // ln 2 split in two
inline constexpr double kLn2Lo = 1.90821492927058770002e-10;
inline constexpr double kInvLn2 = 1.44269504088896338700e+00;
inline constexpr double kSqrt2 = 1.41421356237309504880;
inline constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
inline constexpr double kTwoOverPi = 6.36619772367581382433e-01;
// pi/2 in three parts (fdlibm's Cody-Waite split): j * kPio2_1 is exact for |j| < 2^20.
inline constexpr double kPio2_1 = 1.57079632673412561417e+00;
inline constexpr double kPio2_2 = 6.07710050630396597660e-11;
inline constexpr double kPio2_3 = 2.02226624871116645580e-21;
}  // namespace fast_math_detail

// The bodies below are templates over T = double or Lane4 (common/lanes.h):
// the scalar functions are their double instances, and a lane computes the
// same operations as the scalar call on its own argument, bit for bit.
namespace fast_math_detail {

// Natural log of x > 0 (finite, normal); x = 2^e m, m in [sqrt(1/2), sqrt(2)),
// ln m = 2 atanh(z) with z = (m - 1)/(m + 1), |z| <= 0.1716 (series to z^21).
template <class T>
ARMTUNE_LANE_INLINE T Log(T x) {
  using O = LaneOps<T>;
  const typename O::Bits bits = O::ToBits(x);
  T e = O::FromBits((bits >> 52) | 0x4330000000000000ULL) - (4503599627370496.0 + 1023.0);
  T m = O::FromBits((bits & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL);
  const T big = O::OneIfGreater(m, O::Splat(kSqrt2));  // 0 or 1, no branch
  m *= 1.0 - 0.5 * big;
  e += big;
  const T z = (m - 1.0) / (m + 1.0);
  const T w = z * z;
  // 1 + w/3 + w^2/5 + ... + w^10/21 by Estrin's scheme (short dependency chains).
  const T w2 = w * w, w4 = w2 * w2, w8 = w4 * w4;
  const T series = ((1.0 + w * (1.0 / 3)) + w2 * ((1.0 / 5) + w * (1.0 / 7))) +
                   w4 * (((1.0 / 9) + w * (1.0 / 11)) + w2 * ((1.0 / 13) + w * (1.0 / 15))) +
                   w8 * (((1.0 / 17) + w * (1.0 / 19)) + w2 * (1.0 / 21));
  return e * kLn2Hi + (e * kLn2Lo + 2.0 * z * series);
}

// e^y for y in [-1500, 709]; below -708 the result is 0 (no subnormals).
template <class T>
ARMTUNE_LANE_INLINE T Exp(T y) {
  using O = LaneOps<T>;
  const T shifted = y * kInvLn2 + kRound;
  const T k = shifted - kRound;  // nearest integer to y / ln 2
  const T r = (y - k * kLn2Hi) - k * kLn2Lo;  // |r| <= ln2 / 2
  // Taylor series to r^13 by Estrin's scheme: sum_k r^k / k!.
  const T r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  const T p = ((1.0 + r) + r2 * ((1.0 / 2) + r * (1.0 / 6))) +
              r4 * (((1.0 / 24) + r * (1.0 / 120)) + r2 * ((1.0 / 720) + r * (1.0 / 5040))) +
              r8 * (((1.0 / 40320) + r * (1.0 / 362880)) + r2 * ((1.0 / 3628800) + r * (1.0 / 39916800)) +
                    r4 * ((1.0 / 479001600) + r * (1.0 / 6227020800.0)));
  // 2^k from the integer in the low bits of `shifted`; zero below 2^-1022.
  const typename O::Bits kbits = O::ToBits(shifted);
  const T scale = O::FromBits((kbits + 1023) << 52);
  return p * scale * O::OneIfAtLeast(k, O::Splat(-1022.0));
}

// x^a for x >= 0 and a > 0 (0^a = 0); A is T or double.
template <class T, class A>
ARMTUNE_LANE_INLINE T PowNonNeg(T x, A a) {
  using O = LaneOps<T>;
  constexpr double kTiny = 2.2250738585072014e-308;  // smallest normal double
  const T tiny = O::Splat(kTiny);
  const T positive = O::OneIfAtLeast(x, tiny);
  return Exp(a * Log(O::SelectAtLeast(x, tiny, x, O::Splat(1.0)))) * positive;
}

// sin x and cos x together, |x| <= 1e5.
template <class T>
ARMTUNE_LANE_INLINE void SinCos(T x, T* s, T* c) {
  using O = LaneOps<T>;
  using Bits = typename O::Bits;
  const T shifted = x * kTwoOverPi + kRound;
  const T j = shifted - kRound;
  const T r = ((x - j * kPio2_1) - j * kPio2_2) - j * kPio2_3;  // |r| <= pi/4
  const T w = r * r;
  // Taylor series of sin to r^17 and cos to r^18 by Estrin's scheme in w = r^2.
  const T w2 = w * w, w4 = w2 * w2, w8 = w4 * w4;
  const T sr = r * (((1.0 - w * (1.0 / 6)) + w2 * ((1.0 / 120) - w * (1.0 / 5040))) +
                    w4 * (((1.0 / 362880) - w * (1.0 / 39916800)) +
                          w2 * ((1.0 / 6227020800.0) - w * (1.0 / 1307674368000.0))) +
                    w8 * (1.0 / 355687428096000.0));
  const T cr = ((1.0 - w * 0.5) + w2 * ((1.0 / 24) - w * (1.0 / 720))) +
               w4 * (((1.0 / 40320) - w * (1.0 / 3628800)) + w2 * ((1.0 / 479001600) - w * (1.0 / 87178291200.0))) +
               w8 * ((1.0 / 20922789888000.0) - w * (1.0 / 6402373705728000.0));
  // Quadrant from the integer in the low bits of `shifted`; selections and
  // sign flips as bit operations so that loops over this stay branch-free.
  const Bits q = O::ToBits(shifted) & 3;
  const Bits odd = 0 - (q & 1);
  const Bits sb = O::ToBits(sr), cb = O::ToBits(cr);
  const Bits sv = (cb & odd) | (sb & ~odd);
  const Bits cv = (sb & odd) | (cb & ~odd);
  *s = O::FromBits(sv ^ ((q & 2) << 62));
  *c = O::FromBits(cv ^ (((q + 1) & 2) << 62));
}

}  // namespace fast_math_detail

inline double FastLog(double x) { return fast_math_detail::Log(x); }
inline double FastExp(double y) { return fast_math_detail::Exp(y); }
inline double FastPowNonNeg(double x, double a) { return fast_math_detail::PowNonNeg(x, a); }
inline void FastSinCos(double x, double* s, double* c) { fast_math_detail::SinCos(x, s, c); }

// The same on four lanes.
ARMTUNE_LANE_INLINE Lane4 FastPowNonNeg(Lane4 x, Lane4 a) { return fast_math_detail::PowNonNeg(x, a); }
ARMTUNE_LANE_INLINE void FastSinCos(Lane4 x, Lane4* s, Lane4* c) { fast_math_detail::SinCos(x, s, c); }

inline double FastCos(double x) {
  double s, c;
  FastSinCos(x, &s, &c);
  return c;
}

namespace fast_math_detail {

// e^y - 1 without the cancellation of e^y - 1 near 0: for |y| >= ln2 / 2,
// Exp(y) - 1; below, the Taylor series r + r^2/2! + ... + r^15/15! (next
// term < 1e-19 |y|). The lanes compute both and keep each lane's own.
template <class T>
ARMTUNE_LANE_INLINE T Expm1Series(T y) {
  const T r = y, r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  const T p = (((1.0 / 2) + r * (1.0 / 6)) + r2 * ((1.0 / 24) + r * (1.0 / 120))) +
              r4 * (((1.0 / 720) + r * (1.0 / 5040)) + r2 * ((1.0 / 40320) + r * (1.0 / 362880))) +
              r8 * (((1.0 / 3628800) + r * (1.0 / 39916800)) + r2 * ((1.0 / 479001600) + r * (1.0 / 6227020800.0)) +
                    r4 * (1.0 / 87178291200.0) + r4 * r * (1.0 / 1307674368000.0));
  return r + r2 * p;
}
inline constexpr double kExpm1Switch = 0.34657359027997264;  // ln2 / 2

// tanh x = -expm1(-2|x|) / (2 + expm1(-2|x|)) with the sign of x; 1 past
// |x| = 19.1, where tanh rounds to 1; NaN stays NaN.
ARMTUNE_LANE_INLINE Lane4 Tanh(Lane4 x) {
  using O = LaneOps<Lane4>;
  const Lane4 a = O::Abs(x), y = -2.0 * a;
  const Lane4 t = O::Select(O::Abs(y) >= kExpm1Switch, Exp(y) - 1.0, Expm1Series(y));
  const Lane4 inside = O::CopySign(-t / (2.0 + t), x);
  const Lane4 outside = O::Select(x != x, x, O::CopySign(O::Splat(1.0), x));
  return O::Select(a < 19.1, inside, outside);
}

}  // namespace fast_math_detail

inline double FastExpm1(double y) {
  if (std::abs(y) >= fast_math_detail::kExpm1Switch) return FastExp(y) - 1.0;  // no cancellation
  return fast_math_detail::Expm1Series(y);
}

inline double FastTanh(double x) {
  const double a = std::abs(x);
  if (!(a < 19.1)) return std::isnan(x) ? x : std::copysign(1.0, x);
  const double t = FastExpm1(-2.0 * a);
  return std::copysign(-t / (2.0 + t), x);
}
// The same on four lanes, each lane the scalar's operations on its argument.
ARMTUNE_LANE_INLINE Lane4 FastTanh(Lane4 x) { return fast_math_detail::Tanh(x); }

// log10 x and 10^y through FastLog and FastExp.
inline double FastLog10(double x) { return FastLog(x) * 0.43429448190325182765; }
inline double FastExp10(double y) { return FastExp(y * 2.30258509299404568402); }

}  // namespace armtune
