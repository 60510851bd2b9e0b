// Closed-loop simulation: dense output vs tighter runs, sampled vs continuous,
// zero-order-hold semantics, divergence, and contract tests over every
// controller kind through the factory.
#include <cmath>

#include <gtest/gtest.h>

#include "control/factory.h"
#include "problem/problem_file.h"
#include "sim/simulator.h"
#include "sim/trajectory_recorder.h"

namespace armtune {
namespace {

ProblemSpec Load(int set) {
  return LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set" + std::to_string(set) + ".toml");
}

struct SimRun {
  SimResult result;
  TrajectoryRecorder traj;
};

SimRun Sim(const ProblemSpec& spec, ControllerKind kind, SimConfig cfg) {
  const TwoLinkArm plant(spec.robot);
  const auto ctrl = MakeController(plant, Reference::Step(spec.task.qf), {}, spec.Case().limits, spec.PaperGains(kind));
  SimRun r;
  r.result = Simulate(plant, *ctrl, spec.task.q0, cfg, &r.traj);
  return r;
}

TEST(Simulator, ContinuousDenseOutputAgreesWithAMuchTighterRun) {
  const ProblemSpec spec = Load(2);
  SimConfig loose = spec.sim, tight = spec.sim;
  loose.rtol = 1e-6;
  loose.atol = 1e-8;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  for (ControllerKind kind : AllControllerKinds()) {
    const SimRun a = Sim(spec, kind, loose), b = Sim(spec, kind, tight);
    ASSERT_TRUE(a.result.status.ok() && b.result.status.ok());
    ASSERT_EQ(a.traj.rows().size(), 10001u);
    ASSERT_EQ(b.traj.rows().size(), 10001u);
    double worst = 0;
    for (size_t k = 0; k < a.traj.rows().size(); ++k)
      for (int c = 1; c <= 6; ++c)  // x1 x2 q1 q2 dq1 dq2 at every grid point
        worst = std::max(worst, std::abs(a.traj.rows()[k][c] - b.traj.rows()[k][c]));
    EXPECT_LE(worst, 1e-5) << ToString(kind);
    EXPECT_GT(worst, 0.0);  // they are genuinely different runs
    EXPECT_GT(b.result.rhs_evals, 3 * a.result.rhs_evals);
  }
}

TEST(Simulator, SampledModeApproachesContinuousAsTheSamplePeriodShrinks) {
  const ProblemSpec spec = Load(2);
  SimConfig cont = spec.sim;
  const SimRun c = Sim(spec, ControllerKind::kPidSmc, cont);
  double prev_gap = 0;
  for (double ts : {4e-3, 1e-3, 2.5e-4}) {
    SimConfig s = spec.sim;
    s.mode = SimMode::kSampled;
    s.sample_time_s = ts;
    s.rtol = 1e-8;
    s.max_rhs_evals = 5'000'000;
    const SimRun r = Sim(spec, ControllerKind::kPidSmc, s);
    ASSERT_TRUE(r.result.status.ok());
    const double gap = std::abs(r.result.metrics.ise - c.result.metrics.ise) / c.result.metrics.ise;
    if (prev_gap > 0) {
      // ZOH is first order in Ts: a 4x smaller period gives a ~4x smaller gap.
      EXPECT_LT(gap, prev_gap / 2.5) << ts;
    }
    prev_gap = gap;
  }
  EXPECT_LT(prev_gap, 1e-3);
}

TEST(Simulator, SampledModeHoldsTorqueBetweenSamplesAndStepsTheIntegral) {
  const ProblemSpec spec = Load(1);
  SimConfig s = spec.sim;
  s.mode = SimMode::kSampled;
  s.sample_time_s = 0.05;  // 20 Hz, 50 grid points per sample
  s.duration_s = 2.0;
  const SimRun r = Sim(spec, ControllerKind::kPid, s);
  ASSERT_TRUE(r.result.status.ok());
  const auto& rows = r.traj.rows();
  ASSERT_EQ(rows.size(), 2001u);
  int changes = 0;
  for (size_t k = 1; k < rows.size(); ++k) {
    const bool sample_instant = k % 50 == 0;
    if (!sample_instant) {
      EXPECT_EQ(rows[k][7], rows[k - 1][7]) << k;  // tau1 held
      EXPECT_EQ(rows[k][1], rows[k - 1][1]) << k;  // x1 held
    } else {
      changes += rows[k][7] != rows[k - 1][7];
      // I_{k+1} = I_k + Ts e_k, with e_k the error at the previous sample.
      EXPECT_NEAR(rows[k][1], rows[k - 50][1] + 0.05 * rows[k - 50][9], 1e-12) << k;
    }
  }
  EXPECT_EQ(changes, 40);
}

TEST(Simulator, DivergenceIsAStatusNotACrash) {
  const ProblemSpec spec = Load(1);
  const TwoLinkArm plant(spec.robot);
  PidGains g;
  g.kp = Vec2(0, 0);
  g.kd = Vec2(0, 0);
  g.ki = Vec2(1e6, 1e6);  // an integrator-only loop with huge gain: unstable
  const auto ctrl = MakeController(plant, Reference::Step(spec.task.qf), {}, spec.Case().limits, g);
  SimConfig cfg = spec.sim;
  const SimResult r = Simulate(plant, *ctrl, spec.task.q0, cfg);
  EXPECT_FALSE(r.status.ok());
  EXPECT_LT(r.status.t, cfg.duration_s);
  EXPECT_FALSE(r.status.reason.empty());
}

TEST(Simulator, StiffCandidatesStopAtTheRhsBudget) {
  const ProblemSpec spec = Load(2);
  SimConfig cfg = spec.sim;
  cfg.max_rhs_evals = 500;
  const SimRun r = Sim(spec, ControllerKind::kPidSmc, cfg);
  EXPECT_EQ(r.result.status.code, SimStatusCode::kBudgetExceeded);
  EXPECT_LE(r.result.rhs_evals, 500);
}

TEST(ControllerContract, EveryKindGivesZeroCommandAtRestOnTargetAndFiniteTorque) {
  const ProblemSpec spec = Load(2);
  const TwoLinkArm arm(spec.robot);
  for (ControllerKind kind : AllControllerKinds()) {
    const auto ctrl = MakeController(arm, Reference::Step(spec.task.qf), {}, spec.Case().limits, spec.PaperGains(kind));
    EXPECT_EQ(ctrl->kind(), kind);
    EXPECT_EQ(ctrl->Command(Vec2(Vec2::Zero()), Vec2(Vec2::Zero()), Vec2(Vec2::Zero())), Vec2::Zero());
    Vec2 e;
    const Vec2 tau = ctrl->Torque(0.0, Vec2(0.3, -2.0), Vec2(4.0, -1.0), Vec2(0.1, 0.2), &e);
    EXPECT_TRUE(tau.allFinite());
    EXPECT_EQ(e, spec.task.qf - Vec2(0.3, -2.0));
    // Batch and scalar paths agree.
    PointBatch b;
    b.n = 3;
    for (int k = 0; k < 3; ++k) {
      b.q[0][k] = 0.3 + k;
      b.q[1][k] = -2.0 + 0.5 * k;
      b.dq[0][k] = 4.0;
      b.dq[1][k] = -1.0;
      b.x[0][k] = 0.1;
      b.x[1][k] = 0.2 * k;
    }
    TwoLinkNominal nominal{arm};
    ctrl->TorqueBatch(b, nominal);
    for (int k = 0; k < 3; ++k) {
      const Vec2 t = ctrl->Torque(0.0, Vec2(b.q[0][k], b.q[1][k]), Vec2(4.0, -1.0), Vec2(0.1, 0.2 * k), &e);
      EXPECT_NEAR(b.tau[0][k], t[0], 1e-12 * (1 + std::abs(t[0])));
      EXPECT_NEAR(b.tau[1][k], t[1], 1e-12 * (1 + std::abs(t[1])));
    }
  }
}

TEST(ControllerContract, TorqueLimitsSaturate) {
  const ProblemSpec spec = Load(1);
  const TwoLinkArm arm(spec.robot);
  TorqueLimits lim;
  lim.max_abs = Vec2(20, 5);
  for (ControllerKind kind : AllControllerKinds()) {
    const auto ctrl = MakeController(arm, Reference::Step(spec.task.qf), {}, lim, spec.PaperGains(kind));
    Vec2 e;
    const Vec2 tau = ctrl->Torque(0.0, spec.task.q0, Vec2::Zero(), Vec2::Zero(), &e);
    EXPECT_DOUBLE_EQ(std::abs(tau[0]), 20.0);
    EXPECT_LE(std::abs(tau[1]), 5.0);
    SimConfig cfg = spec.sim;
    const SimRun r = Sim(spec, kind, cfg);  // unlimited, for contrast
    EXPECT_GT(r.result.metrics.peak_torque, 20.0);
  }
}

}  // namespace
}  // namespace armtune
