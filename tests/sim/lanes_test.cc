// Plants in SIMD lanes (common/lanes.h, sim/lane_plant.h, SimulateEach)
// against the scalar path they must equal bit for bit: the lane math on
// random arguments, then whole closed-loop runs of many drawn arms, every
// field of every result compared with ==, not with a tolerance.
#include <bit>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "common/fast_math.h"
#include "common/lanes.h"
#include "common/wire.h"
#include "control/factory.h"
#include "problem/problem_file.h"
#include "sim/run_case.h"
#include "model/chain_arm.h"
#include "model/drives.h"
#include "model/rigid_chain.h"
#include "sim/simulator.h"
#include "tune/objective.h"

namespace armtune {
namespace {

bool SameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

TEST(Lanes, PowAndSinCosOnLanesEqualTheScalarFunctionsBitForBit) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> expo(-300, 300), angle(-1000, 1000), sig(0.01, 1.0);
  int checked = 0;
  for (int k = 0; k < 20000; ++k) {
    Lane4 x, a, q;
    for (int l = 0; l < kLanes; ++l) {
      // magnitudes over 600 decades, zeros, subnormals and the smallest normal
      x[l] = (k % 97 == 0 && l == 1) ? 0.0 : (k % 89 == 0 && l == 2) ? 1e-310 : std::pow(10.0, expo(rng));
      if (k % 83 == 0 && l == 3) x[l] = 2.2250738585072014e-308;
      a[l] = sig(rng);
      q[l] = angle(rng);
    }
    const Lane4 p = FastPowNonNeg(x, a);
    Lane4 s, c;
    FastSinCos(q, &s, &c);
    for (int l = 0; l < kLanes; ++l) {
      double ss, cc;
      FastSinCos(q[l], &ss, &cc);
      ASSERT_TRUE(SameBits(p[l], FastPowNonNeg(x[l], a[l]))) << x[l] << "^" << a[l];
      ASSERT_TRUE(SameBits(s[l], ss)) << q[l];
      ASSERT_TRUE(SameBits(c[l], cc)) << q[l];
      ++checked;
    }
  }
  EXPECT_EQ(checked, 80000);
}

TEST(Lanes, TanhOnLanesEqualsTheScalarFunctionBitForBit) {
  // Both sides of expm1's switch (|2x| = ln2 / 2) and of tanh's 19.1, zeros,
  // infinities and NaN, and the drives' friction law built on it.
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> expo(-12, 3), unit(-1, 1);
  const double special[] = {0.0, -0.0, INFINITY, -INFINITY, std::nan(""), 19.1, -19.1, 0.17328679513998632,
                            -0.17328679513998632, 1e-310};
  int checked = 0;
  for (int k = 0; k < 20000; ++k) {
    Lane4 x, b, fc, vf;
    for (int l = 0; l < kLanes; ++l) {
      x[l] = std::copysign(std::pow(10.0, expo(rng)), unit(rng));
      if (k % 50 == 0) x[l] = special[(k / 50 + l) % 10];
      b[l] = 5 + unit(rng), fc[l] = 20 + unit(rng), vf[l] = 0.01 * (1.5 + unit(rng));
    }
    const Lane4 t = FastTanh(x), f = DriveFriction(b, fc, vf, x);
    for (int l = 0; l < kLanes; ++l) {
      ASSERT_TRUE(SameBits(t[l], FastTanh(x[l]))) << x[l];
      ASSERT_TRUE(SameBits(f[l], DriveFriction(b[l], fc[l], vf[l], x[l]))) << x[l];
      ++checked;
    }
  }
  EXPECT_EQ(checked, 80000);
}

TEST(Lanes, MaxMinCopySignAndAbsFollowTheScalarRulesForZerosAndNaN) {
  using O = LaneOps<Lane4>;
  using S = LaneOps<double>;
  const double nan = std::nan(""), v[] = {0.0, -0.0, 1.5, -2.0, nan, INFINITY, -INFINITY};
  for (double a : v)
    for (double b : v) {
      const Lane4 la = O::Splat(a), lb = O::Splat(b);
      EXPECT_TRUE(SameBits(O::Max(la, lb)[0], std::max(a, b))) << a << " " << b;
      EXPECT_TRUE(SameBits(O::Min(la, lb)[0], std::min(a, b))) << a << " " << b;
      EXPECT_TRUE(SameBits(S::Max(a, b), std::max(a, b))) << a << " " << b;
      EXPECT_TRUE(SameBits(O::CopySign(la, lb)[0], std::copysign(a, b))) << a << " " << b;
      EXPECT_TRUE(SameBits(O::Abs(la)[0], std::abs(a))) << a;
    }
}

ProblemSpec Set2() { return LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set2.toml"); }

// Every field (status, counts, all metrics) in the MPI wire format: equal
// bytes are equal bits.
std::string Bytes(SimResult r) {
  wire::Writer w;
  Wire(w, r);
  return w.bytes();
}

void ExpectSameResult(const SimResult& lane, const SimResult& scalar, const std::string& what) {
  EXPECT_EQ(lane.status.reason, scalar.status.reason) << what;
  EXPECT_EQ(lane.rhs_evals, scalar.rhs_evals) << what;
  EXPECT_EQ(lane.metrics.ise, scalar.metrics.ise) << what;
  EXPECT_TRUE(Bytes(lane) == Bytes(scalar)) << what;
}

// `count` arms drawn around set 2's, every one simulated alone and all of
// them through SimulateEach (groups of four and a remainder).
void CheckDrawn(const ProblemSpec& spec, const ControllerGains& gains, const TorqueLimits& limits, SimConfig cfg,
                const Arm& nominal, int count, UncertaintySpec u, const std::string& what) {
  const auto ctrl = MakeController(nominal, Reference::Step(spec.task.qf), {}, limits, gains);
  std::vector<Arm> arms;
  for (int k = 0; k < count; ++k) arms.push_back(nominal.Perturbed(u, 11, PlantStream::kTraining, k));
  std::vector<const Arm*> ptrs;
  for (const Arm& a : arms) ptrs.push_back(&a);
  const std::vector<SimResult> each = SimulateEach(ptrs, *ctrl, spec.task.q0, cfg);
  ASSERT_EQ(each.size(), arms.size());
  for (int k = 0; k < count; ++k)
    ExpectSameResult(each[k], Simulate(arms[k], *ctrl, spec.task.q0, cfg), what + ", arm " + std::to_string(k));
}

TEST(Lanes, SimulateEachEqualsSimulateOnEveryDrawnArmBitForBit) {
  const ProblemSpec spec = Set2();
  const Arm nominal(spec.robot);
  UncertaintySpec u;  // SPEC section 8's defaults: masses and lengths +-20 %, a payload
  for (ControllerKind kind : AllControllerKinds()) {
    const std::string name(ToString(kind));
    // 9 arms: two groups of four and one alone.
    CheckDrawn(spec, spec.PaperGains(kind), spec.Case().limits, spec.sim, nominal, 9, u, name);
    // Torque limits that bind, so saturation runs in the lanes.
    TorqueLimits tight;
    tight.max_abs = JVec::Constant(2, 20.0);
    CheckDrawn(spec, spec.PaperGains(kind), tight, spec.sim, nominal, 6, u, name + " saturated");
    // The misprinted Coriolis term of eq. 16.
    CheckDrawn(spec, spec.PaperGains(kind), spec.Case().limits, spec.sim,
               nominal.WithDynamicsModel(DynamicsModel::kPaperPrinted, "test"), 5, u, name + " paper-printed");
  }
}

TEST(Lanes, RunsThatStopEarlyEndTheirLaneAloneAndEqualTheScalarRun) {
  const ProblemSpec spec = Set2();
  const Arm nominal(spec.robot);
  UncertaintySpec u;
  u.mass_tolerance = 0.9;  // some draws make the loop much stiffer than others
  u.length_tolerance = 0.9;
  SimConfig cfg = spec.sim;
  cfg.max_rhs_evals = 3000;  // some lanes run out of budget mid-run, others finish
  PidSmcGains g = std::get<PidSmcGains>(spec.PaperGains(ControllerKind::kPidSmc));
  CheckDrawn(spec, g, spec.Case().limits, cfg, nominal, 12, u, "budget");
  // Gains that make some arms diverge.
  g.pid.kd *= 0.0;
  g.pid.ki *= 40.0;
  CheckDrawn(spec, g, spec.Case().limits, spec.sim, nominal, 8, u, "diverging");
}

TEST(Lanes, RunsTheLanesCannotTakeGoThroughSimulate) {
  // Sampled mode and a tracking reference take the scalar path; the result is
  // the same either way, so what this checks is that nothing is lost or reordered.
  const ProblemSpec spec = Set2();
  const Arm nominal(spec.robot);
  SimConfig sampled = spec.sim;
  sampled.mode = SimMode::kSampled;
  CheckDrawn(spec, spec.PaperGains(ControllerKind::kPidSmc), spec.Case().limits, sampled, nominal, 5, UncertaintySpec{},
             "sampled");
}

// Chain arms in sampled mode: every drawn arm through SimulateEach (lanes of
// rigid::ForwardDynamicsLanes) against Simulate alone, byte for byte.
ProblemSpec Problem(const std::string& name) {
  return LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/" + name + ".toml");
}
// Returns how many runs completed.
int CheckChainDrawn(const ProblemSpec& spec, const ControllerGains& gains, const SimConfig& cfg, int count,
                    const std::string& what) {
  const RunCase base = spec.Case();
  const auto ctrl = MakeController(base.nominal, base.reference, base.control, base.limits, gains);
  std::vector<Arm> arms;
  for (int k = 0; k < count; ++k) arms.push_back(base.plant.Perturbed(spec.uncertainty, 3, PlantStream::kTraining, k));
  std::vector<const Arm*> ptrs;
  for (const Arm& a : arms) ptrs.push_back(&a);
  const std::vector<SimResult> each = SimulateEach(ptrs, *ctrl, base.q0, cfg);
  EXPECT_EQ(each.size(), arms.size());
  int completed = 0;
  for (int k = 0; k < count && k < static_cast<int>(each.size()); ++k) {
    const SimResult alone = Simulate(arms[k], *ctrl, base.q0, cfg);
    ExpectSameResult(each[k], alone, what + ", arm " + std::to_string(k));
    completed += alone.status.ok();
  }
  return completed;
}

TEST(Lanes, SampledChainArmsInLanesEqualTheirSingleRunsBitForBit) {
  // The PUMA with its drives (friction, armature, torque limits that bind,
  // back-calculation anti-windup), both controllers, a shortened move.
  const ProblemSpec puma = Problem("puma560-drives");
  SimConfig cfg = puma.sim;
  cfg.duration_s = 1.5;
  for (ControllerKind kind : AllControllerKinds())
    EXPECT_EQ(CheckChainDrawn(puma, puma.PaperGains(kind), cfg, 6, "puma " + std::string(ToString(kind))), 6);
  // Measurement noise, and a budget that stops some lanes mid-sample.
  SimConfig noisy = cfg;
  noisy.noise_q_std = 1e-4;
  noisy.noise_dq_std = 1e-3;
  EXPECT_EQ(CheckChainDrawn(puma, puma.PaperGains(ControllerKind::kPid), noisy, 5, "puma noisy"), 5);
  SimConfig budget = cfg;
  budget.max_rhs_evals = 17200;
  const int within = CheckChainDrawn(puma, puma.PaperGains(ControllerKind::kPid), budget, 5, "puma budget");
  EXPECT_GT(within, 0) << "the budget should let some arms finish";
  EXPECT_LT(within, 5) << "the budget should stop some arms";
  // Gains that make the sampled loop unstable (kd Ts / J well past 2) on
  // drives without torque limits: the arms diverge, at different samples.
  const ProblemSpec unlimited = Problem("puma560-unlimited");
  PidGains wild = std::get<PidGains>(unlimited.PaperGains(ControllerKind::kPid));
  wild.kd *= 300.0;
  EXPECT_EQ(CheckChainDrawn(unlimited, wild, cfg, 5, "puma diverging"), 0)
      << "these gains should make the arms diverge";
  // Three and seven joints, a sampled controller on arms without drives.
  for (const char* name : {"planar3", "panda"}) {
    const ProblemSpec spec = Problem(name);
    SimConfig s = spec.sim;
    s.mode = SimMode::kSampled;
    s.sample_time_s = 0.002;
    s.duration_s = 1.0;
    EXPECT_EQ(CheckChainDrawn(spec, spec.PaperGains(ControllerKind::kPidSmc), s, 5, name), 5);
  }
}

TEST(Lanes, ChainForwardDynamicsOnLanesEqualsTheScalarPassBitForBit) {
  // Four different arms (drawn PUMAs with drives' armature) at random states.
  const ProblemSpec puma = Problem("puma560-drives");
  const RunCase base = puma.Case();
  std::vector<Arm> arms;
  for (int k = 0; k < kLanes; ++k) arms.push_back(base.plant.Perturbed(puma.uncertainty, 9, PlantStream::kTraining, k));
  // Lane 2's arm without drives' friction: tau goes in as it is there.
  arms[2] = arms[2].WithDrives(JointDrives{arms[2].chain()->drives().armature, {}, {}, 0.01});
  ASSERT_FALSE(arms[2].chain()->drives().has_friction());
  const RigidChain* chains[kLanes];
  const JointDrives* drives[kLanes];
  for (int k = 0; k < kLanes; ++k) chains[k] = &arms[k].chain()->rigid(), drives[k] = &arms[k].chain()->drives();
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int count = 1; count <= kLanes; ++count) {
    const rigid::ChainLanes lanes = rigid::ChainLanes::Of(chains, drives, count);
    for (int trial = 0; trial < 200; ++trial) {
      double q[6][kLanes], dq[6][kLanes], tau[6][kLanes], ddq[6][kLanes];
      for (int i = 0; i < 6; ++i)
        for (int k = 0; k < kLanes; ++k) {
          q[i][k] = u(rng), tau[i][k] = 50 * u(rng);
          // rates across the friction's tanh: inside v_f, near it, far past it, zeros of both signs
          dq[i][k] = trial % 4 == 0 ? 0.01 * u(rng) : trial % 4 == 1 ? 4 * u(rng) : trial % 4 == 2 ? 60 * u(rng) : 0.0;
          if (trial % 8 == 3) dq[i][k] = -0.0;
        }
      rigid::ForwardDynamicsLanes(lanes, q, dq, tau, ddq);
      for (int k = 0; k < count; ++k) {
        JVec qk(6), dqk(6), tk(6), out;
        for (int i = 0; i < 6; ++i) qk[i] = q[i][k], dqk[i] = dq[i][k], tk[i] = tau[i][k];
        ChainDynamics dyn(*arms[k].chain());
        dyn.ForwardDynamics(qk, dqk, tk, &out);
        for (int i = 0; i < 6; ++i) ASSERT_TRUE(SameBits(ddq[i][k], out[i])) << "lane " << k << " joint " << i;
      }
    }
  }
}

}  // namespace
}  // namespace armtune

namespace armtune {
namespace {

// Robust tuning's training set (the nominal arm and 32 draws):
// SimulateCasesUntilFailure equals SimulateCase case by case, and stops
// after the first run that does not complete.
TEST(Lanes, TheTrainingSetRunsAsCaseByCaseAndStopsAtTheFirstFailure) {
  const ProblemSpec spec = Set2();
  const PlantSet set = TrainingPlantSet(spec.Case(), spec.uncertainty, spec.tuning.robust);
  ASSERT_EQ(set.cases.size(), 33u);
  const ControllerGains gains = spec.PaperGains(ControllerKind::kPidSmc);
  const std::vector<SimResult> all = SimulateCasesUntilFailure(set.cases, gains);
  ASSERT_EQ(all.size(), set.cases.size());
  for (size_t k = 0; k < all.size(); ++k)
    ExpectSameResult(all[k], SimulateCase(set.cases[k], gains), "case " + std::to_string(k));
  // A budget that only some plants meet: the vector ends at the first that does not.
  std::vector<RunCase> cases = set.cases;
  for (RunCase& c : cases) c.sim.max_rhs_evals = 2700;
  std::vector<SimResult> one_by_one;
  for (const RunCase& c : cases) {
    one_by_one.push_back(SimulateCase(c, gains));
    if (!one_by_one.back().status.ok()) break;
  }
  ASSERT_LT(one_by_one.size(), cases.size()) << "the budget should stop one of the plants";
  ASSERT_GT(one_by_one.size(), 1u);
  const std::vector<SimResult> cut = SimulateCasesUntilFailure(cases, gains);
  ASSERT_EQ(cut.size(), one_by_one.size());
  for (size_t k = 0; k < cut.size(); ++k) ExpectSameResult(cut[k], one_by_one[k], "cut case " + std::to_string(k));
}

}  // namespace
}  // namespace armtune
