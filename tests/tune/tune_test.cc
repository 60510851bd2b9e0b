// Tune end to end on the arm with small budgets: improvement, determinism
// under the seed and independence from the thread count.
#include <atomic>

#include <gtest/gtest.h>

#include "support/problems.h"

#include "common/error.h"
#include "problem/problem_file.h"
#include "tune/optimizer.h"

namespace armtune {
namespace {
using armtune::testing::ObjectiveOf;

ProblemSpec Set2() { return LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set2.toml"); }

TuneResult RunTune(const Objective& obj, const std::string& optimizer, long evals, int threads, std::uint64_t seed) {
  TuneOptions o;
  o.optimizer = ParseOptimizerName(optimizer, "test");
  o.max_evals = evals;
  o.threads = threads;
  o.seed = seed;
  return Tune(obj, o);
}

TEST(Tune, DefaultImprovesOnThePaperWithinTheLimits) {
  const Objective obj = ObjectiveOf(Set2(), ControllerKind::kPidSmc);
  const TuneResult r = RunTune(obj, "default", 600, 2, 1);
  ASSERT_TRUE(r.found_feasible);
  EXPECT_LT(r.best.cost, 0.8);  // even a small budget buys > 20% lower ISE
  EXPECT_LE(r.best.metrics.peak_torque, obj.paper_metrics().peak_torque);
  EXPECT_LE(r.best.metrics.chattering_tv, obj.paper_metrics().chattering_tv);
  EXPECT_LE(r.best.metrics.overshoot_pct, obj.paper_metrics().overshoot_pct);
  EXPECT_EQ(r.evaluations, static_cast<long>(r.history.size()));
  // best_feasible is monotone
  for (size_t k = 1; k < r.history.size(); ++k) EXPECT_LE(r.history[k].best_feasible, r.history[k - 1].best_feasible);
}

// A stop already set when the search starts (Ctrl-C at once, or a page's
// stop right after its start): no evaluation, the start point's gains, no
// read of a best point that does not exist.
TEST(Tune, AStopBeforeTheFirstEvaluationReturnsTheStartPoint) {
  const Objective obj = ObjectiveOf(Set2(), ControllerKind::kPidSmc);
  std::atomic<bool> stop{true};
  for (const char* optimizer : {"default", "nlopt:LN_SBPLX", "ceres"}) {
    TuneOptions o;
    o.optimizer = ParseOptimizerName(optimizer, "test");
    o.max_evals = 200;
    o.threads = 2;
    o.stop = &stop;
    const TuneResult r = Tune(obj, o);
    EXPECT_TRUE(r.interrupted) << optimizer;
    EXPECT_EQ(r.x.size(), obj.start().size()) << optimizer;
    if (std::string(optimizer) == "ceres") continue;  // Ceres makes its first iteration (a few evaluations) first
    EXPECT_FALSE(r.best.ok) << optimizer;
    EXPECT_EQ(r.evaluations, 0) << optimizer;
    EXPECT_EQ(r.x, obj.start()) << optimizer;
  }
}

TEST(Tune, SameSeedSameResultAndThreadCountDoesNotMatter) {
  const Objective obj = ObjectiveOf(Set2(), ControllerKind::kPidSmc);
  const TuneResult a = RunTune(obj, "default", 400, 1, 5);
  const TuneResult b = RunTune(obj, "default", 400, 2, 5);
  const TuneResult c = RunTune(obj, "default", 400, 2, 5);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(b.x, c.x);
  EXPECT_EQ(a.best.cost, b.best.cost);
  EXPECT_EQ(a.evaluations, b.evaluations);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (size_t k = 0; k < a.history.size(); ++k) EXPECT_EQ(a.history[k].cost, b.history[k].cost) << k;
  const TuneResult d = RunTune(obj, "default", 400, 2, 6);
  EXPECT_NE(a.history[200].cost, d.history[200].cost);  // the seed does change the search
}

TEST(Tune, CeresAndAGlobalNloptMethodRunOnTheArm) {
  const Objective obj = ObjectiveOf(Set2(), ControllerKind::kPid);
  const TuneResult c = RunTune(obj, "ceres", 120, 1, 1);
  EXPECT_GT(c.evaluations, 0);
  EXPECT_LT(c.best.metrics.ise, obj.paper_metrics().ise);  // ISE is what Ceres minimizes
  const TuneResult g = RunTune(obj, "nlopt:GN_ISRES", 1000, 1, 1);
  EXPECT_TRUE(g.found_feasible);
  EXPECT_LT(g.best.cost, 1.0);
}

TEST(Tune, UnknownOptimizerIsAnInputError) {
  const Objective obj = ObjectiveOf(Set2(), ControllerKind::kPid);
  EXPECT_THROW(RunTune(obj, "nlopt:GN_MAGIC", 10, 1, 1), InputError);
  EXPECT_THROW(RunTune(obj, "optuna", 10, 1, 1), InputError);
}

}  // namespace
}  // namespace armtune
