// Real drives (SPEC section 11): armature, friction, torque limits,
// anti-windup and the joint-space law, each against something independent
// of the code under test:
//   - a damped single joint under joint-law PD: a linear second-order ODE
//     with a closed-form solution;
//   - energy with friction and tau = 0: non-increasing, and what it loses is
//     the friction's work, integral of b dq^2 + fc dq tanh(dq / v_f) dt,
//     summed by Simpson's rule over the recorded grid;
//   - identities between the rules: a limit far above the peak leaves every
//     anti-windup rule at the unlimited run, bit for bit; back-calculation
//     with Tt -> infinity is no anti-windup; the joint law equals the paper
//     law when B^ = I; clamping holds x while a saturated joint's error
//     pushes outward.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "common/error.h"
#include "model/chain_arm.h"
#include "problem/problem_file.h"
#include "sim/run_case.h"

namespace armtune {
namespace {

struct Recorder : GridObserver {
  int nj = 0;
  std::vector<double> t;
  std::vector<JVec> q, dq, x, e, tau;
  void OnBatch(const PointBatch& b) override {
    nj = b.nj;
    for (int k = 0; k < b.n; ++k) {
      JVec qk(nj), dqk(nj), xk(nj), ek(nj), tk(nj);
      for (int j = 0; j < nj; ++j)
        qk[j] = b.q[j][k], dqk[j] = b.dq[j][k], xk[j] = b.x[j][k], ek[j] = b.e[j][k], tk[j] = b.tau[j][k];
      t.push_back(b.t[k]);
      q.push_back(qk), dq.push_back(dqk), x.push_back(xk), e.push_back(ek), tau.push_back(tk);
    }
  }
};

// One joint about z (gravity along -z does no work on it): a 1 kg point at
// 0.5 m plus 0.1 kg m^2 about its centre, so 0.35 kg m^2 about the axis.
const char* kOneJointUrdf = R"(<robot name="one">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <dynamics damping="0.4"/></joint>
</robot>)";

ProblemSpec Parse(const std::string& text, const ProblemAttachments& files = {}) {
  return ParseProblem(text, std::string(ARMTUNE_SOURCE_DIR) + "/problems/test.toml", files);
}

// (0.35 + J) ddq + b dq = Kp (qf - q) - Kd dq with J = 0.15, b = 0.4 (the
// URDF's <dynamics damping>), Kp = 8, Kd = 1.6: ddq + 4 dq + 16 (q - qf) = 0,
// omega_n = 4 rad/s, zeta = 0.5, from rest at q0.
TEST(Drives, DampedSingleJointMatchesItsClosedForm) {
  const std::string text = R"(name = "one joint"
[robot]
urdf = "one.urdf"
base = "base"
tip = "l1"
armature = [0.15]
[task]
q0 = [0.0]
qf = [1.0]
duration = 4.0
[controller]
law = "joint"
[gains.pid]
kp = [8.0]
kd = [1.6]
ki = [0.0]
[simulation]
rtol = 1e-11
atol = 1e-13
)";
  ProblemAttachments files;
  files.robot_urdf = kOneJointUrdf;
  const ProblemSpec spec = Parse(text, files);
  EXPECT_DOUBLE_EQ(spec.Plant().drives().damping_at(0), 0.4);  // read from the URDF
  for (bool kdl : {false, true}) {
    RunCase c = spec.Case();
    if (kdl) c.plant = c.nominal = c.plant.WithKdlSolvers();  // KDL adds the armature as its joint inertia
    Recorder rec;
    const SimResult r = SimulateCase(c, *spec.gains.pid, &rec);
    ASSERT_TRUE(r.status.ok()) << r.status.reason;
    const double wn = 4, zeta = 0.5, wd = wn * std::sqrt(1 - zeta * zeta), s = zeta * wn;
    double worst = 0;
    for (size_t k = 0; k < rec.t.size(); ++k) {
      const double t = rec.t[k];
      const double err = -std::exp(-s * t) * (std::cos(wd * t) + s / wd * std::sin(wd * t));  // q - qf, q0 - qf = -1
      worst = std::max(worst, std::abs(rec.q[k][0] - 1.0 - err));
    }
    EXPECT_LT(worst, 1e-8) << (kdl ? "KDL path" : "fixed-size path");
    RecordProperty(kdl ? "worst_kdl" : "worst_rigid", fmt::format("{:.3g}", worst));
  }
}

// Energy of the drives' arm with every gain zero (tau = 0), released away
// from equilibrium: E(t) = KE (rotors included) + PE never rises, and
// E(0) - E(T) equals the friction's work.
void CheckDissipation(const ProblemSpec& spec) {
  RunCase c = spec.Case();
  c.sim.rtol = 1e-11;
  c.sim.atol = 1e-13;
  const int n = c.joints();
  PidGains zero{JVec::Zero(n), JVec::Zero(n), JVec::Zero(n)};
  Recorder rec;
  const SimResult r = SimulateCase(c, zero, &rec);
  ASSERT_TRUE(r.status.ok()) << r.status.reason;
  const JointDrives& d = c.plant.drives();
  ASSERT_TRUE(d.has_friction());
  std::optional<ChainDynamics> dyn;
  if (c.plant.chain()) dyn.emplace(*c.plant.chain());
  auto energy = [&](const JVec& q, const JVec& dq) {
    if (dyn) return dyn->KineticEnergy(q, dq) + dyn->PotentialEnergy(q);
    return c.plant.two_link()->TotalEnergy(Vec2(q), Vec2(dq));
  };
  auto power = [&](const JVec& dq) {
    double p = 0;
    for (int i = 0; i < n; ++i) p += dq[i] * d.FrictionTorque(i, dq[i]);
    return p;
  };
  const size_t m = rec.t.size();
  ASSERT_EQ(m % 2, 1u);  // Simpson's rule over an even number of intervals
  std::vector<double> e(m);
  for (size_t k = 0; k < m; ++k) e[k] = energy(rec.q[k], rec.dq[k]);
  const double e0 = e[0];
  for (size_t k = 1; k < m; ++k) ASSERT_LE(e[k], e[k - 1] + 1e-10 * std::abs(e0)) << "t = " << rec.t[k];
  const double h = rec.t[1] - rec.t[0];
  double work = power(rec.dq[0]) + power(rec.dq[m - 1]);
  for (size_t k = 1; k + 1 < m; ++k) work += (k % 2 ? 4 : 2) * power(rec.dq[k]);
  work *= h / 3;
  const double lost = e0 - e[m - 1];
  EXPECT_GT(lost, 0.1 * std::abs(e0));  // the friction did real work
  EXPECT_NEAR(lost, work, 1e-8 * std::abs(e0)) << "lost " << lost << " J, friction's work " << work << " J";
  ::testing::Test::RecordProperty("energy_balance_error", fmt::format("{:.3g}", std::abs(lost - work) / std::abs(e0)));
}

TEST(Drives, FrictionDissipatesExactlyItsWorkOnTheBuiltInArm) {
  CheckDissipation(Parse(R"(name = "falling"
[robot]
m = [1.0, 1.5]
l = [0.8, 0.6]
armature = [0.05, 0.02]
damping = [0.3, 0.2]
friction = [0.5, 0.4]
friction_velocity = 0.2
[task]
q0 = [0.5, -0.3]
qf = [0.5, -0.3]
duration = 3.0
[controller]
law = "joint"
[gains.pid]
kp = [1.0, 1.0]
kd = [1.0, 1.0]
ki = [1.0, 1.0]
)"));
}

TEST(Drives, FrictionDissipatesExactlyItsWorkOnAUrdfArm) {
  CheckDissipation(Parse(R"(name = "falling"
[robot]
urdf = "arms/planar-3link.urdf"
base = "base"
tip = "tool"
armature = [0.05, 0.02, 0.01]
damping = [0.3, 0.2, 0.1]
friction = [0.5, 0.4, 0.2]
friction_velocity = 0.2
[task]
q0 = [0.5, -0.3, 0.4]
qf = [0.5, -0.3, 0.4]
duration = 3.0
[gains.pid]
kp = [1.0, 1.0, 1.0]
kd = [1.0, 1.0, 1.0]
ki = [1.0, 1.0, 1.0]
)"));
}

void ExpectSameRun(const SimResult& a, const SimResult& b, const std::string& what) {
  ASSERT_TRUE(a.status.ok() && b.status.ok()) << what;
  EXPECT_EQ(a.rhs_evals, b.rhs_evals) << what;
  EXPECT_EQ(a.metrics.ise, b.metrics.ise) << what;
  EXPECT_EQ(a.metrics.iae, b.metrics.iae) << what;
  EXPECT_EQ(a.metrics.peak_torque, b.metrics.peak_torque) << what;
  EXPECT_EQ(a.metrics.chattering_tv, b.metrics.chattering_tv) << what;
  EXPECT_EQ(a.metrics.control_energy, b.metrics.control_energy) << what;
  EXPECT_EQ(MetricNumber(a.metrics.settling_time), MetricNumber(b.metrics.settling_time)) << what;
}

ProblemSpec Set2() { return LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set2.toml"); }

TEST(Drives, AFarLimitLeavesEveryAntiWindupRuleAtTheUnlimitedRun) {
  const ProblemSpec set2 = Set2();
  const ProblemSpec planar3 = LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/planar3.toml");
  for (const ProblemSpec* spec : {&set2, &planar3})
    for (ControlLaw law : {ControlLaw::kPaper, ControlLaw::kJoint})
      for (SimMode mode : {SimMode::kContinuous, SimMode::kSampled})
        for (ControllerKind kind : {ControllerKind::kPid, ControllerKind::kPidSmc}) {
          // The three-link arm's reference gains are accelerations: as
          // torques (the joint law) they cannot hold it up against gravity.
          if (spec == &planar3 && law == ControlLaw::kJoint) continue;
          RunCase free = spec->Case();
          free.sim.mode = mode;
          free.control.law = law;
          const SimResult unlimited = SimulateCase(free, spec->PaperGains(kind));
          for (AntiWindup aw : {AntiWindup::kNone, AntiWindup::kClamp, AntiWindup::kBackCalculation}) {
            RunCase c = free;
            c.limits.max_abs = JVec::Constant(c.joints(), 1e12);
            c.control.antiwindup = aw;
            if (aw == AntiWindup::kBackCalculation) c.control.tracking_time_constant_s = 0.05;
            ExpectSameRun(SimulateCase(c, spec->PaperGains(kind)), unlimited,
                          fmt::format("{} {} {} {} {}", spec->stem, ToString(law), ToString(mode), ToString(kind),
                                      ToString(aw)));
          }
        }
}

// Set 2 under a tight limit: the drives saturate early in the move.
RunCase Saturating(ControlLaw law, AntiWindup aw) {
  RunCase c = Set2().Case();
  c.sim.mode = SimMode::kSampled;
  c.control.law = law;
  c.limits.max_abs = JVec::Constant(2, 40.0);
  c.control.antiwindup = aw;
  return c;
}

TEST(Drives, ClampHoldsTheIntegralWhileASaturatedErrorPushesOutward) {
  const ProblemSpec spec = Set2();
  for (ControlLaw law : {ControlLaw::kPaper, ControlLaw::kJoint}) {
    int held = 0, moved_without = 0;
    Recorder clamp, none;
    ASSERT_TRUE(SimulateCase(Saturating(law, AntiWindup::kClamp), *spec.gains.pid, &clamp).status.ok());
    ASSERT_TRUE(SimulateCase(Saturating(law, AntiWindup::kNone), *spec.gains.pid, &none).status.ok());
    for (size_t k = 0; k + 1 < clamp.t.size(); ++k)
      for (int i = 0; i < 2; ++i) {
        // Grid step = sample time: point k is sample k. Saturated: tau_applied
        // is at the limit, so tau_cmd has its sign.
        if (std::abs(clamp.tau[k][i]) == 40.0 && clamp.e[k][i] * clamp.tau[k][i] > 0) {
          ++held;
          EXPECT_EQ(clamp.x[k + 1][i], clamp.x[k][i]) << "t = " << clamp.t[k] << ", joint " << i + 1;
        }
        if (std::abs(none.tau[k][i]) == 40.0 && none.e[k][i] * none.tau[k][i] > 0)
          moved_without += none.x[k + 1][i] != none.x[k][i];
      }
    EXPECT_GT(held, 10) << ToString(law);
    EXPECT_GT(moved_without, 10) << ToString(law);
  }
}

TEST(Drives, BackCalculationWithAnInfiniteTimeConstantIsNoAntiWindup) {
  const ProblemSpec spec = Set2();
  for (ControlLaw law : {ControlLaw::kPaper, ControlLaw::kJoint})
    for (SimMode mode : {SimMode::kContinuous, SimMode::kSampled}) {
      RunCase bc = Saturating(law, AntiWindup::kBackCalculation), none = Saturating(law, AntiWindup::kNone);
      bc.sim.mode = none.sim.mode = mode;
      bc.control.tracking_time_constant_s = 1e300;
      ExpectSameRun(SimulateCase(bc, *spec.gains.pid), SimulateCase(none, *spec.gains.pid),
                    fmt::format("{} {}", ToString(law), ToString(mode)));
      // A finite one changes the run (it is not a no-op).
      bc.control.tracking_time_constant_s = 0.05;
      EXPECT_NE(SimulateCase(bc, *spec.gains.pid).metrics.ise, SimulateCase(none, *spec.gains.pid).metrics.ise);
    }
}

// A nominal model whose B^ rounds to the identity in double: point masses of
// 1e-300 kg and an armature of 1 kg m^2 on each joint.
TEST(Drives, TheJointLawWithAnIdentityModelIsThePaperLaw) {
  const ProblemSpec spec = Parse(R"(name = "identity model"
[robot]
m = [5.0, 5.0]
l = [0.34, 0.34]
[nominal]
m = [1e-300, 1e-300]
l = [0.34, 0.34]
armature = [1.0, 1.0]
[task]
q0 = ["pi", "pi/2"]
qf = ["pi/2", "pi"]
duration = 10.0
[actuators]
torque_limit = [60.0, 60.0]
[gains.pid]
kp = [30, 32]
kd = [12, 22]
ki = [20, 30]
[gains.pid-smc]
kp = [30, 32]
kd = [12, 22]
ki = [20, 30]
k_sal = 5.0
sigma = 0.3
)");
  for (SimMode mode : {SimMode::kContinuous, SimMode::kSampled})
    for (ControllerKind kind : {ControllerKind::kPid, ControllerKind::kPidSmc}) {
      RunCase paper = spec.Case(), joint = spec.Case();
      paper.sim.mode = joint.sim.mode = mode;
      joint.control.law = ControlLaw::kJoint;
      ExpectSameRun(SimulateCase(joint, spec.PaperGains(kind)), SimulateCase(paper, spec.PaperGains(kind)),
                    fmt::format("{} {}", ToString(mode), ToString(kind)));
    }
}

TEST(Drives, ArmatureAndFrictionDefaultToNothing) {
  const ProblemSpec spec = Set2();
  EXPECT_FALSE(spec.Plant().drives().has_armature());
  EXPECT_FALSE(spec.Plant().drives().has_friction());
  // The plants a draw makes are those it made before: no friction to scale.
  const Arm a = spec.Plant().Perturbed(spec.uncertainty, 7, PlantStream::kValidation, 3);
  EXPECT_FALSE(a.drives().has_friction());
}

TEST(Drives, FrictionToleranceScalesEachJointsFrictionWithinItsBounds) {
  const ProblemSpec spec = Parse(R"(name = "friction draws"
[robot]
m = [5.0, 5.0]
l = [0.34, 0.34]
damping = [2.0, 1.0]
friction = [3.0, 0.5]
[task]
q0 = [0.0, 0.0]
qf = [0.1, 0.1]
duration = 1.0
[uncertainty]
friction_tolerance = 0.25
)");
  const UncertaintySpec& u = spec.uncertainty;
  bool moved = false;
  for (long k = 0; k < 50; ++k) {
    const JointDrives d = spec.Plant().Perturbed(u, 1, PlantStream::kTraining, k).drives();
    for (int i = 0; i < 2; ++i) {
      const double sb = d.damping[i] / spec.Plant().drives().damping[i], sf = d.friction[i] / spec.Plant().drives().friction[i];
      EXPECT_GE(sb, 0.75);
      EXPECT_LE(sb, 1.25);
      EXPECT_GE(sf, 0.75);
      EXPECT_LE(sf, 1.25);
      moved = moved || std::abs(sb - 1) > 0.1;
    }
  }
  EXPECT_TRUE(moved);
  // The masses and lengths are drawn exactly as without friction.
  const ProblemSpec plain = Set2();
  const ArmParams a = spec.Plant().Perturbed(u, 1, PlantStream::kTraining, 4).two_link()->params();
  const ArmParams b = plain.Plant().Perturbed(u, 1, PlantStream::kTraining, 4).two_link()->params();
  EXPECT_EQ(a.m, b.m);
  EXPECT_EQ(a.l, b.l);
}

void ExpectInputError(const std::string& text, const std::string& needle, const ProblemAttachments& files = {}) {
  try {
    Parse(text, files);
    ADD_FAILURE() << "no error; expected one naming " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

const char* kBase = R"(name = "bad"
[robot]
m = [5.0, 5.0]
l = [0.34, 0.34]
{}
[task]
q0 = [0.0, 0.0]
qf = [0.1, 0.1]
duration = 1.0
[controller]
{}
[actuators]
{}
)";

std::string Bad(const std::string& robot, const std::string& controller = "", const std::string& actuators = "") {
  return fmt::format(fmt::runtime(kBase), robot, controller, actuators);
}

TEST(Drives, BadDriveKeysNameTheKey) {
  ExpectInputError(Bad("friction = [-1.0, 0.0]"), "friction[1] = -1 must be finite and >= 0");
  ExpectInputError(Bad("damping = [0.0, -2.0]"), "damping[2] = -2");
  ExpectInputError(Bad("armature = [-0.1, 0.0]"), "armature[1]");
  ExpectInputError(Bad("armature = [0.1, 0.2, 0.3]"), "armature has 3 entries; the arm has N = 2");
  ExpectInputError(Bad("friction_velocity = 0.0"), "friction_velocity = 0");
  ExpectInputError(Bad("", "", "torque_limit = [-5.0, 5.0]"), "torque_limit");
  ExpectInputError(Bad("", "antiwindup = \"back_calculation\""), "tracking_time_constant is required");
  ExpectInputError(Bad("", "antiwindup = \"back_calculation\"\ntracking_time_constant = 0.0"),
                   "tracking_time_constant = 0 must be");
  ExpectInputError(Bad("", "antiwindup = \"windup\""), "antiwindup");
  ExpectInputError(Bad("", "integral_limit = [1.0]"), "integral_limit has 1 entry; the arm has N = 2");
  ExpectInputError(Bad("", "integral_limit = [1.0, -1.0]"), "integral_limit[2] = -1");
  ExpectInputError(Bad("", "law = \"computed\""), "law");
  std::string urdf = kOneJointUrdf;
  urdf.replace(urdf.find("damping=\"0.4\""), 13, "damping=\"-0.4\"");
  ProblemAttachments files;
  files.robot_urdf = urdf;
  ExpectInputError(R"(name = "bad urdf"
[robot]
urdf = "one.urdf"
base = "base"
tip = "l1"
[task]
q0 = [0.0]
qf = [1.0]
duration = 1.0
)", "joint 'j1': <dynamics damping=\"-0.4\"> must be finite and >= 0", files);
  ExpectInputError(R"(name = "bad length"
[robot]
urdf = "one.urdf"
base = "base"
tip = "l1"
friction = [1.0, 2.0]
[task]
q0 = [0.0]
qf = [1.0]
duration = 1.0
)", "[robot] friction has 2 entries; the arm has N = 1 joint, so it needs 1", ProblemAttachments{std::nullopt, kOneJointUrdf, std::nullopt});
}

}  // namespace
}  // namespace armtune
