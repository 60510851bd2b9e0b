// Whole runs on the fixed-size recursions (model/rigid_chain.h) against the
// same runs on Orocos KDL's solvers (Arm::WithKdlSolvers, the path armtune
// used before), for every shipped URDF problem, both controllers, continuous
// and sampled mode, with the problem's reference gains.
//
// The two share nothing below the controller law but the chain's data: their
// dynamics agree to ~1e-15 (tests/model/rigid_chain_test.cc). Measured: every
// PID run, and PID-SMC on the set-2 arm, take the same integrator steps and
// agree to <= 6e-15 on every metric (held to 1e-9). PID-SMC on the three-link
// arm and the PUMA 560 chatters on its sliding surface: there the adaptive
// integrator turns a rounding-level difference into a slightly different
// step sequence (3541 against 3547 right-hand sides on the three-link arm),
// and the sign of the switching term flips at other points, which the
// torque's total variation (chattering_tv) sums: measured up to 2e-6 there,
// held to 1e-5; every other metric of those runs to 1e-6 (measured <= 3e-7,
// the three-link arm's peak torque of joint 2).
// The test records the worst differences of each run.
#include <cmath>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "cost/metric_key.h"
#include "problem/problem_file.h"
#include "sim/run_case.h"

namespace armtune {
namespace {

struct Worst {
  double rel = 0;
  std::string where;
  void Add(double r, const std::string& what) {
    if (r > rel) rel = r, where = what;
  }
};

template <class T>
double RelDiff(const T& a, const T& b, const std::string& what) {
  const double x = MetricNumber(a), y = MetricNumber(b);
  if (std::isinf(x) || std::isinf(y)) {
    EXPECT_EQ(x, y) << what;
    return 0;
  }
  return std::abs(x - y) / std::max(std::abs(y), 1e-6);
}

// The worst relative difference over every metric but the torque's total
// variation (`smooth`), and over that one (`tv`).
void CompareMetrics(const Metrics& a, const Metrics& b, int n, Worst* smooth, Worst* tv) {
  VisitMetricMembers([&](MetricKey key, auto total, auto... per_joint) {
    const std::string name(ToString(key));
    Worst* w = key == MetricKey::kChatteringTv ? tv : smooth;
    w->Add(RelDiff(a.*total, b.*total, name), name);
    (
        [&] {
          for (int i = 0; i < n; ++i) {
            const std::string what = fmt::format("{}[{}]", name, i + 1);
            w->Add(RelDiff(JointValue(a.*per_joint, i), JointValue(b.*per_joint, i), what), what);
          }
        }(),
        ...);
  });
}

class FastDynamicsRuns : public ::testing::TestWithParam<const char*> {};

TEST_P(FastDynamicsRuns, AgreeWithTheKdlPath) {
  const ProblemSpec spec = LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/" + GetParam() + ".toml");
  ASSERT_TRUE(spec.arm);
  std::string record;
  for (SimMode mode : {SimMode::kContinuous, SimMode::kSampled})
    for (ControllerKind kind : {ControllerKind::kPid, ControllerKind::kPidSmc}) {
      RunCase fast = spec.Case();
      fast.sim.mode = mode;
      RunCase kdl = fast;
      const bool shared = kdl.plant.SameObject(kdl.nominal);
      kdl.plant = kdl.plant.WithKdlSolvers();
      kdl.nominal = shared ? kdl.plant : kdl.nominal.WithKdlSolvers();
      const SimResult a = SimulateCase(fast, spec.PaperGains(kind));
      const SimResult b = SimulateCase(kdl, spec.PaperGains(kind));
      const std::string label = fmt::format("{} {} {}", GetParam(), ToString(mode), ToString(kind));
      ASSERT_TRUE(a.status.ok()) << label << ": " << a.status.reason;
      ASSERT_TRUE(b.status.ok()) << label << ": " << b.status.reason;
      Worst smooth, tv;
      CompareMetrics(a.metrics, b.metrics, spec.Plant().joints(), &smooth, &tv);
      const bool pid = kind == ControllerKind::kPid;
      EXPECT_LE(smooth.rel, pid ? 1e-9 : 1e-6) << label << ": worst " << smooth.where;
      EXPECT_LE(tv.rel, pid ? 1e-9 : 1e-5) << label << ": chattering_tv";
      if (pid) EXPECT_EQ(a.rhs_evals, b.rhs_evals) << label;
      record += fmt::format("{}: {:.1e} ({}), chattering_tv {:.1e}, rhs {} vs {}; ", label, smooth.rel, smooth.where,
                            tv.rel, a.rhs_evals, b.rhs_evals);
    }
  RecordProperty("worst_relative_difference", record);
}

// Why chattering PID-SMC runs are held to 1e-6 rather than 1e-9: their own
// conditioning. On one dynamics path, moving the start angle of joint 1 by
// 7 units in the last place (1.6e-15 rad) moves the three-link arm's
// PID-SMC chattering_tv by about 4e-7 relative (measured 3.6e-7), as much
// as the change of dynamics path does; so no rewrite of the arithmetic can
// keep such a run within 1e-9. The PID run stays within 1e-9 under the same
// nudge.
TEST(ChatteringRuns, AreAsSensitiveToTheLastBitOfTheirStartAsToTheDynamicsPath) {
  const ProblemSpec spec = LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/planar3.toml");
  for (ControllerKind kind : {ControllerKind::kPid, ControllerKind::kPidSmc}) {
    RunCase a = spec.Case();
    RunCase b = a;
    for (int k = 0; k < 7; ++k) b.q0[0] = std::nextafter(b.q0[0], 10.0);
    const SimResult ra = SimulateCase(a, spec.PaperGains(kind));
    const SimResult rb = SimulateCase(b, spec.PaperGains(kind));
    ASSERT_TRUE(ra.status.ok() && rb.status.ok());
    Worst smooth, tv;
    CompareMetrics(ra.metrics, rb.metrics, spec.Plant().joints(), &smooth, &tv);
    if (kind == ControllerKind::kPid) {
      EXPECT_LE(std::max(smooth.rel, tv.rel), 1e-9);
    } else {
      EXPECT_GT(tv.rel, 1e-8) << "the PID-SMC run no longer chatters: the 1e-6 tolerance above can tighten";
      EXPECT_LE(tv.rel, 1e-5);
    }
    RecordProperty(std::string(ToString(kind)), fmt::format("{:.1e} ({}), chattering_tv {:.1e}", smooth.rel,
                                                            smooth.where, tv.rel));
  }
}

INSTANTIATE_TEST_SUITE_P(Shipped, FastDynamicsRuns, ::testing::Values("set2-urdf", "planar3", "puma560"),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (char& c : s)
                             if (c == '-') c = '_';
                           return s;
                         });

}  // namespace
}  // namespace armtune
