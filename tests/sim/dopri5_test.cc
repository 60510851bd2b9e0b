// The integrator against analytic solutions, and its dense output.
#include <cmath>

#include <gtest/gtest.h>

#include "sim/dopri5.h"

namespace armtune {
namespace {

TEST(Dopri5, ExponentialDecayAndItsDenseOutputMatchTheAnalyticSolution) {
  auto rhs = [](double, const double* y, double* dy) { dy[0] = -y[0]; };
  std::array<double, 1> y{1.0};
  double worst = 0;
  long steps = 0;
  auto sink = [&](const DenseStep<1>& s) {
    ++steps;
    for (double th : {0.0, 0.25, 0.5, 0.75, 1.0})
      worst = std::max(worst, std::abs(s.Eval(0, th) - std::exp(-(s.t0 + th * s.h))));
    return true;
  };
  Dopri5Options opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  const auto r = IntegrateDopri5<1>(rhs, y, 0.0, 5.0, opt, sink);
  ASSERT_EQ(r.outcome, Dopri5Outcome::kCompleted);
  EXPECT_DOUBLE_EQ(r.t, 5.0);  // the last step lands on tf exactly
  EXPECT_NEAR(y[0], std::exp(-5.0), 1e-11);
  EXPECT_LE(worst, 1e-10);  // the 4th-order interpolant keeps the tolerance's order
  EXPECT_EQ(r.steps, steps);
  EXPECT_EQ(r.rhs_evals, 1 + 6 * (r.steps + r.rejected));
}

TEST(Dopri5, HarmonicOscillatorAtLooseAndTightTolerances) {
  auto rhs = [](double, const double* y, double* dy) { dy[0] = y[1]; dy[1] = -y[0]; };
  for (double rtol : {1e-3, 1e-6, 1e-10}) {
    std::array<double, 2> y{1.0, 0.0};
    double worst = 0;
    auto sink = [&](const DenseStep<2>& s) {
      for (double th : {0.3, 0.7})
        worst = std::max(worst, std::abs(s.Eval(0, th) - std::cos(s.t0 + th * s.h)));
      return true;
    };
    Dopri5Options opt;
    opt.rtol = rtol;
    opt.atol = rtol * 1e-3;
    IntegrateDopri5<2>(rhs, y, 0.0, 20.0, opt, sink);
    // Global error over ~3 periods stays within a modest multiple of rtol.
    EXPECT_LE(std::abs(y[0] - std::cos(20.0)), 200 * rtol) << rtol;
    EXPECT_LE(worst, 200 * rtol) << rtol;
  }
}

TEST(Dopri5, InterpolantIsContinuousAcrossSteps) {
  auto rhs = [](double t, const double* y, double* dy) { dy[0] = std::cos(3 * t) * y[0]; };
  std::array<double, 1> y{1.0};
  double prev_end = 1.0, worst = 0;
  auto sink = [&](const DenseStep<1>& s) {
    worst = std::max(worst, std::abs(s.Eval(0, 0.0) - prev_end) / std::abs(prev_end));
    prev_end = s.Eval(0, 1.0);
    return true;
  };
  Dopri5Options opt;
  IntegrateDopri5<1>(rhs, y, 0.0, 10.0, opt, sink);
  // The step's end value and the interpolant at theta = 1 are the same sum in
  // a different order, with coefficients up to ~10 that cancel: a few ulps.
  EXPECT_LE(worst, 4e-15);
  EXPECT_NEAR(prev_end, y[0], 1e-15 * std::abs(y[0]) + 1e-300);  // theta = 1 is the step's end
}

TEST(Dopri5, StopsOnBudgetAndOnSinkRequest) {
  auto rhs = [](double, const double* y, double* dy) { dy[0] = -50 * y[0]; };
  std::array<double, 1> y{1.0};
  Dopri5Options opt;
  opt.rtol = 1e-12;
  opt.atol = 1e-14;
  opt.max_rhs_evals = 100;
  auto r = IntegrateDopri5<1>(rhs, y, 0.0, 10.0, opt, [](const DenseStep<1>&) { return true; });
  EXPECT_EQ(r.outcome, Dopri5Outcome::kRhsBudget);
  EXPECT_LE(r.rhs_evals, 100);
  y = {1.0};
  opt.max_rhs_evals = 0;
  int calls = 0;
  r = IntegrateDopri5<1>(rhs, y, 0.0, 10.0, opt, [&](const DenseStep<1>&) { return ++calls < 3; });
  EXPECT_EQ(r.outcome, Dopri5Outcome::kStoppedBySink);
  EXPECT_EQ(calls, 3);
}

TEST(Dopri5, BlowUpIsReportedNotThrown) {
  // y' = y^2, y(0) = 1 blows up at t = 1.
  auto rhs = [](double, const double* y, double* dy) { dy[0] = y[0] * y[0]; };
  std::array<double, 1> y{1.0};
  Dopri5Options opt;
  const auto r = IntegrateDopri5<1>(rhs, y, 0.0, 2.0, opt, [](const DenseStep<1>&) { return true; });
  EXPECT_TRUE(r.outcome == Dopri5Outcome::kStepSizeUnderflow || r.outcome == Dopri5Outcome::kNonFinite);
  EXPECT_NEAR(r.t, 1.0, 1e-3);
}

}  // namespace
}  // namespace armtune
