// The closed-loop replay of identification (runs/replay.h) as a user runs
// it: a PUMA 560 with its drives tracks a path under PID in armtune's own
// simulation, its log states that run (the commanded positions, the
// controller, the gains), and `armtune identify` replays it. The check is
// independent of the replay's code: the model that made the log must
// reproduce it to the encoder's and the spline's accuracy, and a model with
// wrong drive inertias must not.
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/random.h"
#include "ident/robot_log.h"
#include "model/chain_arm.h"
#include "problem/problem_file.h"
#include "support/run_cli.h"
#include "support/scratch_dir.h"
#include "support/synthetic_log.h"

namespace armtune::ident {
namespace {

namespace fs = std::filesystem;
using armtune::testing::RandomFourier;
using armtune::testing::RunArmtune;
using armtune::testing::ScratchDir;
using armtune::testing::SyntheticLog;

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// puma560-drives.toml found from `dir`, its [task] replaced by `task` and
// its armature scaled by `armature_scale`.
std::string Problem(const std::string& task, double armature_scale) {
  std::string t = ReadText(fs::path(ARMTUNE_SOURCE_DIR) / "problems/puma560-drives.toml");
  t.replace(t.find("urdf = \"arms/"), 13, "urdf = \"problems/arms/");
  const size_t a = t.find("[task]"), b = t.find("\n[", a);
  t.replace(a, b - a, task);
  const size_t arm = t.find("armature = ["), end = t.find(']', arm);
  std::vector<double> v;
  std::stringstream in(t.substr(arm + 12, end - arm - 12));
  for (std::string f; std::getline(in, f, ',');) v.push_back(std::stod(f) * armature_scale);
  t.replace(arm, end + 1 - arm, fmt::format("armature = [{:.17g}]", fmt::join(v, ", ")));
  return t;
}

class Replay : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_symlink(fs::path(ARMTUNE_SOURCE_DIR) / "problems", dir_ / "problems");
    // The path the arm tracks: a smooth random one at 1 kHz, from rest.
    const FourierTrajectory path = RandomFourier(6, 5, 0.1, 0.5, 7);
    std::string csv = "t,q1,q2,q3,q4,q5,q6\n";
    for (int i = 0; i <= 10000; ++i) {
      JVec q(6), dq(6), ddq(6);
      path.At(i * 1e-3, q.data(), dq.data(), ddq.data());
      csv += fmt::format("{:.17g},{:.17g}\n", i * 1e-3, fmt::join(q, ","));
      if (i == 0) q0_ = q;
    }
    Write("path.csv", csv);
    Write("truth.toml", Problem(fmt::format("[task]\nreference = \"csv\"\nfile = \"path.csv\"\nq0 = [{:.17g}]\n"
                                            "duration = 10.0\n",
                                            fmt::join(q0_, ", ")),
                                1.0));
    Write("wrong.toml", Problem("[task]\nq0 = [0, 0, 0, 0, 0, 0]\nqf = [0, 0, 0, 0, 0, 1]\nduration = 10.0\n", 1.5));
    // The fit's log: the true arm on an exciting trajectory (open loop).
    const ProblemSpec truth = LoadProblemFile(dir_ / "truth.toml");
    Write("fit.csv", FormatLogCsv(SyntheticLog(*truth.Plant().chain(), RandomFourier(6, 5, 0.1, 1.0, 3), 10, 1000,
                                               {0.5, 2.4e-5, 5})));
    // The closed-loop run, logged as a robot would: the encoder's q, the
    // torque with sensor noise, the commanded q, and what ran.
    const auto sim = RunArmtune("simulate --problem truth.toml --controller pid --no-figures --out sim", dir_.path());
    ASSERT_EQ(sim.status, 0) << sim.err;
    std::ifstream traj(dir_ / "sim/trajectory-pid.csv");
    std::string line;
    std::getline(traj, line);  // t, x1..6, q1..6, dq1..6, tau1..6, e1..6, qd1..6
    RobotLog log;
    log.joints = truth.joint_names();
    std::vector<std::vector<double>> rows;
    while (std::getline(traj, line)) {
      std::vector<double> r;
      std::stringstream in(line);
      for (std::string f; std::getline(in, f, ',');) r.push_back(std::stod(f));
      rows.push_back(r);
    }
    const long n = static_cast<long>(rows.size());
    log.t.resize(n), log.q.resize(n, 6), log.tau.resize(n, 6), log.qref.resize(n, 6);
    for (long i = 0; i < n; ++i) {
      const std::vector<double>& r = rows[static_cast<size_t>(i)];
      log.t[i] = r[0];
      for (int j = 0; j < 6; ++j) {
        log.q(i, j) = 2.4e-5 * std::round(r[static_cast<size_t>(7 + j)] / 2.4e-5);
        log.tau(i, j) = r[static_cast<size_t>(19 + j)] + 0.5 * Gaussian(9, i, j);
        log.qref(i, j) = r[static_cast<size_t>(31 + j)];
      }
    }
    const PidGains& g = *truth.gains.pid;
    log.replay_controller = "pid";
    log.replay_gains = fmt::format(R"({{"kp": [{}], "kd": [{}], "ki": [{}]}})", fmt::join(g.kp, ", "),
                                   fmt::join(g.kd, ", "), fmt::join(g.ki, ", "));
    samples_ = n;
    Write("run.csv", FormatLogCsv(log));
  }
  void Write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  nlohmann::json Identify(const std::string& problem, const std::string& out) {
    const auto r = RunArmtune(fmt::format("identify --problem {} --log fit.csv --validate run.csv --no-figures --out {}",
                                          problem, out),
                              dir_.path());
    EXPECT_EQ(r.status, 0) << r.err;
    std::ifstream in(dir_ / out / "report.json");
    return nlohmann::json::parse(in);
  }
  ScratchDir dir_{"replay"};
  JVec q0_;
  long samples_ = 0;
};

TEST_F(Replay, TheModelThatMadeTheLogReproducesItAndAWrongOneDoesNot) {
  const nlohmann::json j = Identify("truth.toml", "id");
  ASSERT_TRUE(j.contains("replay"));
  const nlohmann::json& r = j["replay"];
  EXPECT_EQ(r["log"], "validation");
  EXPECT_EQ(r["controller"], "pid");
  EXPECT_EQ(r["samples"].get<long>(), samples_);
  EXPECT_TRUE(r["stopped_early"]["identified"].is_null());
  EXPECT_TRUE(r["stopped_early"]["problem_model"].is_null());
  // The problem here is the arm that made the log: the replay differs from
  // the log by the encoder's rounding (2.4e-5 rad steps: RMS 6.9e-6 rad) and
  // the spline through the commanded q at 1 kHz instead of through the path.
  for (auto& [joint, v] : r["q_rms"]["problem_model"].items()) EXPECT_LT(v.get<double>(), 3e-5) << joint;
  // The identified arm, fitted on noisy data, stays near it.
  for (auto& [joint, v] : r["q_rms"]["identified"].items()) EXPECT_LT(v.get<double>(), 1e-3) << joint;

  // A problem whose drives' inertia is 1.5 times the truth: its own model
  // replays the run worse than the arm identified from the true arm's logs,
  // by a factor of about 10 on the first three joints. The wrist's armature
  // is poorly excited by this log, so its identified value stays near the
  // (wrong) prior and it gains less there (about 1.3 times, measured).
  const nlohmann::json w = Identify("wrong.toml", "id-wrong")["replay"];
  for (int j = 1; j <= 6; ++j) {
    const std::string joint = fmt::format("joint{}", j);
    const double fit = w["q_rms"]["identified"][joint].get<double>();
    const double wrong = w["q_rms"]["problem_model"][joint].get<double>();
    EXPECT_LT(fit, 1e-3) << joint;
    EXPECT_GT(wrong, (j <= 3 ? 3 : 1) * fit) << joint << " " << w.dump();
  }
  // verify replays again and gets the same numbers.
  const auto v = RunArmtune("verify id-wrong/report.json", dir_.path());
  EXPECT_EQ(v.status, 0) << v.out << v.err;
}

TEST_F(Replay, GainsThatDoNotReadAreAnInputErrorNamingTheLine) {
  std::string text = ReadText(dir_ / "run.csv");
  text.replace(text.find("\"kd\""), 4, "\"kx\"");
  Write("run.csv", text);
  const auto r = RunArmtune("identify --problem truth.toml --log fit.csv --validate run.csv --no-figures --out id",
                            dir_.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("run.csv: line 2: # replay gains"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "id"));
}

}  // namespace
}  // namespace armtune::ident
