// SPEC section 10: the paper's set-2 arm written as URDF
// (problems/arms/paper-set2.urdf) gives the built-in model's results, to
// 1e-9 relative on every metric, for both controllers, in continuous and
// sampled mode: the paper's step (`armtune simulate --set 2`), with the same
// integrator steps. The two runs share nothing below the controller law: the
// built-in arm is the closed-form TwoLinkArm, the URDF arm is Orocos KDL's
// recursive algorithms on the chain, so their dynamics agree to rounding
// (1e-16) only.
//
// Also a quintic tracking move. There PID-SMC chatters (SPEC section 9 runs,
// ~776k right-hand sides): near the sliding surface the adaptive integrator
// amplifies the rounding-level difference into other step sequences, and the
// metrics agree to ~1e-7 only (the torque's energy, the worst); that case is
// held to 1e-6, PID's quintic run to 1e-9.
#include <cmath>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "problem/problem_file.h"
#include "sim/run_case.h"

namespace armtune {
namespace {

std::string Problem(const std::string& name) { return std::string(ARMTUNE_SOURCE_DIR) + "/problems/" + name; }

void ExpectClose(double urdf, double builtin, const std::string& what, double rel = 1e-9) {
  const double tol = rel * std::max(std::abs(builtin), 1e-6);  // overshoot of a joint that never overshoots is 0
  EXPECT_NEAR(urdf, builtin, tol) << what;
}

void ExpectSameMetrics(const Metrics& u, const Metrics& b, const std::string& label, double rel) {
  ASSERT_EQ(u.joints, 2);
  ExpectClose(u.ise, b.ise, label + " ise", rel);
  ExpectClose(u.iae, b.iae, label + " iae", rel);
  ExpectClose(u.itae, b.itae, label + " itae", rel);
  ASSERT_EQ(u.settling_time.has_value(), b.settling_time.has_value()) << label;
  if (b.settling_time) ExpectClose(*u.settling_time, *b.settling_time, label + " settling_time", rel);
  ExpectClose(u.overshoot_pct, b.overshoot_pct, label + " overshoot", rel);
  ExpectClose(u.peak_torque, b.peak_torque, label + " peak_torque", rel);
  ExpectClose(u.chattering_tv, b.chattering_tv, label + " chattering_tv", rel);
  ExpectClose(u.control_energy, b.control_energy, label + " control_energy", rel);
  ExpectClose(u.max_error, b.max_error, label + " max_error", rel);
  ExpectClose(u.rms_error, b.rms_error, label + " rms_error", rel);
  for (int i = 0; i < 2; ++i) {
    const std::string j = fmt::format(" joint {}", i + 1);
    ExpectClose(u.ise_per_joint[i], b.ise_per_joint[i], label + " ise" + j, rel);
    ExpectClose(u.peak_torque_per_joint[i], b.peak_torque_per_joint[i], label + " peak_torque" + j, rel);
    ExpectClose(u.overshoot_pct_per_joint[i], b.overshoot_pct_per_joint[i], label + " overshoot" + j, rel);
    ASSERT_EQ(u.settling_time_per_joint[i].has_value(), b.settling_time_per_joint[i].has_value()) << label << j;
    if (b.settling_time_per_joint[i])
      ExpectClose(*u.settling_time_per_joint[i], *b.settling_time_per_joint[i], label + " settling_time" + j, rel);
  }
}

struct Variant {
  const char* name;
  SimMode mode;
  bool quintic;
};

class SetTwoUrdf : public ::testing::TestWithParam<Variant> {};

TEST_P(SetTwoUrdf, ReproducesTheBuiltInModel) {
  const Variant v = GetParam();
  const ProblemSpec urdf = LoadProblemFile(Problem("set2-urdf.toml"));
  const ProblemSpec builtin = LoadProblemFile(Problem("set2.toml"));
  ASSERT_TRUE(urdf.arm);
  ASSERT_FALSE(builtin.arm);
  for (ControllerKind kind : {ControllerKind::kPid, ControllerKind::kPidSmc}) {
    RunCase cu = urdf.Case(), cb = builtin.Case();
    for (RunCase* c : {&cu, &cb}) {
      c->sim.mode = v.mode;
      if (v.quintic) c->reference = Reference::Quintic(c->q0, c->qf(), 2.0);
    }
    const SimResult ru = SimulateCase(cu, urdf.PaperGains(kind));
    const SimResult rb = SimulateCase(cb, builtin.PaperGains(kind));
    ASSERT_TRUE(ru.status.ok()) << ru.status.reason;
    ASSERT_TRUE(rb.status.ok()) << rb.status.reason;
    const std::string label = fmt::format("{} {}", v.name, ToString(kind));
    const bool chatters = v.quintic && kind == ControllerKind::kPidSmc;
    ExpectSameMetrics(ru.metrics, rb.metrics, label, chatters ? 1e-6 : 1e-9);
    if (!chatters) EXPECT_EQ(ru.rhs_evals, rb.rhs_evals) << label << ": the integrator took other steps";
  }
}

INSTANTIATE_TEST_SUITE_P(Modes, SetTwoUrdf,
                         ::testing::Values(Variant{"continuous", SimMode::kContinuous, false},
                                           Variant{"sampled", SimMode::kSampled, false},
                                           Variant{"continuous_quintic", SimMode::kContinuous, true},
                                           Variant{"sampled_quintic", SimMode::kSampled, true}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace armtune
