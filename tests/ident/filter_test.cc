// Filtering and differentiation (ident/filter.h) against closed forms.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "ident/filter.h"

namespace armtune::ident {
namespace {

Eigen::VectorXd Sine(long n, double f, double fs, double phase = 0.3) {
  Eigen::VectorXd x(n);
  for (long i = 0; i < n; ++i) x[i] = std::sin(2 * std::numbers::pi * f * static_cast<double>(i) / fs + phase);
  return x;
}

// A sine comes out of the forward-backward filter scaled by the closed-form
// power gain of the bilinear-transformed Butterworth, with no phase shift.
TEST(LowPass, ScalesASineByTheClosedFormGainWithoutPhase) {
  const double fs = 1000;
  for (int order : {1, 2, 3, 4, 6})
    for (double f : {1.0, 8.0, 20.0, 35.0}) {
      const LowPass lp(order, 20, fs);
      const Eigen::VectorXd x = Sine(20000, f, fs);
      const Eigen::VectorXd y = lp.FiltFilt(x);
      const double g = 1 / (1 + std::pow(std::tan(std::numbers::pi * f / fs) / std::tan(std::numbers::pi * 20 / fs), 2 * order));
      EXPECT_NEAR(lp.PowerGain(f), g, 1e-14);
      double worst = 0;
      for (long i = 5000; i < 15000; ++i) worst = std::max(worst, std::abs(y[i] - g * x[i]));
      EXPECT_LT(worst, 1e-9) << "order " << order << ", " << f << " Hz";
    }
}

// Odd reflection and the steady-state start pass a ramp through unchanged,
// ends included, to what is left of the start's transient after the six
// padded periods of the cutoff (a constant start meets a ramp's slope).
TEST(LowPass, PassesARampUnchangedToTheEnds) {
  const LowPass lp(4, 10, 1000);
  Eigen::VectorXd x(3000);
  for (long i = 0; i < x.size(); ++i) x[i] = 0.5 + 1e-3 * static_cast<double>(i);
  const Eigen::VectorXd y = lp.FiltFilt(x);
  EXPECT_LT((y - x).lpNorm<Eigen::Infinity>(), 1e-8);
  EXPECT_EQ(lp.EdgeSamples(), 100);
  EXPECT_EQ(lp.PadSamples(), 600);
}

TEST(LowPass, RefusesACutoffAtOrAboveNyquist) {
  EXPECT_THROW(LowPass(4, 500, 1000), std::invalid_argument);
  EXPECT_THROW(LowPass(0, 10, 1000), std::invalid_argument);
}

// Central differences of sin(w t): (sin(w h) / h) cos(w t) and
// -(2 (1 - cos(w h)) / h^2) sin(w t), exactly.
TEST(Derivative, CentralDifferencesOfASineAreTheClosedForm) {
  const double h = 1e-3, w = 2 * std::numbers::pi * 3;
  Eigen::VectorXd x(2000);
  for (long i = 0; i < x.size(); ++i) x[i] = std::sin(w * h * static_cast<double>(i));
  const Eigen::VectorXd d = Derivative(x, h), dd = SecondDerivative(x, h);
  double worst1 = 0, worst2 = 0;
  for (long i = 1; i + 1 < x.size(); ++i) {
    const double t = h * static_cast<double>(i);
    worst1 = std::max(worst1, std::abs(d[i] - std::sin(w * h) / h * std::cos(w * t)));
    worst2 = std::max(worst2, std::abs(dd[i] + 2 * (1 - std::cos(w * h)) / (h * h) * std::sin(w * t)));
  }
  EXPECT_LT(worst1, 1e-9);
  EXPECT_LT(worst2, 1e-4);  // the second difference divides rounding by h^2 = 1e-6
  // The ends are second-order one-sided: exact on a parabola.
  Eigen::VectorXd p(10);
  for (long i = 0; i < p.size(); ++i) p[i] = 2 + 3 * h * static_cast<double>(i) + 5 * std::pow(h * static_cast<double>(i), 2);
  const Eigen::VectorXd dp = Derivative(p, h), ddp = SecondDerivative(p, h);
  EXPECT_NEAR(dp[0], 3, 1e-9);
  EXPECT_NEAR(dp[9], 3 + 10 * 9 * h, 1e-9);
  EXPECT_NEAR(ddp[0], 10, 1e-4);
  EXPECT_NEAR(ddp[9], 10, 1e-4);
}

}  // namespace
}  // namespace armtune::ident
