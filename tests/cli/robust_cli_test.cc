// armtune tune --robust as a user runs it: thread independence, verify,
// compare on the robust report, and bad [tuning.robust] keys.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_cli.h"

namespace {

namespace fs = std::filesystem;
using armtune::testing::RunArmtune;
using armtune::testing::Slurp;

class RobustCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("armtune_robust_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ifstream in(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set2.toml");
    std::string text((std::istreambuf_iterator<char>(in)), {});
    // Small enough for a test: 4 training plants, 30 validation plants; compare's
    // mismatch uses the same seed and count, so it must reproduce the validation.
    text += "\n[tuning.robust]\ndraws = 4\nvalidate_draws = 30\nseed = 5\n"
            "[compare]\nscenarios = [\"mismatch\"]\ndraws = 30\nseed = 5\n";
    std::ofstream(dir_ / "p.toml") << text;
    first_ = RunArmtune("tune --problem p.toml --robust --max-evals 150 --threads 2 --out a", dir_);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static nlohmann::json Report(const std::string& d) { return nlohmann::json::parse(Slurp(dir_ / d / "report.json")); }
  static fs::path dir_;
  static armtune::testing::CliResult first_;
};
fs::path RobustCli::dir_;
armtune::testing::CliResult RobustCli::first_;

TEST_F(RobustCli, WritesTheRobustBlockAndFigure) {
  ASSERT_EQ(first_.status, 0) << first_.err;
  const auto j = Report("a");
  ASSERT_TRUE(j.contains("robust"));
  EXPECT_EQ(j["robust"]["training"]["runs"], 5);
  EXPECT_EQ(j["robust"]["validation"]["tuned"]["runs"], 30);
  for (const char* stat : {"median", "p95", "worst"}) EXPECT_TRUE(j["robust"]["validation"]["paper"][stat].contains("ise"));
  EXPECT_TRUE(fs::exists(dir_ / "a" / "robust.csv"));
  EXPECT_NE(Slurp(dir_ / "a" / "report.md").find("Robustness"), std::string::npos);
  EXPECT_NE(first_.out.find("validation on 30 unseen plants"), std::string::npos) << first_.out;
}

TEST_F(RobustCli, OneAndTwoThreadsGiveAByteIdenticalReport) {
  ASSERT_EQ(RunArmtune("tune --problem p.toml --robust --max-evals 150 --threads 1 --out b", dir_).status, 0);
  EXPECT_EQ(Slurp(dir_ / "a" / "report.json"), Slurp(dir_ / "b" / "report.json"));
}

TEST_F(RobustCli, VerifyRechecksTheValidationAndCatchesAnEditedNumber) {
  EXPECT_EQ(RunArmtune("verify a/report.json", dir_).status, 0);
  auto j = Report("a");
  j["robust"]["validation"]["tuned"]["p95"]["ise"] = j["robust"]["validation"]["tuned"]["p95"]["ise"].get<double>() * 1.001;
  std::ofstream(dir_ / "edited.json") << j.dump(2);
  const auto r = RunArmtune("verify edited.json", dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("robust.validation.tuned.p95.ise"), std::string::npos) << r.out;
}

TEST_F(RobustCli, ComparesMismatchScenarioReproducesTheValidation) {
  const auto r = RunArmtune("compare --problem p.toml --tuned a/report.json --out c --json", dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto c = nlohmann::json::parse(r.out);
  const auto& rows = c["scenarios"][0]["results"];
  ASSERT_EQ(rows.size(), 3u);  // pid (paper), pid-smc (paper), pid-smc (robust)
  EXPECT_EQ(rows[2]["row"], "pid-smc (robust)");
  const auto v = Report("a")["robust"]["validation"];
  for (const char* stat : {"median", "p95", "worst"})
    for (const char* key : {"ise", "peak_torque", "chattering_tv", "settling_time"}) {
      EXPECT_EQ(rows[2][stat][key], v["tuned"][stat][key]) << stat << " " << key;
      EXPECT_EQ(rows[1][stat][key], v["paper"][stat][key]) << stat << " " << key;
    }
  EXPECT_EQ(rows[2]["settled_share"], v["tuned"]["settled_share"]);
}

TEST_F(RobustCli, BadRobustKeysExitTwoNamingTheKey) {
  std::ifstream in(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set2.toml");
  const std::string base((std::istreambuf_iterator<char>(in)), {});
  const std::pair<std::string, std::string> cases[] = {
      {"draws = -1", "draws"},          {"aggregate = \"median\"", "aggregate"}, {"alpha = 1.0", "alpha"},
      {"validate_draws = 0", "validate_draws"}, {"include_nominal = 1", "include_nominal"},
      {"sample_rates_hz = [0]", "sample_rates_hz"}, {"draw = 3", "draw"},
  };
  for (const auto& [line, key] : cases) {
    std::ofstream(dir_ / "bad.toml") << base << "\n[tuning.robust]\n" << line << "\n";
    const auto r = RunArmtune("tune --problem bad.toml --robust --out bad", dir_);
    EXPECT_EQ(r.status, 2) << line << ": " << r.err;
    EXPECT_NE(r.err.find("[tuning.robust] " + key), std::string::npos) << line << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "bad")) << line;
  }
  const auto r = RunArmtune("tune --set 2 --robust --optimizer ceres --out bad", dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--robust"), std::string::npos) << r.err;
}

}  // namespace
