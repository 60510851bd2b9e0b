// Runs the armtune binary as a user would: bad input must exit 2 with one
// message naming the file and key (or flag), and never crash; good input
// must print exactly the JSON object of SPEC section 7.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "problem/problem_file.h"
#include "support/run_cli.h"

namespace {

namespace fs = std::filesystem;

using Result = armtune::testing::CliResult;
using armtune::testing::RunArmtune;
using armtune::testing::Slurp;

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("armtune_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

const char* kGood = R"(name = "good"
[robot]
m = [5.0, 5.0]
l = [0.34, 0.34]
[task]
q0 = ["pi", "pi/2"]
qf = ["pi/2", "pi"]
duration = 2.0
[gains.pid]
kp = [30, 32]
kd = [12, 22]
ki = [20, 30]
[gains.pid-smc]
kp = [30, 32]
kd = [12, 22]
ki = [20, 30]
k_sal = 5.0
sigma = 0.3
)";

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

struct BadFile {
  const char* name;
  std::string text;
  const char* must_mention;  // the key (and, implicitly, the file name)
};

TEST_F(Cli, MalformedProblemFilesExitTwoNamingFileAndKey) {
  const std::string g = kGood;
  const BadFile cases[] = {
      {"unknown_key", Replace(g, "duration = 2.0", "duration = 2.0\nhorizon = 3"), "horizon"},
      {"misspelled_key", Replace(g, "l = [0.34, 0.34]", "len = [0.34, 0.34]"), "len"},
      {"negative_mass", Replace(g, "m = [5.0, 5.0]", "m = [-5.0, 5.0]"), "m"},
      {"zero_length", Replace(g, "l = [0.34, 0.34]", "l = [0.34, 0]"), "l"},
      {"wrong_length", Replace(g, "m = [5.0, 5.0]", "m = [5.0, 5.0, 5.0]"), "m"},
      {"wrong_type", Replace(g, "duration = 2.0", "duration = \"long\""), "duration"},
      {"sigma_zero", Replace(g, "sigma = 0.3", "sigma = 0.0"), "sigma"},
      {"sigma_above_one", Replace(g, "sigma = 0.3", "sigma = 1.5"), "sigma"},
      {"nan_gain", Replace(g, "kp = [30, 32]", "kp = [nan, 32]"), "kp"},
      {"inf_duration", Replace(g, "duration = 2.0", "duration = inf"), "duration"},
      {"bad_angle", Replace(g, "qf = [\"pi/2\", \"pi\"]", "qf = [\"pi/\", \"pi\"]"), "qf"},
      {"bad_model", Replace(g, "l = [0.34, 0.34]", "l = [0.34, 0.34]\nmodel = \"newton\""), "model"},
      {"missing_task", Replace(g, "[task]", "[tusk]"), "tusk"},
      {"missing_required", Replace(g, "duration = 2.0", ""), "duration"},
      {"syntax_error", Replace(g, "kd = [12, 22]", "kd = [12, 22"), "syntax"},
      {"bad_mode", g + "[simulation]\nmode = \"discrete\"\n", "mode"},
      {"negative_rtol", g + "[simulation]\nrtol = -1e-6\n", "rtol"},
      {"sample_time_too_long", g + "[simulation]\nsample_time = 5.0\n", "sample_time"},
      {"negative_gain", Replace(g, "ki = [20, 30]", "ki = [-20, 30]"), "ki"},
      {"bad_torque_limit", g + "[actuators]\ntorque_limit = [0, 10]\n", "torque_limit"},
  };
  for (const BadFile& c : cases) {
    const fs::path file = Write(std::string(c.name) + ".toml", c.text);
    const Result r = RunArmtune("simulate --problem " + file.string() + " --out out", dir_);
    EXPECT_EQ(r.status, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(file.string()), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.must_mention), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(r.out, "") << c.name;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << c.name << ": nothing is written on bad input";
  }
}

TEST_F(Cli, BadFlagsAndGainsFilesExitTwo) {
  const fs::path good = Write("good.toml", kGood);
  const std::string p = "simulate --problem " + good.string();
  Write("bad.json", "{\"kp\": [1, 2], ");
  Write("wrong_keys.json", R"({"kp":[1,2],"kd":[1,2],"ki":[1,2],"k_sal":5,"sigma":0.3,"gain":1})");
  Write("short.json", R"({"kp":[1],"kd":[1,2],"ki":[1,2]})");
  Write("neg.json", R"({"kp":[1,2],"kd":[1,2],"ki":[1,2],"k_sal":5,"sigma":2})");
  const std::pair<std::string, const char*> cases[] = {
      {"simulate", "--set"},
      {"simulate --set 9", "set9.toml"},
      {"simulate --set 2 --problem x.toml", "--problem"},
      {"simulate --problem nowhere.toml", "nowhere.toml"},
      {p + " --controller lqr", "--controller"},
      {p + " --mode discrete", "--mode"},
      {p + " --model newton", "--model"},
      {p + " --rtol 2", "--rtol"},
      {p + " --gains missing.json", "missing.json"},
      {p + " --gains bad.json", "bad.json"},
      {p + " --gains wrong_keys.json", "gain"},
      {p + " --controller pid --gains short.json", "kp"},
      {p + " --gains neg.json", "sigma"},
      {"simulate --set 2 --bogus", "--bogus"},
      {"frobnicate", "frobnicate"},
  };
  for (const auto& [args, mention] : cases) {
    const Result r = RunArmtune(args, dir_);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(mention), std::string::npos) << args << ": " << r.err;
  }
}

TEST_F(Cli, SimulateJsonIsExactlyTheSpecObject) {
  const fs::path good = Write("good.toml", kGood);
  const Result r = RunArmtune("simulate --problem " + good.string() + " --json --out out", dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // stdout holds only the object
  std::set<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.insert(k);
  EXPECT_EQ(keys, (std::set<std::string>{"problem", "controller", "model", "mode", "gains", "metrics",
                                          "rhs_evals", "diverged", "status"}));
  EXPECT_EQ(j["status"], "completed");
  EXPECT_EQ(j["controller"], "pid-smc");
  EXPECT_EQ(j["model"], "lagrange");
  EXPECT_EQ(j["diverged"], false);
  for (const char* m : {"ise", "ise_per_joint", "iae", "itae", "settling_time", "settling_time_per_joint",
                        "overshoot_pct", "overshoot_pct_per_joint", "peak_torque", "peak_torque_per_joint",
                        "chattering_tv", "control_energy", "max_error", "rms_error"})
    EXPECT_TRUE(j["metrics"].contains(m)) << m;
  EXPECT_EQ(j["metrics"].size(), 14u);
  EXPECT_TRUE(j["metrics"]["settling_time"].is_null());  // 2 s is too short to settle: null
  for (const char* f : {"trajectory-pid.csv", "trajectory-pid-smc.csv", "metrics.json", "response.gp",
                        "problem.resolved.toml"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  std::ifstream csv(dir_ / "out" / "trajectory-pid-smc.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,x1,x2,q1,q2,dq1,dq2,tau1,tau2,e1,e2,qd1,qd2");
}

TEST_F(Cli, GainsFileOverridesTheReferenceGains) {
  const fs::path good = Write("good.toml", kGood);
  Write("gains.json", R"({"kp":[60,64],"kd":[24,44],"ki":[20,30],"k_sal":5,"sigma":0.3})");
  const Result a = RunArmtune("simulate --problem " + good.string() + " --json --out o1", dir_);
  const Result b = RunArmtune("simulate --problem " + good.string() + " --gains gains.json --json --out o2", dir_);
  ASSERT_EQ(a.status, 0);
  ASSERT_EQ(b.status, 0) << b.err;
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_EQ(jb["gains"]["kp"][0], 60.0);
  EXPECT_NE(ja["metrics"]["ise"], jb["metrics"]["ise"]);
}

TEST_F(Cli, ReportFilesAreReplacedAtomically) {
  const fs::path good = Write("good.toml", kGood);
  ASSERT_EQ(RunArmtune("simulate --problem " + good.string() + " --out out", dir_).status, 0);
  for (const auto& entry : fs::directory_iterator(dir_ / "out"))
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
}

}  // namespace

namespace armtune {
namespace {

using testing::RunArmtune;

// `pareto --help` states the defaults a problem without a [pareto] section
// runs with: the values of ParetoSpec{}, not numbers written into the text.
TEST(CliHelp, ParetoHelpStatesTheRealDefaults) {
  const auto help = RunArmtune("pareto --help", std::filesystem::temp_directory_path());
  ASSERT_EQ(help.status, 0) << help.err;
  const ParetoSpec d;
  std::vector<std::string> objectives;
  for (MetricKey k : d.objectives) objectives.emplace_back(ToString(k));
  // CLI11 wraps nothing inside a description, so each default is one run of text.
  for (const std::string& expected :
       {fmt::format("(default: [pareto] objectives, {})", fmt::join(objectives, ",")),
        fmt::format("(default: [pareto] algorithm, {})", ToString(d.algorithm)),
        fmt::format("(default: [pareto] pop, {})", d.pop), fmt::format("(default: [pareto] gens, {})", d.gens),
        fmt::format("(default: [pareto] seed, {})", d.seed)})
    EXPECT_NE(help.out.find(expected), std::string::npos) << "missing '" << expected << "' in\n" << help.out;
  // And a problem without [pareto] has those values.
  const ProblemSpec set2 = LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set2.toml");
  EXPECT_EQ(set2.pareto, d);
}

}  // namespace
// A run that only used up its right-hand-side budget is reported as such:
// "status": "budget_exceeded" and "diverged": false (SPEC's "diverged"
// stays for a run whose state left its bounds).
TEST(SimulateJson, ARunThatHitsItsBudgetIsNotCalledDiverged) {
  const fs::path dir = fs::temp_directory_path() / ("armtune_budget_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::string text = armtune::testing::Slurp(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set2.toml");
  text.replace(text.find("[simulation]"), 12, "[simulation]\nmax_rhs_evals = 100");
  std::ofstream(dir / "b.toml") << text;
  const auto r = armtune::testing::RunArmtune("simulate --problem b.toml --json --no-figures --out o", dir);
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r.out << r.err;
  EXPECT_EQ(j["status"], "budget_exceeded");
  EXPECT_EQ(j["diverged"], false);
  EXPECT_TRUE(j["metrics"].is_null());
  fs::remove_all(dir);
}

}  // namespace armtune
