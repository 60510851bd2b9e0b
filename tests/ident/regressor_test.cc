// The Newton-Euler regressor (ident/regressor.h) against the inverse
// dynamics it must reproduce: Y(q, dq, ddq) pi equals rigid::InverseDynamics
// plus the drives' friction torque on every shipped arm, at random states,
// to 1e-12 relative, both for the arm's own parameters and for random other
// ones (so every column is checked, not only the sum the arm weighs them by).
// The inverse dynamics runs a different recursion in different frames (the
// axis-aligned ones of RigidChain::Prepare) and is itself checked against
// KDL and an Euler-Lagrange model in tests/model.
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "ident/regressor.h"
#include "model/chain_arm.h"
#include "problem/problem_file.h"

namespace armtune::ident {
namespace {

std::string Problem(const std::string& name) { return std::string(ARMTUNE_SOURCE_DIR) + "/problems/" + name; }

// tau of the chain at a state: rigid-body terms (with the armature) plus friction.
JVec Torque(const RigidChain& c, const JointDrives& d, const JVec& q, const JVec& dq, const JVec& ddq) {
  JVec tau(c.n);
  rigid::InverseDynamics(c, q, &dq, &ddq, true, &tau);
  for (int k = 0; k < c.n; ++k) tau[k] += d.FrictionTorque(k, dq[k]);
  return tau;
}

struct State {
  JVec q, dq, ddq;
};
State RandomState(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> angle(-3.1, 3.1), rate(-2.0, 2.0), acc(-6.0, 6.0);
  State s{JVec(n), JVec(n), JVec(n)};
  for (int k = 0; k < n; ++k) s.q[k] = angle(rng), s.dq[k] = rate(rng), s.ddq[k] = acc(rng);
  return s;
}

class RegressorOnEveryArm : public ::testing::TestWithParam<const char*> {};

TEST_P(RegressorOnEveryArm, TimesTheParametersIsTheInverseDynamics) {
  const ProblemSpec spec = LoadProblemFile(Problem(GetParam()));
  const ChainArm& arm = *spec.Plant().chain();
  const RigidChain& c = arm.rigid();
  const int n = c.n;
  const Eigen::VectorXd pi = ParametersOf(c, arm.drives());
  ASSERT_EQ(pi.size(), ParamCount(n));
  std::mt19937_64 rng(7);
  Eigen::MatrixXd y(n, ParamCount(n));
  double worst = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const State s = RandomState(rng, n);
    Regressor(c, arm.drives().friction_velocity, s.q.data(), s.dq.data(), s.ddq.data(), y);
    const JVec want = Torque(c, arm.drives(), s.q, s.dq, s.ddq);
    const Eigen::VectorXd got = y * pi;
    worst = std::max(worst, (got - Eigen::VectorXd(want)).lpNorm<Eigen::Infinity>() / want.lpNorm<Eigen::Infinity>());
  }
  EXPECT_LT(worst, 1e-12) << GetParam();
}

TEST_P(RegressorOnEveryArm, IsLinearInEveryParameter) {
  // Random parameters (not physical: linearity holds for any), put into the
  // chain by WithParameters, and its inverse dynamics.
  const ProblemSpec spec = LoadProblemFile(Problem(GetParam()));
  const ChainArm& arm = *spec.Plant().chain();
  const int n = arm.joints();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.1, 2.0);
  Eigen::MatrixXd y(n, ParamCount(n));
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd pi(ParamCount(n));
    for (int i = 0; i < pi.size(); ++i) pi[i] = u(rng);
    JointDrives d = arm.drives();
    const RigidChain c = WithParameters(arm.rigid(), pi, &d);
    EXPECT_EQ(ParametersOf(c, d), pi);  // the round trip is exact
    const State s = RandomState(rng, n);
    Regressor(c, d.friction_velocity, s.q.data(), s.dq.data(), s.ddq.data(), y);
    const JVec want = Torque(c, d, s.q, s.dq, s.ddq);
    EXPECT_LT((y * pi - Eigen::VectorXd(want)).lpNorm<Eigen::Infinity>(), 1e-12 * want.lpNorm<Eigen::Infinity>());
  }
}

INSTANTIATE_TEST_SUITE_P(Shipped, RegressorOnEveryArm,
                         ::testing::Values("set2-urdf.toml", "planar3.toml", "puma560.toml", "puma560-drives.toml",
                                           "panda.toml"));

TEST(Regressor, NamesEveryParameter) {
  const std::vector<std::string> names = ParameterNames({"l1", "l2"}, {"j1", "j2"});
  ASSERT_EQ(names.size(), 26u);
  EXPECT_EQ(names[0], "l1.m");
  EXPECT_EQ(names[15], "l2.Ixy");
  EXPECT_EQ(names[20], "j1.J");
  EXPECT_EQ(names[23], "j2.b");
  EXPECT_EQ(names[25], "j2.fc");
}

}  // namespace
}  // namespace armtune::ident
