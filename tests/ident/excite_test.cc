// The exciting trajectory (ident/excitation.h): every limit held at every
// sample, at rest at both ends, better conditioned than the random
// trajectories it is compared with, and the same bits run after run.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "ident/excitation.h"
#include "ident/identify.h"
#include "model/chain_arm.h"
#include "problem/problem_file.h"
#include "support/synthetic_log.h"

namespace armtune::ident {
namespace {

std::string Problem(const std::string& name) { return std::string(ARMTUNE_SOURCE_DIR) + "/problems/" + name; }

class ExciteArm : public ::testing::TestWithParam<const char*> {};

// With the default settings (the search's default budget too).
TEST_P(ExciteArm, HoldsEveryLimitAtEverySampleAndStartsAndEndsAtRest) {
  const ProblemSpec spec = LoadProblemFile(Problem(GetParam()));
  const ChainArm& arm = *spec.Plant().chain();
  const ExcitationSpec s;
  const Excitation e = Excite(arm, s, 2);
  const int n = arm.joints();
  ASSERT_EQ(e.q.rows(), 10001);
  for (int j = 0; j < n; ++j) {
    const double lo = std::isfinite(arm.lower_limits()[j]) ? arm.lower_limits()[j] : -M_PI;
    const double hi = std::isfinite(arm.upper_limits()[j]) ? arm.upper_limits()[j] : M_PI;
    EXPECT_GE(e.q.col(j).minCoeff(), lo) << "joint " << j + 1;
    EXPECT_LE(e.q.col(j).maxCoeff(), hi) << "joint " << j + 1;
    EXPECT_LE(e.dq.col(j).cwiseAbs().maxCoeff(), std::min(s.max_velocity, arm.velocity_limits()[j])) << "joint " << j + 1;
    EXPECT_LE(e.ddq.col(j).cwiseAbs().maxCoeff(), s.max_acceleration) << "joint " << j + 1;
    // The amplitude is the largest the limits allow: one of them is reached.
    const double c = e.trajectory.q0[j];
    const double reached = std::max({e.dq.col(j).cwiseAbs().maxCoeff() / e.max_velocity[j],
                                     e.ddq.col(j).cwiseAbs().maxCoeff() / e.max_acceleration[j],
                                     (e.q.col(j).maxCoeff() - c) / (e.upper[j] - c), (c - e.q.col(j).minCoeff()) / (c - e.lower[j])});
    EXPECT_GT(reached, 0.99) << "joint " << j + 1;
    for (long i : {0L, e.q.rows() - 1}) {
      EXPECT_NEAR(e.dq(i, j), 0, 1e-12);
      EXPECT_NEAR(e.ddq(i, j), 0, 1e-12);
    }
    EXPECT_NEAR(e.q(0, j), e.q(e.q.rows() - 1, j), 1e-12);
  }
  // At most a third of the condition number of a random feasible trajectory
  // of the same harmonics (the median of ten) on the PUMA 560 and the Panda.
  // The planar arm's few base parameters leave less to gain (0.46 of it).
  const bool spatial = std::string(GetParam()) != "planar3.toml";
  EXPECT_LE(e.condition, e.random_condition / (spatial ? 3 : 1.5)) << e.condition << " against " << e.random_condition;
  EXPECT_LE(e.condition, e.start_condition);
  EXPECT_LE(e.evaluations, s.max_evals);
  EXPECT_GT(e.evaluations, 10);
}

// The same bits run after run and for any thread count, on a smaller budget.
TEST(Excite, IsDeterministic) {
  const ProblemSpec spec = LoadProblemFile(Problem("planar3.toml"));
  const ChainArm& arm = *spec.Plant().chain();
  ExcitationSpec s;
  s.max_evals = 60;
  const Excitation e = Excite(arm, s, 1), again = Excite(arm, s, 1), two = Excite(arm, s, 2);
  EXPECT_EQ(again.q, e.q);
  EXPECT_EQ(again.condition, e.condition);
  EXPECT_EQ(again.evaluations, e.evaluations);
  EXPECT_EQ(two.q, e.q) << "two threads";
  EXPECT_EQ(two.condition, e.condition);
}

INSTANTIATE_TEST_SUITE_P(Shipped, ExciteArm, ::testing::Values("puma560-drives.toml", "panda.toml", "planar3.toml"));

// The trajectory is a [task] reference = "csv" file.
TEST(Excite, TheTrajectoryFeedsIdentification) {
  const ProblemSpec spec = LoadProblemFile(Problem("planar3.toml"));
  const ChainArm& arm = *spec.Plant().chain();
  ExcitationSpec s;
  s.max_evals = 200;
  const Excitation e = Excite(arm, s, 2);
  const RobotLog log = armtune::testing::SyntheticLog(arm, e.trajectory, 10, 1000, {0.05, 2.4e-5, 3});
  const Identification id = Identify(arm, log, nullptr, IdentifySpec{});
  EXPECT_LT(id.validation_rms.maxCoeff(), 1.2 * 0.05);
  EXPECT_LT(id.fit.condition, 10 * e.condition);  // the same trajectory, all of its samples
}

}  // namespace
}  // namespace armtune::ident
