#include <cmath>

#include <gtest/gtest.h>

#include "common/error.h"
#include "control/factory.h"
#include "problem/problem_file.h"
#include "pareto/pareto.h"

namespace armtune {
namespace {

ProblemSpec Set2() { return LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set2.toml"); }

ParetoResult Small(const ProblemSpec& spec, int threads, std::uint64_t seed, bool check = false) {
  ParetoSpec ps = spec.pareto;
  ps.pop = 16;
  ps.gens = 8;
  ps.seed = seed;
  ps.cross_check = check;
  ParetoOptions o;
  o.threads = threads;
  return RunPareto(spec.Case(), spec.PaperGains(ControllerKind::kPidSmc), spec.tuning, ps, o);
}

TEST(Hypervolume, OfAStaircaseWithAKnownArea) {
  // Boxes to (4, 4): 3 x 1 + 2 x 1 + 1 x 1 = 6; a point outside the box adds nothing.
  EXPECT_DOUBLE_EQ(Hypervolume({{1, 3}, {2, 2}, {3, 1}, {5, 0.5}}, {4, 4}), 6.0);
  EXPECT_DOUBLE_EQ(Hypervolume({}, {4, 4}), 0.0);
  EXPECT_DOUBLE_EQ(Hypervolume({{1, 1, 1}}, {2, 3, 4}), 6.0);
}

TEST(Pareto, SameSeedSameFrontWhateverTheThreadCount) {
  const ProblemSpec spec = Set2();
  const ParetoResult a = Small(spec, 1, 3), b = Small(spec, 2, 3), c = Small(spec, 2, 4);
  ASSERT_EQ(a.front.size(), b.front.size());
  for (size_t k = 0; k < a.front.size(); ++k) {
    EXPECT_EQ(a.front[k].x, b.front[k].x);
    EXPECT_EQ(a.front[k].f, b.front[k].f);
  }
  EXPECT_EQ(a.hypervolume, b.hypervolume);
  EXPECT_EQ(a.hv_history, b.hv_history);
  EXPECT_NE(a.hypervolume, c.hypervolume);  // another seed, another search
}

TEST(Pareto, EveryFrontPointResimulatesToItsObjectives) {
  const ProblemSpec spec = Set2();
  const ParetoResult r = Small(spec, 2, 1);
  ASSERT_FALSE(r.front.empty());
  const TwoLinkArm plant(spec.robot);
  for (const FrontPoint& p : r.front) {
    const auto ctrl = MakeController(plant, Reference::Step(spec.task.qf), {}, spec.Case().limits, p.gains);
    const SimResult s = Simulate(plant, *ctrl, spec.task.q0, spec.sim);
    ASSERT_TRUE(s.status.ok());
    EXPECT_EQ(p.f[0], s.metrics.ise);
    EXPECT_EQ(p.f[1], s.metrics.peak_torque);
  }
  // The archive's hypervolume never decreases.
  for (size_t g = 1; g < r.hv_history.size(); ++g) EXPECT_GE(r.hv_history[g], r.hv_history[g - 1]);
}

TEST(Pareto, PaperGainsAreDominatedAndTheEpsilonCheckRuns) {
  ProblemSpec spec = Set2();
  spec.pareto.eps_points = 4;
  spec.pareto.eps_evals = 120;
  spec.pareto.pop = 32;
  spec.pareto.gens = 20;
  ParetoOptions o;
  o.threads = 2;
  const ParetoResult r = RunPareto(spec.Case(), spec.PaperGains(ControllerKind::kPidSmc), spec.tuning, spec.pareto, o);
  ASSERT_GE(r.dominates_paper, 0);
  const FrontPoint& d = r.front[static_cast<size_t>(r.dominates_paper)];
  EXPECT_LT(d.f[0], r.paper[0]);
  EXPECT_LT(d.f[1], r.paper[1]);
  EXPECT_FALSE(r.eps_front.empty());
  EXPECT_GE(r.hypervolume, r.evolution_hypervolume);
  EXPECT_GE(r.hypervolume, r.eps_hypervolume);
  EXPECT_GE(r.knee, 0);
  // The front is the non-dominated union: no point dominates another, every
  // point comes from one of the method fronts and names it, and every point
  // of those fronts is on it or dominated by (or equal to) one of its points.
  for (const FrontPoint& p : r.front) {
    EXPECT_TRUE(p.method == "nsga2" || p.method == "eps-constraint") << p.method;
    for (const FrontPoint& q : r.front) {
      if (&p == &q) continue;
      const bool q_dominates = q.f[0] <= p.f[0] && q.f[1] <= p.f[1] && (q.f[0] < p.f[0] || q.f[1] < p.f[1]);
      EXPECT_FALSE(q_dominates);
    }
  }
  bool both = false;
  for (const auto* method_front : {&r.evolution_front, &r.eps_front})
    for (const FrontPoint& p : *method_front) {
      bool covered = false;
      for (const FrontPoint& q : r.front) covered = covered || (q.f[0] <= p.f[0] && q.f[1] <= p.f[1]);
      EXPECT_TRUE(covered);
    }
  for (const FrontPoint& p : r.front) both = both || p.method == "eps-constraint";
  EXPECT_TRUE(both) << "the epsilon points join the front where they are not dominated";
}

TEST(Pareto, TheEpsilonPolishIsThreadIndependentAndNeverWorseThanItsStart) {
  // The epsilon points run in parallel, each a local solve from the best
  // evolutionary point within its bound: 1 and 2 threads give the same
  // points, and no evolutionary point is both within an epsilon point's
  // objective 2 and better in objective 1 (the polish starts feasible, from
  // the best such point, and keeps the best it finds).
  ProblemSpec spec = Set2();
  spec.pareto.eps_points = 6;
  spec.pareto.eps_evals = 60;
  const ParetoResult a = Small(spec, 1, 5, true), b = Small(spec, 2, 5, true);
  ASSERT_FALSE(a.eps_front.empty());
  ASSERT_EQ(a.eps_front.size(), b.eps_front.size());
  for (size_t k = 0; k < a.eps_front.size(); ++k) EXPECT_EQ(a.eps_front[k].x, b.eps_front[k].x);
  ASSERT_EQ(a.front.size(), b.front.size());
  for (size_t k = 0; k < a.front.size(); ++k) EXPECT_EQ(a.front[k].f, b.front[k].f);
  for (const FrontPoint& p : a.eps_front) {
    if (!p.feasible) continue;
    for (const FrontPoint& e : a.evolution_front)
      EXPECT_FALSE(e.f[1] <= p.f[1] && e.f[0] < p.f[0]) << "epsilon point (" << p.f[0] << ", " << p.f[1]
                                                        << ") is worse than evolutionary (" << e.f[0] << ", " << e.f[1] << ")";
  }
}

TEST(Pareto, BadSettingsAreInputErrors) {
  ProblemSpec spec = Set2();
  const ParetoOptions o;
  spec.pareto.pop = 18;  // NSGA-II needs a multiple of 4
  EXPECT_THROW(RunPareto(spec.Case(), spec.PaperGains(ControllerKind::kPidSmc), spec.tuning, spec.pareto, o), InputError);
  spec.pareto.pop = 16;
  spec.pareto.algorithm = ParetoAlgorithm::kEpsConstraint;  // the sweep alone needs 2 objectives
  spec.pareto.objectives.push_back(MetricKey::kSettlingTime);
  EXPECT_THROW(RunPareto(spec.Case(), spec.PaperGains(ControllerKind::kPidSmc), spec.tuning, spec.pareto, o), InputError);
}

}  // namespace
}  // namespace armtune
