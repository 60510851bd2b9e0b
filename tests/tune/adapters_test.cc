// Every optimizer adapter on problems with known minima, before the arm.
#include <cmath>

#include <gtest/gtest.h>

#include "tune/optimizer.h"

namespace armtune {
namespace {

BoxProblem Bowl() {
  BoxProblem p;
  p.n = 3;
  p.lower = {-5, -5, -5};
  p.upper = {5, 5, 5};
  p.start = {0, 0, 0};
  p.eval = [](const double* x, double* f, std::vector<double>* g) {
    *f = std::pow(x[0] - 1.5, 2) + std::pow(x[1] + 2.0, 2) + std::pow(x[2] - 0.25, 2);
    g->clear();
    return true;
  };
  return p;
}

BoxProblem Rosenbrock() {
  BoxProblem p;
  p.n = 2;
  p.lower = {-2, -2};
  p.upper = {2, 2};
  p.start = {-1.2, 1.0};
  p.eval = [](const double* x, double* f, std::vector<double>* g) {
    *f = 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2);
    g->clear();
    return true;
  };
  p.num_residuals = 2;
  p.residuals = [](const double* x, double* r) {
    r[0] = 10 * (x[1] - x[0] * x[0]);
    r[1] = 1 - x[0];
    return true;
  };
  return p;
}

// min (x-2)^2 + (y-2)^2 subject to x + y <= 2: the optimum is (1, 1), f = 2.
BoxProblem ConstrainedBowl() {
  BoxProblem p;
  p.n = 2;
  p.num_constraints = 1;
  p.lower = {-4, -4};
  p.upper = {4, 4};
  p.start = {-1, -1};
  p.eval = [](const double* x, double* f, std::vector<double>* g) {
    *f = std::pow(x[0] - 2, 2) + std::pow(x[1] - 2, 2);
    *g = {x[0] + x[1] - 2};
    return true;
  };
  return p;
}

class NloptAdapter : public ::testing::TestWithParam<std::string> {};

TEST_P(NloptAdapter, FindsTheMinimumOfABowl) {
  const RestartOutcome r = RunNlopt(Bowl(), GetParam(), 4000, 1, nullptr, nullptr);
  // Local methods converge to ~xtol; the stochastic global ones within 4000
  // evaluations reach ~1e-3 in each coordinate at worst (ESCH is the slowest).
  EXPECT_NEAR(r.x[0], 1.5, 0.05) << GetParam();
  EXPECT_NEAR(r.x[1], -2.0, 0.05) << GetParam();
  EXPECT_NEAR(r.x[2], 0.25, 0.05) << GetParam();
  EXPECT_LE(r.evaluations, 4000);
}

TEST_P(NloptAdapter, RespectsAnInequalityConstraint) {
  const RestartOutcome r = RunNlopt(ConstrainedBowl(), GetParam(), 4000, 1, nullptr, nullptr);
  // Native constraints (ISRES, COBYLA, AUGLAG) and the exact penalty (weight
  // 10 > the Lagrange multiplier 2) share the optimum (1, 1). ESCH, an
  // evolution strategy, creeps along the kink of the penalty: 0.2.
  const double tol = GetParam() == "GN_ESCH" ? 0.2 : 0.05;
  EXPECT_NEAR(r.x[0], 1.0, tol) << GetParam();
  EXPECT_NEAR(r.x[1], 1.0, tol) << GetParam();
  EXPECT_LE(r.x[0] + r.x[1], 2.0 + 1e-3) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(All, NloptAdapter, ::testing::ValuesIn(NloptAlgorithms()),
                         [](const auto& info) { return info.param; });

TEST(NloptAdapter, LocalMethodsSolveRosenbrock) {
  for (const char* a : {"LN_BOBYQA", "LN_SBPLX", "LN_NELDERMEAD", "LN_COBYLA"}) {
    const RestartOutcome r = RunNlopt(Rosenbrock(), a, 5000, 1, nullptr, nullptr);
    // COBYLA's linear models crawl along the curved valley and stop near
    // (0.98, 0.97); the quadratic-model and simplex methods get within 1e-2.
    const double tol = std::string(a) == "LN_COBYLA" ? 0.05 : 1e-2;
    EXPECT_NEAR(r.x[0], 1.0, tol) << a;
    EXPECT_NEAR(r.x[1], 1.0, 2 * tol) << a;
  }
}

TEST(NloptAdapter, SameSeedSameResultForStochasticMethods) {
  for (const char* a : {"GN_ISRES", "GN_CRS2_LM", "GN_ESCH"}) {
    const RestartOutcome r1 = RunNlopt(Rosenbrock(), a, 500, 7, nullptr, nullptr);
    const RestartOutcome r2 = RunNlopt(Rosenbrock(), a, 500, 7, nullptr, nullptr);
    const RestartOutcome r3 = RunNlopt(Rosenbrock(), a, 500, 8, nullptr, nullptr);
    EXPECT_EQ(r1.x, r2.x) << a;
    EXPECT_NE(r1.x, r3.x) << a;
  }
}

TEST(NloptAdapter, UncomputablePointsAndStopRequestsDoNotThrow) {
  BoxProblem p = Bowl();
  p.eval = [](const double* x, double* f, std::vector<double>* g) {
    g->clear();
    *f = std::pow(x[0] - 1.5, 2) + x[1] * x[1] + x[2] * x[2];
    return x[0] < 3;  // "diverged" beyond x0 = 3
  };
  const RestartOutcome r = RunNlopt(p, "GN_CRS2_LM", 2000, 1, nullptr, nullptr);
  EXPECT_TRUE(std::isfinite(r.f));
  EXPECT_NEAR(r.x[0], 1.5, 0.05);
  std::atomic<bool> stop{true};
  const RestartOutcome s = RunNlopt(Bowl(), "LN_COBYLA", 2000, 1, &stop, nullptr);
  EXPECT_EQ(s.stop_reason, StopReason::kInterrupted);
  EXPECT_EQ(s.evaluations, 0);
}

TEST(CeresAdapter, SolvesRosenbrockInLeastSquaresForm) {
  const RestartOutcome r = RunCeres(Rosenbrock(), 2000, nullptr, nullptr);
  EXPECT_NEAR(r.x[0], 1.0, 1e-4);
  EXPECT_NEAR(r.x[1], 1.0, 1e-4);
  EXPECT_LT(r.f, 1e-8);
}

TEST(CeresAdapter, HonoursBoundsAndBudget) {
  BoxProblem p = Rosenbrock();
  p.upper = {0.5, 2};  // the minimum (1, 1) is outside: the bound is active
  const RestartOutcome r = RunCeres(p, 2000, nullptr, nullptr);
  EXPECT_LE(r.x[0], 0.5 + 1e-12);
  // Ceres stops on its function tolerance near the active bound: 5e-3.
  EXPECT_NEAR(r.x[0], 0.5, 5e-3);
  EXPECT_NEAR(r.x[1], 0.25, 5e-3);
  const RestartOutcome b = RunCeres(Rosenbrock(), 10, nullptr, nullptr);
  EXPECT_EQ(b.stop_reason, StopReason::kMaxEvaluations);
}

}  // namespace
}  // namespace armtune

namespace armtune {
namespace {
// The report's stop_reason text: each reason once, in name order, counted.
TEST(StopSummary, CountsEachReasonOnceInNameOrder) {
  EXPECT_EQ(StopSummary({StopReason::kXtolReached, StopReason::kMaxEvaluations, StopReason::kMaxEvaluations,
                         StopReason::kCeresConvergence}),
            "CONVERGENCE; max evaluations reached x2; xtol reached");
  EXPECT_EQ(StopSummary({StopReason::kRoundoffLimited}), "roundoff limited (best point kept)");
  EXPECT_EQ(StopSummary({}), "");
}
}  // namespace
}  // namespace armtune
