// The hand-written kernels against libm, over the domains the simulator uses.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "common/batch_kernels.h"
#include "common/fast_math.h"

namespace armtune {
namespace {

TEST(FastMath, PowMatchesStdPow) {
  // |s| spans 1e-12..1e6 in practice; test 1e-300..1e300. The bound grows
  // with |a ln x| (the exponent's own rounding): 2e-16 * (1 + |a ln x|).
  double worst = 0;
  for (double a : {0.05, 0.3, 0.5, 0.77, 1.0}) {
    for (int k = -3000; k <= 3000; ++k) {
      const double x = std::pow(10.0, k / 10.0) * (1.0 + 0.37 * std::sin(k));
      const double ref = std::pow(x, a);
      const double rel = std::abs(FastPowNonNeg(x, a) - ref) / ref;
      const double bound = 4e-16 * (1.0 + std::abs(a * std::log(x)));
      EXPECT_LE(rel, bound) << "x=" << x << " a=" << a;
      worst = std::max(worst, rel / bound);
    }
  }
  EXPECT_EQ(FastPowNonNeg(0.0, 0.3), 0.0);
  EXPECT_EQ(FastPowNonNeg(1e-320, 0.3), 0.0);  // subnormals count as zero
  RecordProperty("worst_fraction_of_bound", std::to_string(worst));
}

TEST(FastMath, SinCosMatchStd) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1000.0, 1000.0);
  for (int k = 0; k < 200000; ++k) {
    const double x = k < 1000 ? (k - 500) * std::acos(-1.0) / 8 : u(rng);  // include multiples of pi/8
    double s, c;
    FastSinCos(x, &s, &c);
    // Absolute bound: range reduction error ~|x| 1e-19 plus ~2 ulp of 1.
    EXPECT_NEAR(s, std::sin(x), 5e-16) << x;
    EXPECT_NEAR(c, std::cos(x), 5e-16) << x;
  }
}

// The functions that replace glibc's on every path that makes a number
// (common/fast_math.h), against glibc over the domains armtune uses them in.
TEST(FastMath, Expm1TanhLog10AndExp10MatchLibm) {
  std::mt19937 rng(11);
  double worst_expm1 = 0, worst_tanh = 0, worst_log10 = 0, worst_exp10 = 0;
  for (int k = 0; k < 200000; ++k) {
    // Logarithmically spread magnitudes, both signs, and the switch at ln2/2.
    const double mag = std::pow(10.0, std::uniform_real_distribution<double>(-12, 1.3)(rng));
    const double x = (k % 2 ? -1 : 1) * mag;
    worst_expm1 = std::max(worst_expm1, std::abs(FastExpm1(x) - std::expm1(x)) / std::abs(std::expm1(x)));
    worst_tanh = std::max(worst_tanh, std::abs(FastTanh(x) - std::tanh(x)) / std::abs(std::tanh(x)));
    const double g = std::pow(10.0, std::uniform_real_distribution<double>(-6, 6)(rng));  // a gain
    worst_log10 = std::max(worst_log10, std::abs(FastLog10(g) - std::log10(g)) / std::max(1.0, std::abs(std::log10(g))));
    const double y = std::uniform_real_distribution<double>(-6, 6)(rng);  // a decision variable
    worst_exp10 = std::max(worst_exp10, std::abs(FastExp10(y) - std::pow(10.0, y)) / std::pow(10.0, y));
  }
  EXPECT_LE(worst_expm1, 4e-15);
  EXPECT_LE(worst_tanh, 4e-15);
  EXPECT_LE(worst_log10, 4e-15);
  EXPECT_LE(worst_exp10, 4e-14);  // the exponent's own rounding, |y ln 10| up to 14
  // The ends: exact zeros, saturation, odd symmetry, NaN passes through.
  EXPECT_EQ(FastTanh(0.0), 0.0);
  EXPECT_EQ(FastTanh(25.0), 1.0);
  EXPECT_EQ(FastTanh(-1e300), -1.0);
  EXPECT_EQ(FastTanh(-0.3), -FastTanh(0.3));
  EXPECT_TRUE(std::isnan(FastTanh(std::nan(""))));
  EXPECT_EQ(FastExpm1(0.0), 0.0);
  EXPECT_EQ(FastExp10(0.0), 1.0);
  RecordProperty("worst_tanh", std::to_string(worst_tanh));
}

TEST(BatchKernels, PidSmcCommandMatchesScalarFormula) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3, 3);
  double e[61], dq[61], x[61], f[61];
  for (int k = 0; k < 61; ++k) e[k] = u(rng), dq[k] = u(rng), x[k] = u(rng);
  e[10] = dq[10] = x[10] = 0;  // s = 0 exactly
  kernels::PidSmcCommand(e, dq, x, 61, 30, 12, 20, 5, 0.3, f);
  for (int k = 0; k < 61; ++k) {
    const double s = 30 * e[k] - 12 * dq[k] + 20 * x[k];
    const double ref = s + 5 * std::copysign(std::pow(std::abs(s), 0.3), s);
    EXPECT_NEAR(f[k], ref, 1e-13 * (1 + std::abs(ref)));
  }
  EXPECT_EQ(f[10], 0.0);
}

}  // namespace
}  // namespace armtune
