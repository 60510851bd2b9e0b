// Issue 13's examples, each as a regression test: hostile input gets exit 2
// and a message naming the file and key (never a crash, never "internal
// error"), budgets are honoured, output folders stay whole.
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/cli_fixture.h"

namespace {

namespace fs = std::filesystem;
using armtune::testing::RunArmtune;
using armtune::testing::Slurp;

class Reliability : public armtune::testing::CliFixture {
 protected:
  Reliability() : CliFixture("armtune_rel_") {}
};

TEST_F(Reliability, DeeplyNestedGainsFileIsAnInputErrorNotAStackOverflow) {
  Write("deep.json", "{\"kp\": " + std::string(100000, '[') + std::string(100000, ']') + "}");
  ExpectInputError("simulate --set 2 --gains deep.json --out o", "nested deeper");
}

TEST_F(Reliability, EpsilonConstraintWithThreeObjectivesIsAnInputError) {
  ExpectInputError("pareto --set 2 --algorithm eps-constraint --objectives ise,peak_torque,chattering_tv --out o",
                   "exactly 2 objectives");
  EXPECT_FALSE(fs::exists(dir_ / "o"));
}

TEST_F(Reliability, InputsThatSizeWorkAreBounded) {
  Write("long.toml", set2_ + "");
  std::string t = set2_;
  t.replace(t.find("duration = 10.0"), 15, "duration = 1e9");
  Write("horizon.toml", t);
  ExpectInputError("simulate --problem horizon.toml --out o", "[task] duration");
  std::string g = set2_;
  g.replace(g.find("metric_step = 0.001"), 19, "metric_step = 1e-9");
  Write("grid.toml", g);
  ExpectInputError("simulate --problem grid.toml --out o", "metric_step");
  Write("restarts.toml", set2_ + "\n[tuning]\nrestarts = 100000\n");
  ExpectInputError("tune --problem restarts.toml --out o", "[tuning] restarts");
  ASSERT_EQ(mkfifo((dir_ / "fifo.toml").c_str(), 0600), 0);
  ExpectInputError("simulate --problem fifo.toml --out o", "not a regular file");
  ExpectInputError("simulate --problem /dev/zero --out o", "not a regular file");
}

TEST_F(Reliability, TheEvaluationBudgetIsHonouredExactly) {
  for (int n : {1, 100}) {
    const auto r = RunArmtune("tune --set 2 --max-evals " + std::to_string(n) + " --out o" + std::to_string(n) + " --json", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_LE(nlohmann::json::parse(r.out)["evaluations"].get<long>(), n);
    EXPECT_GE(nlohmann::json::parse(r.out)["evaluations"].get<long>(), n == 1 ? 1 : 90);
  }
  Write("r.toml", set2_ + "\n[tuning]\nrestarts = 9000\n");
  const auto r = RunArmtune("tune --problem r.toml --max-evals 50 --out o --json", dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_LE(nlohmann::json::parse(r.out)["evaluations"].get<long>(), 50);
}

TEST_F(Reliability, BadValuesAndFilesGetTheirOwnExitCodeAndMessage) {
  Write("huge.json", R"({"kp":[1e400,1],"kd":[1,2],"ki":[1,2],"k_sal":5,"sigma":0.3})");
  ExpectInputError("simulate --set 2 --gains huge.json --out o", "huge.json");
  Write("num.json", R"({"command": 7})");
  ExpectInputError("verify num.json", "not a tuning report");
  ExpectInputError("simulate --problem " + std::string(5000, 'a') + ".toml --out o", "no such");
  Write("dup.json", R"({"kp":[1,2],"kp":[3,4],"kd":[1,2],"ki":[1,2],"k_sal":5,"sigma":0.3})");
  ExpectInputError("simulate --set 2 --gains dup.json --out o", "appears twice");
  // An output path that is a file: exit 1 with the path, before any search.
  Write("file", "x");
  const auto r = RunArmtune("tune --set 2 --out file", dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("file"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("evals/s"), std::string::npos) << "the search should not have started: " << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
}

TEST_F(Reliability, FileValuesAreBlamedOnTheFileKeyNotOnAFlag) {
  const std::pair<std::string, std::string> cases[] = {
      {"optimizer = \"bogus\"", "[tuning] optimizer"},
      {"bound_factor = 1e308", "[tuning] bound_factor"},
      {"threads = 1e10", "[tuning] threads"},
  };
  for (const auto& [line, key] : cases) {
    Write("p.toml", set2_ + "\n[tuning]\n" + line + "\n");
    ExpectInputError("tune --problem p.toml --out o", key);
    const auto r = RunArmtune("tune --problem p.toml --out o", dir_);
    EXPECT_NE(r.err.find("p.toml:"), std::string::npos) << r.err;
  }
}

TEST_F(Reliability, TwoRunsOnOneOutputFolder) {
  // Both at once on one folder: exactly one writes, the other exits 2 naming the lock.
  const std::string cmd = "tune --set 2 --max-evals 400 --threads 1 --out same";
  const std::string a = "cd '" + dir_.string() + "' && " ARMTUNE_BIN " " + cmd + " > a.out 2> a.err; echo $? > a.rc";
  const std::string b = "cd '" + dir_.string() + "' && " ARMTUNE_BIN " " + cmd + " > b.out 2> b.err; echo $? > b.rc";
  ASSERT_EQ(std::system(("(" + a + ") & sleep 0.3; (" + b + "); wait").c_str()), 0);
  const int ra = std::stoi(Slurp(dir_ / "a.rc")), rb = std::stoi(Slurp(dir_ / "b.rc"));
  EXPECT_EQ(std::min(ra, rb), 0);
  EXPECT_EQ(std::max(ra, rb), 2);
  EXPECT_NE((ra == 2 ? Slurp(dir_ / "a.err") : Slurp(dir_ / "b.err")).find(".same.lock"), std::string::npos);
  EXPECT_EQ(RunArmtune("verify same/report.json", dir_).status, 0);
  // On different folders: both complete, identical to a solo run.
  const std::string c = "cd '" + dir_.string() + "' && " ARMTUNE_BIN " tune --set 2 --max-evals 400 --threads 1 --out c > /dev/null 2>&1";
  const std::string d = "cd '" + dir_.string() + "' && " ARMTUNE_BIN " tune --set 2 --max-evals 400 --threads 1 --out d > /dev/null 2>&1";
  ASSERT_EQ(std::system(("(" + c + ") & (" + d + "); wait").c_str()), 0);
  EXPECT_EQ(Slurp(dir_ / "c" / "report.json"), Slurp(dir_ / "same" / "report.json"));
  EXPECT_EQ(Slurp(dir_ / "d" / "report.json"), Slurp(dir_ / "same" / "report.json"));
}

TEST_F(Reliability, TheProblemHashCoversOnlyWhatCanChangeATunedResult) {
  Write("p.toml", set2_);
  ASSERT_EQ(RunArmtune("tune --problem p.toml --max-evals 40 --out t", dir_).status, 0);
  // Settings of other commands, the name, thread counts and comments: the same problem.
  std::string same = "# a comment\n" + set2_ + "\n[compare]\ndraws = 7\n[pareto]\ngens = 3\n[tuning]\nthreads = 1\n";
  same.replace(same.find("Parameter set 2"), 15, "Renamed problem");
  Write("q.toml", same);
  const auto ok = RunArmtune("compare --problem q.toml --tuned t/report.json --scenarios nominal --out c", dir_);
  EXPECT_EQ(ok.status, 0) << ok.err;
  // A different arm is a different problem.
  std::string other = set2_;
  other.replace(other.find("m = [5.0, 5.0]"), 14, "m = [5.0, 5.5]");
  Write("r.toml", other);
  ExpectInputError("compare --problem r.toml --tuned t/report.json --scenarios nominal --out c2", "another problem");
}

TEST_F(Reliability, InterruptedReportsAreMarkedWhereverTheyAreRead) {
  ASSERT_EQ(RunArmtune("tune --set 2 --max-evals 40 --out t", dir_).status, 0);
  auto j = nlohmann::json::parse(Slurp(dir_ / "t" / "report.json"));
  j["interrupted"] = true;  // what Ctrl-C writes into <out>.interrupted/
  std::ofstream(dir_ / "i.json") << j.dump(2);
  const auto v = RunArmtune("verify i.json", dir_);
  EXPECT_EQ(v.status, 0) << v.out;
  EXPECT_NE(v.out.find("INTERRUPTED"), std::string::npos) << v.out;
  const auto c = RunArmtune("compare --set 2 --tuned i.json --scenarios nominal --out c", dir_);
  EXPECT_NE(c.out.find("interrupted: best so far"), std::string::npos) << c.out;
}

TEST_F(Reliability, AnExhaustedRhsBudgetIsNotCalledDivergence) {
  std::string t = set2_;
  t.replace(t.find("metric_step = 0.001"), 19, "metric_step = 0.001\nmax_rhs_evals = 100");
  Write("b.toml", t);
  const auto r = RunArmtune("simulate --problem b.toml --out o", dir_);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("stopped"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("diverged"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("RHS budget exhausted"), std::string::npos) << r.out;
}

TEST_F(Reliability, ParetoReportsTheEpsilonSweepAndItsReportIsReproducible) {
  Write("p.toml", set2_ + "\n[pareto]\npop = 8\ngens = 2\neps_points = 2\neps_evals = 60\n");
  const auto a = RunArmtune("pareto --problem p.toml --out a", dir_);
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_NE(a.err.find("epsilon-constraint point 2/2"), std::string::npos) << a.err;
  ASSERT_EQ(RunArmtune("pareto --problem p.toml --threads 1 --out b", dir_).status, 0);
  // No wall time or other run-to-run noise in the committed files.
  for (const char* f : {"pareto.md", "front.json", "front.csv", "front-eps.csv", "front-nsga2.csv", "population.csv"})
    EXPECT_EQ(Slurp(dir_ / "a" / f), Slurp(dir_ / "b" / f)) << f;
}

TEST_F(Reliability, ParetoStopsAtItsTimeBudgetAndExportsTheFront) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = RunArmtune("pareto --set 2 --time-budget 2 --out p", dir_);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_LT(secs, 15.0);  // a default run takes ~45 s here
  EXPECT_NE(Slurp(dir_ / "p" / "pareto.md").find("Stopped by the time budget"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "p" / "front.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "p.interrupted"));
}

TEST_F(Reliability, ReportsAndTablesSayWhatTheyAre) {
  ASSERT_EQ(RunArmtune("tune --set 2 --max-evals 60 --out t1", dir_).status, 0);
  ASSERT_EQ(RunArmtune("tune --set 2 --max-evals 80 --out t2", dir_).status, 0);
  const auto r = RunArmtune("compare --set 2 --tuned t1/report.json --tuned t2/report.json --scenarios nominal --out c", dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("pid-smc (tuned) #2"), std::string::npos) << r.out;  // two reports, two labels
  for (const char* col : {"iae [rad s]", "itae [rad s^2]", "ise [rad^2 s]", "peak_torque [N m]"})
    EXPECT_NE(r.out.find(col), std::string::npos) << col;
}

}  // namespace
