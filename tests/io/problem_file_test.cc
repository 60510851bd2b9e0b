#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "common/error.h"
#include "io/angle_expr.h"
#include "io/problem_file.h"

namespace armtune {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(AngleExpr, ParsesThePaperStyleForms) {
  std::string err;
  EXPECT_DOUBLE_EQ(*ParseAngleExpr("pi/2", &err), kPi / 2);
  EXPECT_DOUBLE_EQ(*ParseAngleExpr("-pi", &err), -kPi);
  EXPECT_DOUBLE_EQ(*ParseAngleExpr("3*pi/4", &err), 3 * kPi / 4);
  EXPECT_DOUBLE_EQ(*ParseAngleExpr(" (1 + 1/3) * pi ", &err), (1 + 1.0 / 3) * kPi);
  EXPECT_DOUBLE_EQ(*ParseAngleExpr("0.25", &err), 0.25);
  EXPECT_DOUBLE_EQ(*ParseAngleExpr("-2.5e-1*pi", &err), -0.25 * kPi);
  for (const char* bad : {"", "pie", "pi/", "pi/0", "2**pi", "(pi", "pi)", "1e999", "degrees(90)"}) {
    EXPECT_FALSE(ParseAngleExpr(bad, &err).has_value()) << bad;
    EXPECT_FALSE(err.empty()) << bad;
  }
}

TEST(ProblemFile, LoadsTheShippedSetsWithTheirTableValues) {
  const ProblemSpec s2 = LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set2.toml");
  EXPECT_EQ(s2.stem, "set2");
  EXPECT_EQ(s2.robot.m, Vec2(5, 5));
  EXPECT_EQ(s2.robot.l, Vec2(0.34, 0.34));
  EXPECT_DOUBLE_EQ(s2.q0[0], kPi);
  EXPECT_DOUBLE_EQ(s2.qf[1], kPi);
  ASSERT_TRUE(s2.pid_smc);
  EXPECT_EQ(s2.pid_smc->pid.kd, Vec2(12, 22));
  EXPECT_EQ(s2.pid_smc->k_sal, Vec2(5, 5));
  EXPECT_FALSE(s2.pid_smc->per_joint);
  EXPECT_EQ(s2.sim.mode, SimMode::kContinuous);
  EXPECT_DOUBLE_EQ(s2.sim.rtol, 1e-8);
}

TEST(ProblemFile, DefaultsApplyOnlyToDocumentedKeys) {
  const ProblemSpec s = ParseProblem(R"(name = "minimal"
[robot]
m = [1, 2]
l = [0.5, 0.5]
[task]
q0 = [0, 0]
qf = ["pi/4", 1]
duration = 3
)", "minimal.toml");
  EXPECT_DOUBLE_EQ(s.robot.g, 9.81);
  EXPECT_EQ(s.robot.model, DynamicsModel::kLagrange);
  EXPECT_DOUBLE_EQ(s.sim.rtol, 1e-8);
  EXPECT_DOUBLE_EQ(s.sim.atol, 1e-10);
  EXPECT_DOUBLE_EQ(s.sim.metric_step_s, 1e-3);
  EXPECT_DOUBLE_EQ(s.sim.duration_s, 3.0);
  EXPECT_FALSE(s.pid.has_value());
  EXPECT_THROW(s.RequireGains(ControllerKind::kPid), InputError);
}

TEST(ProblemFile, ResolvedDumpReadsBackToTheSameSpec) {
  const ProblemSpec a = LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set1.toml");
  const ProblemSpec b = ParseProblem(DumpResolvedProblem(a), "resolved.toml");
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.q0, b.q0);
  EXPECT_EQ(a.qf, b.qf);
  EXPECT_EQ(a.robot.m, b.robot.m);
  EXPECT_EQ(a.pid_smc->sigma, b.pid_smc->sigma);
  EXPECT_EQ(a.sim.rtol, b.sim.rtol);
  EXPECT_EQ(DumpResolvedProblem(b).substr(DumpResolvedProblem(b).find('\n')),
            DumpResolvedProblem(a).substr(DumpResolvedProblem(a).find('\n')));
}

TEST(ProblemFile, PerJointSwitchingParameters) {
  const ProblemSpec s = ParseProblem(R"(name = "pj"
[robot]
m = [1, 1]
l = [1, 1]
[task]
q0 = [0, 0]
qf = [1, 1]
duration = 1
[gains.pid-smc]
kp = [1, 1]
kd = [1, 1]
ki = [0, 0]
k_sal = [2, 3]
sigma = 0.5
)", "pj.toml");
  EXPECT_EQ(s.pid_smc->k_sal, Vec2(2, 3));
  EXPECT_EQ(s.pid_smc->sigma, Vec2(0.5, 0.5));
  EXPECT_TRUE(s.pid_smc->per_joint);
}

}  // namespace
}  // namespace armtune
