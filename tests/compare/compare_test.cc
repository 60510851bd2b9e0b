#include <cmath>

#include <gtest/gtest.h>

#include "common/error.h"
#include "compare/compare.h"
#include "report/compare_report.h"
#include "runs/tune_runs.h"
#include "control/factory.h"
#include "problem/problem_file.h"

namespace armtune {
namespace {

ProblemSpec Load(int set) {
  return LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set" + std::to_string(set) + ".toml");
}

TEST(Compare, PercentileInterpolatesBetweenOrderStatistics) {
  std::vector<double> v{5, 1, 4, 2, 3};
  EXPECT_DOUBLE_EQ(Percentile(v, 50), 3.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 0), 1.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 100), 5.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 95), 4.8);  // position 3.8 between 4 and 5
}

TEST(Compare, NominalScenarioEqualsAPlainSimulation) {
  const ProblemSpec spec = Load(1);
  const auto rows = PaperGainSets(spec);
  const CompareResult r = RunCompare(spec.Case(), spec.compare, spec.uncertainty, rows, {CompareScenario::kNominal}, 2, false);
  for (size_t k = 0; k < rows.size(); ++k) {
    const TwoLinkArm plant(spec.robot);
    const auto ctrl = MakeController(plant, Reference::Step(spec.task.qf), {}, spec.Case().limits, rows[k].gains);
    const SimResult s = Simulate(plant, *ctrl, spec.task.q0, spec.sim);
    EXPECT_EQ(r.scenarios[0].runs[k].metrics.ise, s.metrics.ise);
    EXPECT_EQ(r.scenarios[0].runs[k].metrics.chattering_tv, s.metrics.chattering_tv);
  }
}

TEST(Compare, MonteCarloIsReproducibleAndIndependentOfThreads) {
  ProblemSpec spec = Load(2);
  spec.compare.draws = 24;
  const auto rows = PaperGainSets(spec);
  const CompareResult a = RunCompare(spec.Case(), spec.compare, spec.uncertainty, rows, {CompareScenario::kMismatch, CompareScenario::kNoise}, 1, false);
  const CompareResult b = RunCompare(spec.Case(), spec.compare, spec.uncertainty, rows, {CompareScenario::kMismatch, CompareScenario::kNoise}, 2, false);
  ASSERT_EQ(a.scenarios[0].samples.size(), 2u);
  for (size_t k = 0; k < 2; ++k)
    for (size_t d = 0; d < 24; ++d) {
      EXPECT_EQ(a.scenarios[0].samples[k][d].metrics.ise, b.scenarios[0].samples[k][d].metrics.ise);
      EXPECT_EQ(a.scenarios[0].samples[k][d].metrics.control_energy, b.scenarios[0].samples[k][d].metrics.control_energy);
    }
  EXPECT_EQ(a.scenarios[1].runs[1].metrics.chattering_tv, b.scenarios[1].runs[1].metrics.chattering_tv);
  // The draws really differ from one another, and a new seed gives new ones.
  EXPECT_NE(a.scenarios[0].samples[0][0].metrics.ise, a.scenarios[0].samples[0][1].metrics.ise);
  spec.compare.seed = 2;
  const CompareResult c = RunCompare(spec.Case(), spec.compare, spec.uncertainty, rows, {CompareScenario::kMismatch}, 2, false);
  EXPECT_NE(a.scenarios[0].samples[0][0].metrics.ise, c.scenarios[0].samples[0][0].metrics.ise);
  EXPECT_EQ(a.scenarios[0].summary[0].draws, 24);
}

TEST(Compare, OffNominalScenariosChangeWhatTheyShould) {
  const ProblemSpec spec = Load(2);
  const auto rows = PaperGainSets(spec);
  const CompareResult r = RunCompare(spec.Case(), spec.compare, spec.uncertainty, rows, {CompareScenario::kNominal, CompareScenario::kTorqueLimit, CompareScenario::kNoise}, 2, false);
  const Metrics& nom = r.scenarios[0].runs[1].metrics;
  const Metrics& sat = r.scenarios[1].runs[1].metrics;
  const Metrics& noisy = r.scenarios[2].runs[1].metrics;
  // Saturation at 0.8 x the smallest paper peak caps the torque...
  EXPECT_LE(sat.peak_torque, 0.8 * nom.peak_torque + 1e-9);
  EXPECT_GT(sat.ise, nom.ise);  // ...and slows the move
  EXPECT_GT(noisy.chattering_tv, 5 * nom.chattering_tv);  // noise through Kd shows in the torque
  EXPECT_NEAR(noisy.ise, nom.ise, 0.01 * nom.ise);        // but hardly in the tracking
}

TEST(Compare, UnknownScenarioIsAnInputError) {
  const ProblemSpec spec = Load(2);
  EXPECT_THROW(ParseProblem(spec.text + "\n[compare]\nscenarios = [\"earthquake\"]\n", "bad.toml"), InputError);
  CompareScenario s;
  EXPECT_FALSE(EnumFromString("earthquake", &s));
  EXPECT_TRUE(EnumFromString("paper-printed", &s));
  EXPECT_EQ(s, CompareScenario::kPaperPrinted);
}

}  // namespace
}  // namespace armtune
