// The paper's four experiments (sets 1 and 2 x PID and PID-SMC; lagrange
// model, continuous mode, tight tolerances) against two independent
// references:
//  (a) Boost.Odeint's dense-output runge_kutta_dopri5 at rtol 1e-12 with
//      scalar per-point evaluation (tests/support): a second integrator with
//      its own step control and interpolant;
//  (b) the reference table of SPEC section 5 (an ode45 implementation at
//      rtol 1e-10 / atol 1e-12, produced outside this project).
#include <cmath>

#include <gtest/gtest.h>

#include "control/factory.h"
#include "problem/problem_file.h"
#include "sim/simulator.h"
#include "support/boost_reference.h"

namespace armtune {
namespace {

struct Expected {
  int set;
  ControllerKind kind;
  double ise, iae, ts1, ts2, os1, os2, peak, tv, energy;
};

// SPEC section 5, copied from the specification (not produced by armtune).
const Expected kSpecTable[] = {
    {1, ControllerKind::kPid, 9.2832663, 7.6570634, 4.991, 6.873, 34.4626, 24.0717, 94.247780, 278.80245, 5944.3604},
    {1, ControllerKind::kPidSmc, 7.0470794, 5.8037413, 4.474, 5.718, 23.3525, 20.1571, 126.014497, 341.29576, 6580.5615},
    {2, ControllerKind::kPid, 2.6317165, 3.5051703, 4.317, 6.366, 0.0000, 21.0737, 52.659376, 129.41847, 5375.5878},
    {2, ControllerKind::kPidSmc, 1.9206562, 2.5896564, 3.347, 5.608, 0.0265, 20.6206, 70.841056, 152.93869, 5554.7285},
};

void PrintTo(const Expected& x, std::ostream* os) {
  *os << "set " << x.set << " " << ToString(x.kind);
}

class PaperExperiment : public ::testing::TestWithParam<Expected> {
 protected:
  void SetUp() override {
    const Expected& x = GetParam();
    spec_ = LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set" + std::to_string(x.set) + ".toml");
    plant_ = std::make_unique<TwoLinkArm>(spec_.robot);
    ctrl_ = MakeController(*plant_, Reference::Step(spec_.task.qf), {}, spec_.Case().limits, spec_.PaperGains(x.kind));
  }
  Metrics Armtune(double rtol, double atol) {
    SimConfig cfg = spec_.sim;
    cfg.rtol = rtol;
    cfg.atol = atol;
    const SimResult r = Simulate(*plant_, *ctrl_, spec_.task.q0, cfg);
    EXPECT_TRUE(r.status.ok());
    return r.metrics;
  }
  ProblemSpec spec_;
  std::unique_ptr<TwoLinkArm> plant_;
  std::unique_ptr<Controller> ctrl_;
};

double Rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

TEST_P(PaperExperiment, AgreesWithBoostDopri5ToOnePartPerMillion) {
  const Metrics m = Armtune(1e-10, 1e-12);
  const auto ref = testing::SimulateWithBoost(*plant_, *ctrl_, spec_.task.q0, spec_.task.duration_s,
                                              spec_.sim.metric_step_s, 1e-12, 1e-14);
  EXPECT_LE(Rel(m.ise, ref.metrics.ise), 1e-6);
  EXPECT_LE(Rel(m.iae, ref.metrics.iae), 1e-6);
  EXPECT_LE(Rel(m.peak_torque, ref.metrics.peak_torque), 1e-6);
  EXPECT_LE(Rel(m.chattering_tv, ref.metrics.chattering_tv), 1e-6);
  EXPECT_LE(Rel(m.control_energy, ref.metrics.control_energy), 1e-6);
  EXPECT_EQ(m.settling_time_per_joint[0], ref.metrics.settling_time_per_joint[0]);
  EXPECT_EQ(m.settling_time_per_joint[1], ref.metrics.settling_time_per_joint[1]);
}

TEST_P(PaperExperiment, ReproducesTheSpecReferenceTable) {
  const Expected& x = GetParam();
  const Metrics m = Armtune(1e-10, 1e-12);
  // The table prints 8 significant digits: 1e-6 relative covers its rounding.
  EXPECT_LE(Rel(m.ise, x.ise), 1e-6);
  EXPECT_LE(Rel(m.iae, x.iae), 1e-6);
  EXPECT_LE(Rel(m.peak_torque, x.peak), 1e-6);
  EXPECT_LE(Rel(m.chattering_tv, x.tv), 1e-6);
  EXPECT_LE(Rel(m.control_energy, x.energy), 1e-6);
  // Settling times to the grid step; overshoot to the table's 4 decimals.
  EXPECT_NEAR(*m.settling_time_per_joint[0], x.ts1, 1e-3 + 1e-9);
  EXPECT_NEAR(*m.settling_time_per_joint[1], x.ts2, 1e-3 + 1e-9);
  EXPECT_NEAR(m.overshoot_pct_per_joint[0], x.os1, 5e-5 + 1e-9);
  EXPECT_NEAR(m.overshoot_pct_per_joint[1], x.os2, 5e-5 + 1e-9);
}

TEST_P(PaperExperiment, ProblemFileTolerancesAreAlreadyConverged) {
  // The shipped rtol 1e-8 is what users run: it must match the tight run too.
  const Metrics shipped = Armtune(1e-8, 1e-10), tight = Armtune(1e-11, 1e-13);
  EXPECT_LE(Rel(shipped.ise, tight.ise), 1e-6);
  EXPECT_LE(Rel(shipped.peak_torque, tight.peak_torque), 1e-6);
  EXPECT_LE(Rel(shipped.chattering_tv, tight.chattering_tv), 1e-6);
}

std::string Name(const ::testing::TestParamInfo<Expected>& info) {
  return "Set" + std::to_string(info.param.set) + (info.param.kind == ControllerKind::kPid ? "Pid" : "PidSmc");
}
INSTANTIATE_TEST_SUITE_P(Table1, PaperExperiment, ::testing::ValuesIn(kSpecTable), Name);

}  // namespace
}  // namespace armtune
