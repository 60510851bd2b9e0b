#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include <gtest/gtest.h>

#include "common/error.h"
#include "io/angle_expr.h"
#include "io/toml_archive.h"
#include "problem/problem_file.h"
#include "sim/run_case.h"

namespace armtune {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(AngleExpr, ParsesThePaperStyleForms) {
  std::string err;
  EXPECT_DOUBLE_EQ(*ParseAngleExpr("pi/2", &err), kPi / 2);
  EXPECT_DOUBLE_EQ(*ParseAngleExpr("-pi", &err), -kPi);
  EXPECT_DOUBLE_EQ(*ParseAngleExpr("3*pi/4", &err), 3 * kPi / 4);
  EXPECT_DOUBLE_EQ(*ParseAngleExpr(" (1 + 1/3) * pi ", &err), (1 + 1.0 / 3) * kPi);
  EXPECT_DOUBLE_EQ(*ParseAngleExpr("0.25", &err), 0.25);
  EXPECT_DOUBLE_EQ(*ParseAngleExpr("-2.5e-1*pi", &err), -0.25 * kPi);
  for (const char* bad : {"", "pie", "pi/", "pi/0", "2**pi", "(pi", "pi)", "1e999", "degrees(90)"}) {
    EXPECT_FALSE(ParseAngleExpr(bad, &err).has_value()) << bad;
    EXPECT_FALSE(err.empty()) << bad;
  }
}

TEST(ProblemFile, LoadsTheShippedSetsWithTheirTableValues) {
  const ProblemSpec s2 = LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set2.toml");
  EXPECT_EQ(s2.stem, "set2");
  EXPECT_EQ(s2.robot.m, Vec2(5, 5));
  EXPECT_EQ(s2.robot.l, Vec2(0.34, 0.34));
  EXPECT_DOUBLE_EQ(s2.task.q0[0], kPi);
  EXPECT_DOUBLE_EQ(s2.task.qf[1], kPi);
  ASSERT_TRUE(s2.gains.pid_smc);
  EXPECT_EQ(s2.gains.pid_smc->pid.kd, Vec2(12, 22));
  EXPECT_EQ(s2.gains.pid_smc->k_sal, Vec2(5, 5));
  EXPECT_FALSE(s2.gains.pid_smc->per_joint);
  EXPECT_EQ(s2.sim.mode, SimMode::kContinuous);
  EXPECT_DOUBLE_EQ(s2.sim.rtol, 1e-8);
}

TEST(ProblemFile, DefaultsApplyOnlyToDocumentedKeys) {
  const ProblemSpec s = ParseProblem(R"(name = "minimal"
[robot]
m = [1, 2]
l = [0.5, 0.5]
[task]
q0 = [0, 0]
qf = ["pi/4", 1]
duration = 3
)", "minimal.toml");
  EXPECT_DOUBLE_EQ(s.robot.g, 9.81);
  EXPECT_EQ(s.robot.model, DynamicsModel::kLagrange);
  EXPECT_DOUBLE_EQ(s.sim.rtol, 1e-8);
  EXPECT_DOUBLE_EQ(s.sim.atol, 1e-10);
  EXPECT_DOUBLE_EQ(s.sim.metric_step_s, 1e-3);
  EXPECT_DOUBLE_EQ(s.sim.duration_s, 3.0);
  EXPECT_FALSE(s.gains.pid.has_value());
  EXPECT_THROW(s.PaperGains(ControllerKind::kPid), InputError);
}

// Every key of every section, each set to a value other than its default
// (the test below checks that this holds, key by key).
const char* kAllKeys = R"(name = "every key: O'Brien \"arm\" \\ test"
[robot]
m = [1.5, 2.5]
l = [0.5, 0.75]
g = 9.5
model = "paper-printed"
armature = [0.1, 0.2]
damping = [0.3, 0.4]
friction = [0.5, 0.6]
friction_velocity = 0.02
[task]
q0 = ["pi/3", "-pi/4"]
qf = [0.25, "3*pi/4"]
duration = 4.5
reference = "quintic"
move_time = 1.5
[controller]
feedforward = false
compensation = "full"
law = "joint"
antiwindup = "back_calculation"
tracking_time_constant = 0.07
integral_limit = [10.0, 12.0]
[gains.pid]
kp = [11, 12]
kd = [3, 4]
ki = [5, 6]
[gains.pid-smc]
kp = [21, 22]
kd = [7, 8]
ki = [9, 10]
k_sal = [2, 3]
sigma = [0.4, 0.6]
[simulation]
mode = "sampled"
rtol = 1e-7
atol = 1e-9
sample_time = 0.002
metric_step = 0.0025
max_step = 0.05
max_rhs_evals = 2000000
[nominal]
m = [1.4, 2.4]
l = [0.55, 0.7]
armature = [0.15, 0.25]
damping = [0.35, 0.45]
friction = [0.55, 0.65]
friction_velocity = 0.03
[actuators]
torque_limit = [80, 40]
[uncertainty]
mass_tolerance = 0.1
length_tolerance = 0.15
payload_max = 0.3
friction_tolerance = 0.1
[tuning]
cost = { ise = 0.5, peak_torque = 0.25 }
constraints = { chattering_tv = "1.5x", settling_time = 6.0 }
optimizer = "nlopt:LN_SBPLX"
max_evals = 1234
seed = 7
threads = 3
restarts = 5
log_scale = false
per_joint_smc = true
bound_factor = 4.0
max_rhs_evals_per_candidate = 123456
bounds = { Kp1 = [1.0, 100.0], sigma1 = [0.1, 0.9] }
[tuning.robust]
draws = 8
aggregate = "worst"
alpha = 0.8
include_nominal = false
validate_draws = 50
seed = 3
sample_rates_hz = [250]
[compare]
scenarios = ["nominal", "mismatch"]
sample_rates_hz = [500]
torque_limit = [30, 20]
torque_limit_ratio = 0.7
draws = 17
seed = 9
noise_q = 0.002
noise_dq = 0.03
noise_rate_hz = 400
threads = 2
[pareto]
objectives = ["ise", "chattering_tv", "peak_torque"]
algorithm = "moead"
pop = 30
gens = 12
seed = 11
threads = 2
constraints = { overshoot_pct = "2x" }
ref_factor = 3.0
eps_points = 9
eps_evals = 300
cross_check = false
best_under = { peak_torque = 60.0 }

[identify]
cutoff_hz = 15.0
filter_order = 2
validation_fraction = 0.5
max_relative_std = 0.2
prior_weight = 3.0
min_speed = 0.3
threads = 2

[excitation]
harmonics = 4
base_frequency = 0.2
duration = 10.0
max_velocity = 2.0
max_acceleration = 8.0
rate_hz = 500.0
max_evals = 300
seed = 5
)";

// Leaf key paths of a TOML text ("tuning.cost.ise") with their values as text.
void Flatten(const toml::table& t, const std::string& prefix, std::map<std::string, std::string>* out) {
  for (auto&& [k, v] : t) {
    const std::string path = prefix + std::string(k.str());
    if (v.is_table()) {
      if (v.as_table()->empty()) (*out)[path] = "{}";
      Flatten(*v.as_table(), path + ".", out);
    } else {
      std::ostringstream os;
      v.visit([&](auto&& x) { os << x; });
      (*out)[path] = os.str();
    }
  }
}

TEST(ProblemFile, TheAllKeysFileSetsEveryKeyToANonDefaultValue) {
  const ProblemSpec all = ParseProblem(kAllKeys, "all.toml");
  ProblemConfig defaults;  // with the optional sections present, so that their keys count too
  defaults.gains.pid.emplace();
  defaults.gains.pid_smc.emplace();
  defaults.nominal.emplace();
  std::map<std::string, std::string> a, d;
  Flatten(toml::parse(WriteToml(static_cast<const ProblemConfig&>(all))), "", &a);
  Flatten(toml::parse(WriteToml(defaults)), "", &d);
  // Keys whose value is a table of metric = value are compared whole.
  const std::string maps[] = {"tuning.cost", "tuning.constraints", "tuning.bounds", "pareto.constraints", "pareto.best_under"};
  auto map_of = [&](const std::string& key) -> std::string {
    for (const std::string& m : maps)
      if (key.rfind(m, 0) == 0) return m;
    return {};
  };
  auto whole = [&](std::map<std::string, std::string>& f, const std::string& m) {
    std::string s;
    for (const auto& [k, v] : f)
      if (k.rfind(m, 0) == 0) s += k + "=" + v + ";";
    return s;
  };
  for (const auto& [key, value] : d) {
    if (const std::string m = map_of(key); !m.empty()) {
      EXPECT_NE(whole(a, m), whole(d, m)) << m << " keeps its default value";
      continue;
    }
    if (key == "nominal") continue;  // [nominal]'s keys are all unset by default: an empty table, checked below
    ASSERT_TRUE(a.count(key)) << key << " is not set by the all-keys file";
    EXPECT_NE(a[key], value) << key << " keeps its default value";
  }
  // The keys that are unset (absent) by default are set too.
  for (const char* key : {"task.move_time", "actuators.torque_limit", "compare.torque_limit", "uncertainty.payload_max", "tuning.bounds.Kp1",
                          "pareto.best_under.peak_torque", "pareto.constraints.overshoot_pct", "robot.armature", "robot.damping",
                          "robot.friction", "robot.friction_velocity", "nominal.m", "nominal.l", "nominal.armature", "nominal.friction_velocity",
                          "controller.law", "controller.antiwindup", "controller.tracking_time_constant",
                          "controller.integral_limit", "uncertainty.friction_tolerance"})
    EXPECT_TRUE(a.count(key)) << key;
}

TEST(ProblemFile, ParseDumpParseGivesAnEqualTypedProblem) {
  std::vector<std::pair<std::string, std::string>> files{{"all.toml", kAllKeys}};
  for (const auto& e : std::filesystem::directory_iterator(std::string(ARMTUNE_SOURCE_DIR) + "/problems")) {
    if (e.path().extension() != ".toml") continue;
    std::ifstream in(e.path());
    std::stringstream ss;
    ss << in.rdbuf();
    files.emplace_back(e.path().string(), ss.str());
  }
  ASSERT_GE(files.size(), 4u);
  for (const auto& [name, text] : files) {
    const ProblemSpec a = ParseProblem(text, name);
    // Beside the original, so that a csv reference's file resolves the same way.
    const ProblemSpec b = ParseProblem(DumpResolvedProblem(a), name + ".resolved.toml");
    EXPECT_TRUE(static_cast<const ProblemConfig&>(a) == static_cast<const ProblemConfig&>(b)) << name;
    // The comparison sees a difference in any one section.
    ProblemSpec c = b;
    c.pareto.eps_points += 1;
    EXPECT_FALSE(static_cast<const ProblemConfig&>(a) == static_cast<const ProblemConfig&>(c)) << name;
  }
}

TEST(ProblemFile, ADumpDoublesReadBackBitForBit) {
  ProblemSpec s = ParseProblem(kAllKeys, "all.toml");
  s.task.q0 = Vec2(0.1 + 0.2, std::nextafter(1.0, 2.0));
  s.robot.g = 9.81 * (1 + 1e-15);
  const ProblemSpec b = ParseProblem(DumpResolvedProblem(s), "resolved.toml");
  EXPECT_EQ(b.task.q0[0], s.task.q0[0]);
  EXPECT_EQ(b.task.q0[1], s.task.q0[1]);
  EXPECT_EQ(b.robot.g, s.robot.g);
}

TEST(ProblemFile, BadValuesNameTheirKeyAndLine) {
  const std::string base = kAllKeys;
  const std::pair<std::string, std::string> cases[] = {
      {"threads = 3", "threads = 1e10"},
      {"bound_factor = 4.0", "bound_factor = 0.5"},
      {"optimizer = \"nlopt:LN_SBPLX\"", "optimizer = \"bogus\""},
      {"draws = 17", "draws = 0"},
      {"cost = { ise = 0.5, peak_torque = 0.25 }", "cost = { ise = -1 }"},
      {"constraints = { chattering_tv = \"1.5x\", settling_time = 6.0 }", "constraints = { chattering_tv = \"abcx\" }"},
      {"objectives = [\"ise\", \"chattering_tv\", \"peak_torque\"]", "objectives = [\"ise\", \"ise\"]"},
  };
  for (const auto& [from, to] : cases) {
    std::string text = base;
    text.replace(text.find(from), from.size(), to);
    const std::string key = to.substr(0, to.find(' '));
    try {
      ParseProblem(text, "bad.toml");
      ADD_FAILURE() << to << " was accepted";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(key), std::string::npos) << msg;
      // The line of the key itself.
      const size_t line = static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<long>(text.find(to)), '\n') + 1);
      EXPECT_NE(msg.find("bad.toml:" + std::to_string(line) + ":"), std::string::npos) << msg;
    }
  }
}

TEST(ProblemFile, PerJointSwitchingParameters) {
  const ProblemSpec s = ParseProblem(R"(name = "pj"
[robot]
m = [1, 1]
l = [1, 1]
[task]
q0 = [0, 0]
qf = [1, 1]
duration = 1
[gains.pid-smc]
kp = [1, 1]
kd = [1, 1]
ki = [0, 0]
k_sal = [2, 3]
sigma = 0.5
)", "pj.toml");
  EXPECT_EQ(s.gains.pid_smc->k_sal, Vec2(2, 3));
  EXPECT_EQ(s.gains.pid_smc->sigma, Vec2(0.5, 0.5));
  EXPECT_TRUE(s.gains.pid_smc->per_joint);
}

}  // namespace
}  // namespace armtune

namespace armtune {
namespace {

const char* kTwoLinkBase = R"(name = "nominal defaults"
[robot]
m = [5, 5]
l = [0.34, 0.34]
[task]
q0 = ["pi", "pi/2"]
qf = ["pi/2", "pi"]
duration = 10
[gains.pid]
kp = [30, 32]
kd = [12, 22]
ki = [20, 30]
)";

// [nominal] m and l default to [robot]'s, as docs/problem-files.md says:
// a section that sets one of them (or only drive keys) keeps the other.
TEST(ProblemFile, NominalMassesAndLengthsDefaultToTheRobots) {
  const ProblemSpec only_m = ParseProblem(std::string(kTwoLinkBase) + "[nominal]\nm = [6, 5]\n", "m.toml");
  ASSERT_TRUE(only_m.nominal);
  EXPECT_FALSE(only_m.nominal->l);
  const RunCase c = only_m.Case();
  const ProblemSpec explicit_l =
      ParseProblem(std::string(kTwoLinkBase) + "[nominal]\nm = [6, 5]\nl = [0.34, 0.34]\n", "ml.toml");
  const SimResult a = SimulateCase(c, only_m.PaperGains(ControllerKind::kPid));
  const SimResult b = SimulateCase(explicit_l.Case(), explicit_l.PaperGains(ControllerKind::kPid));
  EXPECT_EQ(a.metrics.ise, b.metrics.ise);
  // and a nominal model that differs from the plant does change the run
  const ProblemSpec same = ParseProblem(kTwoLinkBase, "same.toml");
  EXPECT_NE(a.metrics.ise, SimulateCase(same.Case(), same.PaperGains(ControllerKind::kPid)).metrics.ise);
  const ProblemSpec only_drives = ParseProblem(std::string(kTwoLinkBase) + "[nominal]\narmature = [0.1, 0.1]\n", "d.toml");
  EXPECT_TRUE(only_drives.nominal);
}

TEST(ProblemFile, ARobustOrCompareSampleRateIsBlamedOnItsOwnKey) {
  for (const char* section : {"[tuning.robust]", "[compare]"}) {
    try {
      ParseProblem(std::string(kTwoLinkBase) + section + "\nsample_rates_hz = [0.05]\n", "rates.toml");
      ADD_FAILURE() << section << ": accepted a 20 s sample time over a 10 s task";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("sample_rates_hz"), std::string::npos) << msg;
      EXPECT_EQ(msg.find("[simulation]"), std::string::npos) << msg;
    }
  }
}

}  // namespace
}  // namespace armtune
