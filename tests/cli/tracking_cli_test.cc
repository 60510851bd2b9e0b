// Every command on the shipped tracking problems (SPEC section 9), as a user
// runs them: simulate, tune, verify, compare and pareto, with small budgets.
#include <unistd.h>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_cli.h"

namespace {

namespace fs = std::filesystem;
using armtune::testing::RunArmtune;
using armtune::testing::Slurp;

class TrackingCli : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / (std::string("armtune_tracking_cli_") + GetParam() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    problem_ = std::string(ARMTUNE_SOURCE_DIR) + "/problems/" + GetParam() + ".toml";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string problem_;
};

TEST_P(TrackingCli, EveryCommandRunsAndReportsTheTrackingMetrics) {
  const bool sine = std::string(GetParam()) == "set2-sine";
  const auto sim = RunArmtune("simulate --problem " + problem_ + " --json --out s", dir_);
  ASSERT_EQ(sim.status, 0) << sim.err;
  const auto sj = nlohmann::json::parse(sim.out);
  EXPECT_GT(sj["metrics"]["rms_error"].get<double>(), 0.0);
  EXPECT_EQ(sj["metrics"]["overshoot_pct"].is_null(), sine);
  // The figure draws the reference next to the joint angles.
  EXPECT_NE(Slurp(dir_ / "s" / "response.gp").find("reference q_d"), std::string::npos);

  const auto tune = RunArmtune("tune --problem " + problem_ + " --controller pid --max-evals 60 --threads 2 --out t --json", dir_);
  ASSERT_EQ(tune.status, 0) << tune.err;
  const auto tj = nlohmann::json::parse(tune.out);
  EXPECT_LE(tj["metrics"]["tuned"]["ise"].get<double>(), tj["metrics"]["paper"]["ise"].get<double>());
  EXPECT_TRUE(tj["metrics"]["tuned"].contains("max_error"));
  const auto ver = RunArmtune("verify t/report.json", dir_);
  EXPECT_EQ(ver.status, 0) << ver.out << ver.err;

  const auto cmp = RunArmtune("compare --problem " + problem_ + " --tuned t/report.json --scenarios nominal --out c", dir_);
  ASSERT_EQ(cmp.status, 0) << cmp.err;
  const std::string md = Slurp(dir_ / "c" / "compare.md");
  EXPECT_NE(md.find("rms_error"), std::string::npos);
  EXPECT_EQ(md.find("settling_time") == std::string::npos, sine) << md;

  const auto par = RunArmtune("pareto --problem " + problem_ + " --controller pid --pop 8 --gens 2 --no-check --out p", dir_);
  ASSERT_EQ(par.status, 0) << par.err;
  EXPECT_TRUE(fs::exists(dir_ / "p" / "front.csv"));
}

INSTANTIATE_TEST_SUITE_P(Shipped, TrackingCli, ::testing::Values("set2-quintic", "set2-sine", "set2-waypoints"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

TEST(TrackingCliInput, ObjectivesWithoutMeaningForASineExitTwo) {
  const fs::path dir = fs::temp_directory_path();
  const auto r = RunArmtune("pareto --problem " + std::string(ARMTUNE_SOURCE_DIR) +
                                "/problems/set2-sine.toml --objectives ise,settling_time --out /nonexistent/x",
                            dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--objectives: settling_time has no meaning with reference = \"sine\""), std::string::npos) << r.err;
}

}  // namespace
