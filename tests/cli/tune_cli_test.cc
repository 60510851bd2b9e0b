// armtune tune / verify as a user runs them.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "support/run_cli.h"
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

using Result = armtune::testing::CliResult;
using armtune::testing::RunArmtune;
using armtune::testing::Slurp;

class TuneCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // ctest runs each test in its own process, possibly at once: one folder per process.
    dir_ = fs::temp_directory_path() / ("armtune_tune_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // One small tuning run shared by the tests (set 2, PID-SMC, 300 evaluations).
    first_ = RunArmtune("tune --set 2 --max-evals 300 --seed 3 --threads 2 --out a --json", dir_);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path dir_;
  static Result first_;
};
fs::path TuneCli::dir_;
Result TuneCli::first_;

TEST_F(TuneCli, JsonHasTheReportObjectAndFilesAreWritten) {
  ASSERT_EQ(first_.status, 0) << first_.err;
  const auto j = nlohmann::json::parse(first_.out);
  for (const char* k : {"gains", "metrics", "problem", "optimizer", "seed", "evaluations", "stop_reason", "libraries"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_TRUE(j["gains"].contains("paper") && j["gains"].contains("tuned"));
  EXPECT_TRUE(j["metrics"]["tuned"].contains("settling_time"));
  EXPECT_EQ(j["problem"]["sha256"].get<std::string>().size(), 64u);
  for (const char* f : {"report.json", "report.md", "history.csv", "timing.json", "trajectory-tuned.csv",
                        "trajectory-paper.csv", "response.gp", "convergence.gp"})
    EXPECT_TRUE(fs::exists(dir_ / "a" / f)) << f;
  EXPECT_NE(first_.err.find("evals/s"), std::string::npos);  // progress went to stderr
}

TEST_F(TuneCli, SameSeedAndAnyThreadCountGiveAByteIdenticalReport) {
  ASSERT_EQ(RunArmtune("tune --set 2 --max-evals 300 --seed 3 --threads 1 --out b", dir_).status, 0);
  EXPECT_EQ(Slurp(dir_ / "a" / "report.json"), Slurp(dir_ / "b" / "report.json"));
  EXPECT_EQ(Slurp(dir_ / "a" / "history.csv"), Slurp(dir_ / "b" / "history.csv"));
}

TEST_F(TuneCli, VerifyPassesOnTheReportAndFailsNamingAnEditedMetric) {
  EXPECT_EQ(RunArmtune("verify a/report.json", dir_).status, 0);
  auto j = nlohmann::json::parse(Slurp(dir_ / "a" / "report.json"));
  j["metrics"]["tuned"]["chattering_tv"] = j["metrics"]["tuned"]["chattering_tv"].get<double>() * (1 + 1e-8);
  std::ofstream(dir_ / "edited.json") << j.dump(2);
  const Result r = RunArmtune("verify edited.json", dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("metrics.tuned.chattering_tv"), std::string::npos) << r.out;

  auto k = nlohmann::json::parse(Slurp(dir_ / "a" / "report.json"));
  std::string text = k["problem"]["text"];
  text.replace(text.find("m = [5.0, 5.0]"), 14, "m = [5.1, 5.0]");
  k["problem"]["text"] = text;
  std::ofstream(dir_ / "edited_problem.json") << k.dump(2);
  const Result p = RunArmtune("verify edited_problem.json", dir_);
  EXPECT_EQ(p.status, 1);
  EXPECT_NE(p.out.find("problem.sha256"), std::string::npos) << p.out;
}

TEST_F(TuneCli, VerifyRejectsWhatIsNotATuningReport) {
  std::ofstream(dir_ / "broken.json") << "{\"command\": \"tune\", ";
  std::ofstream(dir_ / "other.json") << "{\"controller\": \"pid\"}";
  for (const char* f : {"missing.json", "broken.json", "other.json"}) {
    const Result r = RunArmtune(std::string("verify ") + f, dir_);
    EXPECT_EQ(r.status, 2) << f << r.err;
    EXPECT_NE(r.err.find(f), std::string::npos) << r.err;
  }
}

TEST_F(TuneCli, SimulateReadsTheTunedGainsOfAReport) {
  const Result r = RunArmtune("simulate --set 2 --gains a/report.json --json --out s", dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto sim = nlohmann::json::parse(r.out);
  const auto rep = nlohmann::json::parse(Slurp(dir_ / "a" / "report.json"));
  EXPECT_EQ(sim["gains"], rep["gains"]["tuned"]);
  EXPECT_EQ(sim["metrics"]["ise"], rep["metrics"]["tuned"]["ise"]);
}

TEST_F(TuneCli, BadTuneFlagsExitTwo) {
  for (const std::string args : {"tune --set 2 --optimizer nlopt:GN_MAGIC", "tune --set 2 --optimizer optuna",
                                 "tune --set 2 --controller lqr", "tune --set 2 --threads 0"}) {
    const Result r = RunArmtune(args, dir_);
    EXPECT_EQ(r.status, 2) << args << r.err;
  }
}

TEST(CommittedReports, EveryCommittedTuningReportVerifies) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(ARMTUNE_SOURCE_DIR) / "results")) {
    if (e.path().filename() != "report.json") continue;
    const Result r = RunArmtune("verify '" + e.path().string() + "'", fs::temp_directory_path());
    EXPECT_EQ(r.status, 0) << e.path() << "\n" << r.out << r.err;
    ++n;
  }
  RecordProperty("reports_verified", n);
}

}  // namespace

namespace {

TEST(CompareCli, NominalNumbersEqualSimulateForTheSameGains) {
  const fs::path dir = fs::temp_directory_path() / ("armtune_compare_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string src = ARMTUNE_SOURCE_DIR;
  const std::string report = src + "/results/set2/tune-pid-smc/report.json";
  const Result c = RunArmtune("compare --problem '" + src + "/problems/set2.toml' --tuned '" + report +
                                  "' --scenarios nominal,mismatch --json --out cmp",
                              dir);
  ASSERT_EQ(c.status, 0) << c.err;
  const auto j = nlohmann::json::parse(c.out);
  const auto& nominal = j["scenarios"][0];
  ASSERT_EQ(nominal["name"], "nominal");
  const std::pair<std::string, std::string> runs[] = {
      {"--controller pid", "pid (paper)"},
      {"--controller pid-smc", "pid-smc (paper)"},
      {"--controller pid-smc --gains '" + report + "'", "pid-smc (tuned)"}};
  for (const auto& [flags, label] : runs) {
    const Result s = RunArmtune("simulate --problem '" + src + "/problems/set2.toml' " + flags + " --json --out sim", dir);
    ASSERT_EQ(s.status, 0) << s.err;
    const auto sj = nlohmann::json::parse(s.out);
    bool found = false;
    for (const auto& row : nominal["results"])
      if (row["row"] == label) {
        EXPECT_EQ(row["metrics"], sj["metrics"]) << label;  // every key, every joint, exactly
        found = true;
      }
    EXPECT_TRUE(found) << label;
  }
  for (const char* f : {"compare.json", "compare.md", "compare.csv", "response.gp", "montecarlo.csv", "montecarlo.gp"})
    EXPECT_TRUE(fs::exists(dir / "cmp" / f)) << f;
  fs::remove_all(dir);
}

TEST(CompareCli, BadTunedReportsExitTwo) {
  const fs::path dir = fs::temp_directory_path() / ("armtune_compare_bad_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string src = ARMTUNE_SOURCE_DIR;
  std::ofstream(dir / "corrupt.json") << "{\"command\": \"tune\", \"gains\": ";
  std::ofstream(dir / "simulate.json") << "[{\"controller\": \"pid\"}]";
  const std::pair<std::string, std::string> cases[] = {
      {"missing.json", "missing.json"},
      {"corrupt.json", "corrupt.json"},
      {"simulate.json", "not a tuning report"},
      {"'" + src + "/results/set1/tune-pid/report.json'", "another problem"},
  };
  for (const auto& [file, mention] : cases) {
    const Result r = RunArmtune("compare --problem '" + src + "/problems/set2.toml' --tuned " + file + " --out out", dir);
    EXPECT_EQ(r.status, 2) << file << r.err;
    EXPECT_NE(r.err.find(mention), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out")) << file;
  }
  const Result s = RunArmtune("compare --problem '" + src + "/problems/set2.toml' --scenarios nominal,earthquake", dir);
  EXPECT_EQ(s.status, 2);
  EXPECT_NE(s.err.find("earthquake"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace

namespace {

TEST(ParetoCli, WritesTheFrontAndItsPointsResimulate) {
  const fs::path dir = fs::temp_directory_path() / ("armtune_pareto_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string src = ARMTUNE_SOURCE_DIR;
  const Result r = RunArmtune("pareto --problem '" + src + "/problems/set2.toml' --pop 16 --gens 4 --no-check --out p", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("pareto gen 4/4"), std::string::npos);  // progress per generation on stderr
  for (const char* f : {"front.json", "front.csv", "pareto.md", "front.gp", "hypervolume.csv"})
    EXPECT_TRUE(fs::exists(dir / "p" / f)) << f;
  const auto j = nlohmann::json::parse(Slurp(dir / "p" / "front.json"));
  ASSERT_FALSE(j["front"].empty());
  EXPECT_EQ(j["reference_point"].size(), 2u);
  const auto& pt = j["front"][0];
  std::ofstream(dir / "g.json") << pt["gains"].dump();
  const Result s = RunArmtune("simulate --problem '" + src + "/problems/set2.toml' --gains g.json --json --out s", dir);
  ASSERT_EQ(s.status, 0) << s.err;
  const auto sj = nlohmann::json::parse(s.out);
  EXPECT_EQ(sj["metrics"]["ise"], pt["objectives"]["ise"]);
  EXPECT_EQ(sj["metrics"]["peak_torque"], pt["objectives"]["peak_torque"]);
  for (const std::string bad : {"--objectives ise", "--objectives ise,speed", "--algorithm sa", "--pop 18"}) {
    const Result b = RunArmtune("pareto --problem '" + src + "/problems/set2.toml' " + bad + " --gens 1 --out q", dir);
    EXPECT_EQ(b.status, 2) << bad << b.err;
  }
  fs::remove_all(dir);
}

}  // namespace
