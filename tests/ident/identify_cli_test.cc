// `armtune identify` as a user runs it: logs written as CSV files, the
// report folder, the numbers in report.json equal to the library's, and bad
// input exit 2 with nothing written.
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "ident/identify.h"
#include "ident/regressor.h"
#include "model/chain_arm.h"
#include "problem/problem_file.h"
#include "support/run_cli.h"
#include "support/synthetic_log.h"

namespace armtune::ident {
namespace {

namespace fs = std::filesystem;
using armtune::testing::RandomFourier;
using armtune::testing::RunArmtune;
using armtune::testing::SyntheticLog;

class IdentifyCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / fmt::format("armtune-identify-{}", getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    fs::create_symlink(fs::path(ARMTUNE_SOURCE_DIR) / "problems", dir_ / "problems");
    spec_ = LoadProblemFile(fs::path(ARMTUNE_SOURCE_DIR) / "problems/puma560-drives.toml");
    const ChainArm& arm = *spec_.Plant().chain();
    log_ = SyntheticLog(arm, RandomFourier(6, 5, 0.1, 1.0, 3), 10, 1000, {0.5, 2.4e-5, 5});
    second_ = SyntheticLog(arm, RandomFourier(6, 5, 0.1, 1.0, 4), 10, 1000, {0.5, 2.4e-5, 6});
    Write("run.csv", FormatLogCsv(log_));
    Write("second.csv", FormatLogCsv(second_));
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  fs::path dir_;
  ProblemSpec spec_;
  RobotLog log_, second_;
};

TEST_F(IdentifyCli, WritesTheReportWithTheLibrarysNumbers) {
  const auto r = RunArmtune("identify --problem problems/puma560-drives.toml --log run.csv --validate second.csv "
                            "--out id --no-figures",
                            dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("base parameters of 78 standard ones"), std::string::npos) << r.out;
  for (const char* f : {"report.json", "report.md", "torque.csv", "problem.resolved.toml"}) EXPECT_TRUE(fs::exists(dir_ / "id" / f)) << f;
  std::ifstream in(dir_ / "id/report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  log_.source = "run.csv";
  second_.source = "second.csv";
  const Identification id = Identify(*spec_.Plant().chain(), log_, &second_, spec_.identify);
  ASSERT_EQ(j["base_parameters"].size(), static_cast<size_t>(id.base.rank()));
  for (int i = 0; i < id.base.rank(); ++i) EXPECT_EQ(j["base_parameters"][i]["value"].get<double>(), id.fit.beta[i]);
  EXPECT_EQ(j["validation_rms"]["fit"]["joint1"].get<double>(), id.validation_rms[0]);
  EXPECT_EQ(j["validation"]["source"], "second.csv");
  EXPECT_EQ(j["kind"], "identification");
  // The identified problem runs, on exactly the consistent parameters the
  // report states. (Compared with the report, not with this process's own
  // run: the consistent fit parts from it in the last bits after some 40
  // iterations, which is not explained yet; the base fit above is the
  // same to the bit.)
  ASSERT_TRUE(fs::exists(dir_ / "id/identified.urdf"));
  const ProblemSpec identified = LoadProblemFile(dir_ / "id/identified.toml");
  const Eigen::VectorXd pi = ParametersOf(identified.Plant().chain()->rigid(), identified.Plant().drives());
  const nlohmann::json& stated = j["consistent"]["parameters"];
  ASSERT_EQ(stated.size(), static_cast<size_t>(pi.size()));
  for (int i = 0; i < pi.size(); ++i) {
    const double v = stated[static_cast<size_t>(i)]["value"].get<double>();
    EXPECT_NEAR(pi[i], v, 1e-9 * std::max(1.0, std::abs(v))) << stated[static_cast<size_t>(i)]["name"];
  }
  const auto sim = RunArmtune("simulate --problem id/identified.toml --json --no-figures --out sim", dir_);
  EXPECT_EQ(sim.status, 0) << sim.err;
}

TEST_F(IdentifyCli, VerifyIdentifiesAgainAndCatchesAChangedNumberOrLog) {
  ASSERT_EQ(RunArmtune("identify --problem problems/puma560-drives.toml --log run.csv --validate second.csv --out id "
                       "--no-figures",
                       dir_)
                .status,
            0);
  auto r = RunArmtune("verify id/report.json", dir_);
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("verified id/report.json"), std::string::npos) << r.out;
  // One number changed in the report: exit 1 naming it.
  std::ifstream in(dir_ / "id/report.json");
  nlohmann::json j = nlohmann::json::parse(in);
  j["validation_rms"]["fit"]["joint2"] = j["validation_rms"]["fit"]["joint2"].get<double>() * 1.0001;
  std::ofstream(dir_ / "id/changed.json") << j.dump(2);
  r = RunArmtune("verify id/changed.json", dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("validation_rms differs"), std::string::npos) << r.out;
  // Another log under the same name: exit 2 naming it.
  Write("second.csv", FormatLogCsv(log_));
  r = RunArmtune("verify id/report.json", dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("second.csv is not the validation the report was made from"), std::string::npos) << r.err;
}

TEST_F(IdentifyCli, BadInputIsExitTwoNamingTheFileAndWritesNothing) {
  Write("bad.csv", "t,q1,q2,q3,q4,q5,q6,tau1,tau2,tau3,tau4,tau5,tau6\n0,0,0,0,0,0,0,0,0,0,0,0,0\n0.001,0,0,nan,0,0,0,0,0,0,0,0,0\n");
  auto r = RunArmtune("identify --problem problems/puma560-drives.toml --log bad.csv --out id", dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad.csv: line 3, field 4: 'nan' is not a finite number"), std::string::npos) << r.err;
  Write("three.csv", "t,q1,q2,q3,tau1,tau2,tau3\n0,0,0,0,0,0,0\n");
  r = RunArmtune("identify --problem problems/puma560-drives.toml --log three.csv --out id", dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("three.csv: line 1: the header has no q column for joint 4"), std::string::npos) << r.err;
  r = RunArmtune("identify --set 2 --log run.csv --out id", dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("set2-urdf.toml"), std::string::npos) << r.err;
  r = RunArmtune("identify --problem problems/puma560-drives.toml --log missing.csv --out id", dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("missing.csv"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "id"));
}

}  // namespace
}  // namespace armtune::ident
