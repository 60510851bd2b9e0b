// armtune export: the files parse as YAML (yaml-cpp, a parser independent
// of the writer), their numbers are the report's tuned gains to the last
// bit, and a report ros2_control's PID cannot reproduce is an input error
// that says why.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "common/error.h"
#include "io/json_file.h"
#include "problem/problem_file.h"
#include "report/export.h"
#include "support/run_cli.h"

namespace armtune {
namespace {

namespace fs = std::filesystem;
using armtune::testing::RunArmtune;

const std::string kSrc = ARMTUNE_SOURCE_DIR;

nlohmann::json Report(const std::string& rel) { return ReadJsonFile(kSrc + "/" + rel, "test"); }

// Where the commands of these tests run: not the source tree, which must
// stay as it is (RunArmtune leaves its stderr.txt in the folder it runs in).
fs::path RunDir() {
  const fs::path d = fs::temp_directory_path() / ("armtune_export_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

TEST(Export, Ros2ControlParametersParseAndCarryTheTunedGains) {
  const std::string rel = "results/puma560-drives/tune-pid/report.json";
  const auto r = RunArmtune("export '" + kSrc + "/" + rel + "' --format ros2_control", RunDir());
  ASSERT_EQ(r.status, 0) << r.err;
  const YAML::Node doc = YAML::Load(r.out);
  const nlohmann::json report = Report(rel);
  const ProblemSpec spec = LoadProblemFile(kSrc + "/problems/puma560-drives.toml");
  EXPECT_EQ(doc["controller_manager"]["ros__parameters"]["update_rate"].as<int>(), 1000);
  EXPECT_EQ(doc["controller_manager"]["ros__parameters"]["pid_controller"]["type"].as<std::string>(),
            "pid_controller/PidController");
  const YAML::Node p = doc["pid_controller"]["ros__parameters"];
  EXPECT_EQ(p["command_interface"].as<std::string>(), "effort");
  EXPECT_EQ(p["reference_and_state_interfaces"].as<std::vector<std::string>>(),
            (std::vector<std::string>{"position", "velocity"}));
  const auto names = p["dof_names"].as<std::vector<std::string>>();
  EXPECT_EQ(names, spec.joint_names());
  const auto& tuned = report["gains"]["tuned"];
  for (size_t i = 0; i < names.size(); ++i) {
    const YAML::Node g = p["gains"][names[i]];
    ASSERT_TRUE(g) << names[i];
    // Exact: the writer prints the shortest digits that read back to the same double.
    EXPECT_EQ(g["p"].as<double>(), tuned["kp"][i].get<double>()) << names[i];
    EXPECT_EQ(g["i"].as<double>(), tuned["ki"][i].get<double>()) << names[i];
    EXPECT_EQ(g["d"].as<double>(), tuned["kd"][i].get<double>()) << names[i];
    EXPECT_EQ(g["u_clamp_max"].as<double>(), (*spec.actuators.torque_limit_Nm)[static_cast<int>(i)]);
    EXPECT_EQ(g["u_clamp_min"].as<double>(), -(*spec.actuators.torque_limit_Nm)[static_cast<int>(i)]);
    EXPECT_TRUE(std::isinf(g["i_clamp_max"].as<double>()));  // no [controller] integral_limit
    EXPECT_EQ(g["antiwindup_strategy"].as<std::string>(), "back_calculation");
    EXPECT_EQ(g["tracking_time_constant"].as<double>(), *spec.controller.tracking_time_constant_s);
    EXPECT_FALSE(g["antiwindup"]) << "the deprecated boolean key";
  }
}

TEST(Export, ArmtuneYamlCarriesAnyTunedGains) {
  const std::string rel = "results/set2/tune-pid-smc/report.json";
  const auto r = RunArmtune("export '" + kSrc + "/" + rel + "' --format yaml", RunDir());
  ASSERT_EQ(r.status, 0) << r.err;
  const YAML::Node g = YAML::Load(r.out)["armtune_gains"];
  EXPECT_EQ(g["format"].as<int>(), 1);
  EXPECT_EQ(g["controller"].as<std::string>(), "pid-smc");
  EXPECT_EQ(g["law"].as<std::string>(), "paper");
  EXPECT_EQ(g["mode"].as<std::string>(), "continuous");
  const nlohmann::json tuned = Report(rel)["gains"]["tuned"];
  for (const char* key : {"kp", "kd", "ki"})
    for (int i = 0; i < 2; ++i) EXPECT_EQ(g["gains"][key][i].as<double>(), tuned[key][i].get<double>()) << key;
  for (const char* key : {"k_sal", "sigma"}) {
    const double v = tuned[key].is_array() ? tuned[key][0].get<double>() : tuned[key].get<double>();
    EXPECT_EQ(g["gains"][key][0].as<double>(), v) << key;
    EXPECT_EQ(g["gains"][key][1].as<double>(), v) << key;
  }
}

TEST(Export, AReportRos2ControlCannotReproduceIsAnInputErrorThatSaysWhy) {
  auto r = RunArmtune("export '" + kSrc + "/results/set2/tune-pid-smc/report.json' --format ros2_control", RunDir());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("its controller is pid-smc"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  r = RunArmtune("export '" + kSrc + "/results/set2/tune-pid/report.json' --format ros2_control", RunDir());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("the paper's law"), std::string::npos) << r.err;
  r = RunArmtune("export '" + kSrc + "/results/set2/tune-pid/report.json' --format csv", RunDir());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("expected ros2_control or yaml"), std::string::npos) << r.err;

  // The rest of the rules, on reports built here: a joint-law PID in
  // continuous mode, with compensation, at a rate that is not whole.
  const std::string base = R"(name = "joint law"
[robot]
m = [5.0, 5.0]
l = [0.34, 0.34]
[task]
q0 = [0.0, 0.0]
qf = [0.5, 0.5]
duration = 2.0
[gains.pid]
kp = [30, 32]
kd = [12, 22]
ki = [20, 30]
[controller]
law = "joint"
)";
  auto expect_reason = [&](const std::string& extra, const std::string& needle) {
    const ProblemSpec spec = ParseProblem(base + extra, "joint.toml");
    const ParsedTuneReport rep{spec, ControllerKind::kPid, *spec.gains.pid, *spec.gains.pid};
    try {
      ExportGains(rep, ExportFormat::kRos2Control, "report.json");
      ADD_FAILURE() << "exported; expected an error naming " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(ExportGains(rep, ExportFormat::kYaml, "report.json"));  // armtune's own YAML takes any
  };
  expect_reason("", "continuous mode");
  expect_reason("compensation = \"gravity\"\n[simulation]\nmode = \"sampled\"\n", "model compensation");
  expect_reason("[simulation]\nmode = \"sampled\"\nsample_time = 0.0015\n", "not 1/n s");
  const ProblemSpec ok = ParseProblem(base + "[simulation]\nmode = \"sampled\"\n", "joint.toml");
  EXPECT_NO_THROW(ExportGains({ok, ControllerKind::kPid, *ok.gains.pid, *ok.gains.pid}, ExportFormat::kRos2Control, "r"));
}

// The committed compare of the PUMA 560 with its drives (results_test.cc
// recomputes it from its rows): with the drive-aware tuned gains the
// torque-limit scenario settles, and so do >= 99% of the mismatched plants.
TEST(RealDrives, TheDriveAwareTunedGainsSettleUnderSaturationAndMismatch) {
  const nlohmann::json c = Report("results/puma560-drives/compare/compare.json");
  bool limit_seen = false, mismatch_seen = false;
  for (const auto& sc : c["scenarios"])
    for (const auto& r : sc["results"]) {
      if (r["row"] != "pid (tuned)") continue;
      if (sc["name"] == "torque-limit") {
        limit_seen = true;
        EXPECT_TRUE(r["ok"].get<bool>());
        EXPECT_TRUE(r["metrics"]["settling_time"].is_number()) << r["metrics"]["settling_time"];
      }
      if (sc["name"] == "mismatch") {
        mismatch_seen = true;
        EXPECT_GE(r["settled_share"].get<double>(), 0.99);
        EXPECT_EQ(r["completed"], r["draws"]);
      }
    }
  EXPECT_TRUE(limit_seen && mismatch_seen);
}

// A bad drive key through the command line: exit 2, the file and key named,
// nothing written.
TEST(RealDrives, ABadDriveKeyIsExitTwoNamingTheKey) {
  const fs::path dir = fs::temp_directory_path() / ("armtune-drives-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string text = armtune::testing::Slurp(kSrc + "/problems/set2.toml");
  text.replace(text.find("model = \"lagrange\""), 19, "friction = [0.5, -1.0]");
  std::ofstream(dir / "bad.toml") << text;
  const auto r = RunArmtune("simulate --problem bad.toml --out out", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad.toml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("friction[2] = -1 must be finite and >= 0"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

TEST(Export, OutReplacesOnlyAFileExportWrote) {
  const fs::path dir = fs::temp_directory_path() / ("armtune-export-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string report = kSrc + "/results/set2/tune-pid-smc/report.json";
  {
    std::ofstream(dir / "mine.yaml") << "my own notes\n";
  }
  auto r = RunArmtune("export '" + report + "' --format yaml --out mine.yaml", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("armtune export did not write it"), std::string::npos) << r.err;
  EXPECT_EQ(armtune::testing::Slurp(dir / "mine.yaml"), "my own notes\n");
  r = RunArmtune("export '" + report + "' --format yaml --out gains.yaml", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string first = armtune::testing::Slurp(dir / "gains.yaml");
  EXPECT_TRUE(YAML::Load(first)["armtune_gains"]);
  r = RunArmtune("export '" + report + "' --format yaml --out gains.yaml", dir);  // its own file: replaced
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(armtune::testing::Slurp(dir / "gains.yaml"), first);
  EXPECT_FALSE(fs::exists(dir / "gains.yaml.armtune-tmp"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace armtune
