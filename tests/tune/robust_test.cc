// Robust tuning (SPEC section 8): the plant streams, the aggregates, and the
// objective on a training set.
#include <cmath>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

#include "compare/compare.h"
#include "problem/problem_file.h"
#include "report/tune_report.h"
#include "runs/tune_runs.h"
#include "model/uncertainty.h"
#include "tune/objective.h"
#include "tune/optimizer.h"

namespace armtune {
namespace {

ProblemSpec Set2() { return LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set2.toml"); }

TEST(Aggregate, MeanWorstAndCvarOnKnownValues) {
  auto agg = [](std::vector<double> v, Aggregate a, double alpha) { return AggregateOf(v, a, alpha); };
  const std::vector<double> v{3, 1, 4, 1, 5, 9, 2, 6, 5, 3};  // sum 39
  EXPECT_DOUBLE_EQ(agg(v, Aggregate::kMean, 0.9), 3.9);
  EXPECT_DOUBLE_EQ(agg(v, Aggregate::kWorst, 0.9), 9);
  EXPECT_DOUBLE_EQ(agg(v, Aggregate::kCvar, 0.9), 9);            // the worst 10%: one value
  EXPECT_DOUBLE_EQ(agg(v, Aggregate::kCvar, 0.5), (9 + 6 + 5 + 5 + 4) / 5.0);
  EXPECT_DOUBLE_EQ(agg(v, Aggregate::kCvar, 0.0), 3.9);          // alpha 0: the mean
  for (Aggregate a : {Aggregate::kMean, Aggregate::kWorst, Aggregate::kCvar})
    EXPECT_EQ(agg({0.1 + 0.2}, a, 0.9), 0.1 + 0.2);              // one value: that value, bit for bit
}

// The built-in arm's parameters of plant k.
ArmParams DrawPlant(const ArmParams& nominal, const UncertaintySpec& u, std::uint64_t seed, long k,
                    PlantStream stream = PlantStream::kValidation) {
  return Arm(nominal).Perturbed(u, seed, stream, k).two_link()->params();
}

TEST(Uncertainty, DrawsAreAPureFunctionOfSeedStreamAndIndex) {
  const ProblemSpec s = Set2();
  const ArmParams a = DrawPlant(s.robot, s.uncertainty, 5, 17, PlantStream::kTraining);
  const ArmParams b = DrawPlant(s.robot, s.uncertainty, 5, 17, PlantStream::kTraining);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, DrawPlant(s.robot, s.uncertainty, 5, 18, PlantStream::kTraining));
  EXPECT_NE(a, DrawPlant(s.robot, s.uncertainty, 6, 17, PlantStream::kTraining));
  // Within the described ranges.
  for (long k = 0; k < 200; ++k) {
    const ArmParams p = DrawPlant(s.robot, s.uncertainty, 1, k);
    for (int i = 0; i < 2; ++i) {
      EXPECT_GE(p.l[i], 0.8 * s.robot.l[i]);
      EXPECT_LE(p.l[i], 1.2 * s.robot.l[i]);
    }
    EXPECT_GE(p.m[0], 0.8 * s.robot.m[0]);
    EXPECT_LE(p.m[1], 1.2 * s.robot.m[1] + 0.2 * s.robot.m[1]);
  }
}

TEST(Uncertainty, TrainingAndValidationStreamsNeverShareAPlant) {
  const ProblemSpec s = Set2();
  std::set<std::tuple<double, double, double, double>> validation;
  for (long k = 0; k < 1000; ++k) {
    const ArmParams p = DrawPlant(s.robot, s.uncertainty, 1, k, PlantStream::kValidation);
    validation.insert({p.m[0], p.m[1], p.l[0], p.l[1]});
  }
  ASSERT_EQ(validation.size(), 1000u);
  for (long k = 0; k < 1000; ++k) {
    const ArmParams p = DrawPlant(s.robot, s.uncertainty, 1, k, PlantStream::kTraining);
    EXPECT_FALSE(validation.count({p.m[0], p.m[1], p.l[0], p.l[1]})) << "training plant " << k;
  }
}

TEST(RobustObjective, EveryCandidateMeetsTheSameTrainingPlants) {
  const ProblemSpec s = Set2();
  RobustSpec r;
  r.draws = 6;
  const Objective obj(TrainingPlantSet(s.Case(), s.uncertainty, r), s.PaperGains(ControllerKind::kPidSmc), s.tuning);
  ASSERT_EQ(obj.plant_set().cases.size(), 7u);
  EXPECT_EQ(obj.plant_set().cases[0].plant.two_link()->params(), s.robot);  // the nominal plant first
  for (long k = 0; k < 6; ++k)
    EXPECT_EQ(obj.plant_set().cases[static_cast<size_t>(k) + 1].plant.two_link()->params(),
              DrawPlant(s.robot, s.uncertainty, r.seed, k, PlantStream::kTraining));
  // Evaluating other candidates in between changes nothing (no generator state advances).
  std::vector<double> x = obj.start(), y = x;
  y[0] += 0.1;
  const Evaluation a = obj.Evaluate(x.data());
  obj.Evaluate(y.data());
  const Evaluation b = obj.Evaluate(x.data());
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.metrics.ise, b.metrics.ise);
  // The paper's gains meet their own limits (the aggregate of the same plants) with cost 1.
  EXPECT_TRUE(obj.paper().feasible) << obj.paper().reason;
  EXPECT_NEAR(obj.paper().cost, 1.0, 1e-15);
  // The cvar of ISE over the set is at least its mean and at most its worst.
  double worst = 0, mean = 0;
  for (const auto& m : obj.PerPlant(obj.paper_gains())) worst = std::max(worst, m->ise), mean += m->ise / 7;
  EXPECT_LE(obj.paper_metrics().ise, worst);
  EXPECT_GE(obj.paper_metrics().ise, mean);
}

TEST(RobustObjective, NoDrawsWithTheNominalPlantIsTheNominalTuneExactly) {
  const ProblemSpec s = Set2();
  RobustSpec r;
  r.draws = 0;
  const Objective robust(TrainingPlantSet(s.Case(), s.uncertainty, r), s.PaperGains(ControllerKind::kPidSmc), s.tuning);
  const Objective nominal(s.Case(), s.PaperGains(ControllerKind::kPidSmc), s.tuning);
  TuneOptions o;
  o.max_evals = 200;
  o.threads = 2;
  const TuneResult a = Tune(robust, o), b = Tune(nominal, o);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.best.cost, b.best.cost);
  EXPECT_EQ(a.evaluations, b.evaluations);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (size_t i = 0; i < a.history.size(); ++i) EXPECT_EQ(a.history[i].cost, b.history[i].cost) << i;
}

TEST(RobustValidation, EqualsComparesMismatchScenarioForTheSameSeedAndGains) {
  ProblemSpec s = Set2();
  s.tuning.robust.draws = 2;
  s.tuning.robust.validate_draws = 40;
  s.tuning.robust.seed = 7;
  const Objective obj(TrainingPlantSet(s.Case(), s.uncertainty, s.tuning.robust), s.PaperGains(ControllerKind::kPid),
                      s.tuning);
  PidGains tuned = std::get<PidGains>(s.PaperGains(ControllerKind::kPid));
  tuned.kp *= 1.5;
  const RobustCheck check = CheckRobust(s, obj, tuned, 2);
  s.compare.draws = 40;
  s.compare.seed = 7;
  const CompareResult cmp = RunCompare(s.Case(), s.compare, s.uncertainty,
                                       {{"tuned", "x", ControllerKind::kPid, tuned}}, {CompareScenario::kMismatch}, 1, false);
  const auto& a = check.validation.scenarios[0].samples[1];
  const auto& b = cmp.scenarios[0].samples[0];
  ASSERT_EQ(a.size(), b.size());
  for (size_t d = 0; d < a.size(); ++d) {
    EXPECT_EQ(a[d].metrics.ise, b[d].metrics.ise) << d;
    EXPECT_EQ(a[d].metrics.chattering_tv, b[d].metrics.chattering_tv) << d;
  }
}

}  // namespace
}  // namespace armtune
