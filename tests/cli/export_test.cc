// armtune export: the files parse as YAML (yaml-cpp, a parser independent
// of the writer), their numbers are the report's tuned gains to the last
// bit, and a report ros2_control's PID cannot reproduce is an input error
// that says why.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "common/error.h"
#include "control/factory.h"
#include "io/json_file.h"
#include "model/chain_arm.h"
#include "problem/problem_file.h"
#include "report/export.h"
#include "support/run_cli.h"
#include "support/scratch_dir.h"

namespace armtune {
namespace {

namespace fs = std::filesystem;
using armtune::testing::RunArmtune;

const std::string kSrc = ARMTUNE_SOURCE_DIR;

nlohmann::json Report(const std::string& rel) { return ReadJsonFile(kSrc + "/" + rel, "test"); }

// Where the commands of these tests run: not the source tree, which must
// stay as it is.
fs::path RunDir() {
  static const armtune::testing::ScratchDir dir("export");
  return dir.path();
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
  EXPECT_NE(r.err.find("expected ros2_control or joint_trajectory_controller or yaml"), std::string::npos) << r.err;
  r = RunArmtune("export '" + kSrc + "/results/set2/tune-pid/report.json' --format joint_trajectory_controller", RunDir());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("the joint_trajectory_controller cannot reproduce this report: it tunes the paper's law"),
            std::string::npos)
      << r.err;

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
  auto expect_reason = [&](const std::string& extra, const std::string& needle, const std::string& task = "") {
    std::string text = base;
    text.insert(text.find("duration = 2.0\n"), task);
    const ProblemSpec spec = ParseProblem(text + extra, "joint.toml");
    const ParsedTuneReport rep{spec, ControllerKind::kPid, *spec.gains.pid, *spec.gains.pid};
    for (ExportFormat f : {ExportFormat::kRos2Control, ExportFormat::kJointTrajectoryController}) {
      try {
        ExportGains(rep, f, "report.json");
        ADD_FAILURE() << "exported; expected an error naming " << needle;
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      }
    }
    EXPECT_NO_THROW(ExportGains(rep, ExportFormat::kYaml, "report.json"));  // armtune's own YAML takes any
  };
  expect_reason("", "continuous mode");
  expect_reason("compensation = \"gravity\"\n[simulation]\nmode = \"sampled\"\n", "model compensation");
  expect_reason("[simulation]\nmode = \"sampled\"\nsample_time = 0.0015\n", "not 1/n s");
  expect_reason("[simulation]\nmode = \"sampled\"\n", "acceleration forward",
                "reference = \"quintic\"\nmove_time = 1.0\n");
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

namespace armtune {
namespace {

// --- Exports that mean exactly what they say -------------------------------
//
// Hostile strings (joint names YAML 1.1 takes for booleans or null, names with
// line breaks, tabs, NEL and U+2028, a report path with line breaks) and
// numbers YAML 1.1 takes for strings, each read back by a YAML 1.2 reader
// (yaml-cpp) and a YAML 1.1 reader (PyYAML, as ROS tooling in Python reads
// parameters), which must see exactly the strings and doubles written.

// PyYAML's reading of a YAML file, as JSON: every scalar tagged with its type
// ({"f": repr} for floats, {"s": text} for strings, {"b": ..} booleans,
// {"n": null}); empty when python3 or PyYAML is missing.
nlohmann::json PyYamlRead(const fs::path& file) {
  const fs::path script = file.string() + ".py";
  std::ofstream(script) << "import json, sys, yaml\n"
                           "def t(v):\n"
                           "    if isinstance(v, dict): return {'m': [[t(k), t(x)] for k, x in v.items()]}\n"
                           "    if isinstance(v, list): return {'l': [t(x) for x in v]}\n"
                           "    if isinstance(v, bool): return {'b': v}\n"
                           "    if isinstance(v, float): return {'f': repr(v)}\n"
                           "    if isinstance(v, int): return {'i': v}\n"
                           "    if v is None: return {'n': None}\n"
                           "    if isinstance(v, str): return {'s': v}\n"
                           "    return {'other': str(type(v))}\n"
                           "print(json.dumps(t(yaml.safe_load(open(sys.argv[1], encoding='utf-8')))))\n";
  const fs::path out = file.string() + ".json";
  const std::string cmd = "python3 -c 'import yaml' 2>/dev/null && python3 '" + script.string() + "' '" + file.string() +
                          "' > '" + out.string() + "'";
  if (std::system(cmd.c_str()) != 0) return {};
  std::ifstream in(out);
  return nlohmann::json::parse(in, nullptr, false);
}

// The value under `key` of a PyYAML mapping (tagged as above).
const nlohmann::json* PyGet(const nlohmann::json& map, const std::string& key) {
  if (!map.is_object() || !map.contains("m")) return nullptr;
  for (const auto& kv : map["m"])
    if (kv[0].contains("s") && kv[0]["s"] == key) return &kv[1];
  return nullptr;
}

std::vector<std::string> PyStrings(const nlohmann::json& list) {
  std::vector<std::string> out;
  for (const auto& x : list["l"]) out.push_back(x.contains("s") ? x["s"].get<std::string>() : "<not a string: " + x.dump() + ">");
  return out;
}

// A planar three-link arm whose joints carry hostile names, tuned briefly
// (joint law, PID, sampled: exportable to ros2_control); returns the report.
struct HostileArm {
  fs::path dir;
  std::vector<std::string> names;
  fs::path report;
};
HostileArm MakeHostileArm(const std::string& tag, const std::vector<std::pair<std::string, std::string>>& names /* XML form, expected */) {
  HostileArm h;
  h.dir = fs::temp_directory_path() / ("armtune_export_hostile_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(h.dir);
  fs::create_directories(h.dir);
  std::string urdf = armtune::testing::Slurp(kSrc + "/problems/arms/planar-3link.urdf");
  for (int j = 0; j < 3; ++j) {
    const std::string from = "joint name=\"joint" + std::to_string(j + 1) + "\"";
    const size_t at = urdf.find(from);
    urdf.replace(at, from.size(), "joint name=\"" + names[static_cast<size_t>(j)].first + "\"");
    h.names.push_back(names[static_cast<size_t>(j)].second);
  }
  std::ofstream(h.dir / "arm.urdf") << urdf;
  const std::string toml = R"(name = "hostile joint names"
[robot]
urdf = "arm.urdf"
base = "base"
tip = "tool"
[task]
q0 = ["pi/2", "-pi/4", "pi/4"]
qf = ["pi/4", "pi/4", "-pi/6"]
duration = 3.0
[gains.pid]
kp = [50, 50, 50]
kd = [12, 12, 12]
ki = [40, 40, 40]
[controller]
law = "joint"
[simulation]
mode = "sampled"
sample_time = 0.001
)";
  std::ofstream(h.dir / "p.toml") << toml;
  const auto r = RunArmtune("tune --problem p.toml --controller pid --max-evals 8 --no-figures --out t", h.dir);
  EXPECT_EQ(r.status, 0) << r.err;
  h.report = h.dir / "t/report.json";
  return h;
}

TEST(ExportStrings, HostileJointNamesReadBackExactlyInYaml11And12) {
  const HostileArm h = MakeHostileArm("words", {{"on", "on"}, {"Yes", "Yes"}, {"NULL", "NULL"}});
  const HostileArm h2 = [&] {
    // Line breaks, a tab, NEL and U+2028 inside names (XML character references).
    return MakeHostileArm("breaks", {{"Off&#10;evil: 1", "Off\nevil: 1"}, {"t&#9;ab&#x85;x", "t\tab\u0085x"}, {"y&#x2028;z", "y\u2028z"}});
  }();
  for (const HostileArm* arm : {&h, &h2}) {
    ASSERT_TRUE(fs::exists(arm->report));
    for (const char* format : {"ros2_control", "yaml"}) {
      const fs::path file = arm->dir / (std::string(format) + ".yaml");
      const auto r = RunArmtune(fmt::format("export '{}' --format {} --out '{}'", arm->report.string(), format, file.string()), arm->dir);
      ASSERT_EQ(r.status, 0) << r.err;
      const YAML::Node doc = YAML::LoadFile(file.string());
      const YAML::Node params = std::string(format) == "yaml" ? doc["armtune_gains"] : doc["pid_controller"]["ros__parameters"];
      const char* list = std::string(format) == "yaml" ? "joints" : "dof_names";
      EXPECT_EQ(params[list].as<std::vector<std::string>>(), arm->names) << format;
      EXPECT_EQ(doc.size(), std::string(format) == "yaml" ? 1u : 2u) << "top-level keys of " << format;
      if (std::string(format) == "ros2_control")
        for (const std::string& n : arm->names) EXPECT_TRUE(params["gains"][n]["p"]) << n;
      const nlohmann::json py = PyYamlRead(file);
      if (py.is_discarded() || py.is_null()) {
        ADD_FAILURE() << "PyYAML (Debian's python3-yaml) could not read " << file;
        continue;
      }
      EXPECT_EQ(py["m"].size(), std::string(format) == "yaml" ? 1u : 2u) << py.dump();
      const nlohmann::json* top = PyGet(py, std::string(format) == "yaml" ? "armtune_gains" : "pid_controller");
      ASSERT_TRUE(top) << py.dump();
      if (std::string(format) == "ros2_control") top = PyGet(*top, "ros__parameters");
      ASSERT_TRUE(top);
      const nlohmann::json* names = PyGet(*top, list);
      ASSERT_TRUE(names) << top->dump();
      EXPECT_EQ(PyStrings(*names), arm->names) << format;
    }
  }
  fs::remove_all(h.dir);
  fs::remove_all(h2.dir);
}

TEST(ExportStrings, NumbersAreFloatsToYaml11And12ReadersToTheLastBit) {
  const fs::path dir = RunDir() / "numbers";
  fs::create_directories(dir);
  nlohmann::json r = Report("results/puma560-drives/tune-pid/report.json");
  const std::vector<double> kp = {1e-05, 1e20, 3.0, 0.1, 123456789.0, 2.5e-300};
  for (size_t i = 0; i < kp.size(); ++i) r["gains"]["tuned"]["kp"][i] = kp[i];
  std::ofstream(dir / "r.json") << r.dump();
  for (const char* format : {"ros2_control", "yaml"}) {
    const fs::path file = dir / (std::string(format) + ".yaml");
    const auto run = RunArmtune(fmt::format("export r.json --format {} --out '{}'", format, file.string()), dir);
    ASSERT_EQ(run.status, 0) << run.err;
    const YAML::Node doc = YAML::LoadFile(file.string());
    const nlohmann::json py = PyYamlRead(file);
    ASSERT_FALSE(py.is_discarded() || py.is_null()) << "PyYAML could not read " << file;
    std::vector<std::string> py_kp;
    if (std::string(format) == "yaml") {
      EXPECT_EQ(doc["armtune_gains"]["gains"]["kp"].as<std::vector<double>>(), kp);
      for (const auto& x : (*PyGet(*PyGet(*PyGet(py, "armtune_gains"), "gains"), "kp"))["l"])
        py_kp.push_back(x.contains("f") ? x["f"].get<std::string>() : "not a float: " + x.dump());
    } else {
      const YAML::Node p = doc["pid_controller"]["ros__parameters"];
      const auto names = p["dof_names"].as<std::vector<std::string>>();
      const nlohmann::json* gains = PyGet(*PyGet(*PyGet(py, "pid_controller"), "ros__parameters"), "gains");
      for (size_t i = 0; i < names.size(); ++i) {
        EXPECT_EQ(p["gains"][names[i]]["p"].as<double>(), kp[i]);
        const nlohmann::json& v = *PyGet(*PyGet(*gains, names[i]), "p");
        py_kp.push_back(v.contains("f") ? v["f"].get<std::string>() : "not a float: " + v.dump());
      }
    }
    ASSERT_EQ(py_kp.size(), kp.size()) << format;
    for (size_t i = 0; i < kp.size(); ++i) EXPECT_EQ(std::stod(py_kp[i]), kp[i]) << format << " " << py_kp[i];
  }
}

TEST(ExportStrings, AReportPathWithLineBreaksStaysInItsCommentLine) {
  const fs::path base = RunDir() / "paths";
  for (const std::string name : {std::string("a\nevil: 1\nb"), std::string("c\rd"), std::string("e\u2028f: 2"), std::string("g\u0085h: 3")}) {
    const fs::path dir = base / name;
    fs::create_directories(dir);
    fs::copy_file(kSrc + "/results/puma560-drives/tune-pid/report.json", dir / "report.json", fs::copy_options::overwrite_existing);
    for (const char* format : {"ros2_control", "yaml"}) {
      const fs::path file = base / (std::string(format) + ".yaml");
      const auto r = RunArmtune(fmt::format("export '{}' --format {} --out '{}'", (dir / "report.json").string(), format, file.string()), base);
      ASSERT_EQ(r.status, 0) << r.err;
      const std::string text = armtune::testing::Slurp(file);
      EXPECT_EQ(YAML::Load(text).size(), std::string(format) == "yaml" ? 1u : 2u) << text.substr(0, 300);
      const nlohmann::json py = PyYamlRead(file);
      ASSERT_FALSE(py.is_discarded() || py.is_null());
      EXPECT_EQ(py["m"].size(), std::string(format) == "yaml" ? 1u : 2u) << py.dump().substr(0, 300);
      // The comment lines are plain ASCII.
      for (unsigned char c : text.substr(0, text.find("\n", text.find("\n") + 1))) EXPECT_LT(c, 0x80);
    }
  }
  fs::remove_all(base);
}

TEST(ExportFiles, OutWritesThroughATemporaryFileOfItsOwnAndFollowsNoSymlink) {
  const fs::path dir = RunDir() / "tmpfile";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string report = kSrc + "/results/set2/tune-pid-smc/report.json";
  std::ofstream(dir / "victim") << "not yours\n";
  // The fixed name an earlier armtune used, planted as a symlink and as a file.
  fs::create_symlink(dir / "victim", dir / "gains.yaml.armtune-tmp");
  std::ofstream(dir / "other.yaml.armtune-tmp") << "mine\n";
  auto r = RunArmtune("export '" + report + "' --format yaml --out gains.yaml", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunArmtune("export '" + report + "' --format yaml --out other.yaml", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(armtune::testing::Slurp(dir / "victim"), "not yours\n");
  EXPECT_EQ(armtune::testing::Slurp(dir / "other.yaml.armtune-tmp"), "mine\n");
  EXPECT_TRUE(fs::is_symlink(dir / "gains.yaml.armtune-tmp"));
  // Nothing else was left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 5);
  // A symlink as --out is refused, its target untouched.
  fs::create_symlink(dir / "victim", dir / "link.yaml");
  r = RunArmtune("export '" + report + "' --format yaml --out link.yaml", dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(armtune::testing::Slurp(dir / "victim"), "not yours\n");
  fs::remove_all(dir);
}

TEST(ExportFiles, AnUnwritableStandardOutputIsExitOne) {
  const std::string report = "'" + kSrc + "/results/set2/tune-pid-smc/report.json'";
  auto r = RunArmtune("export " + report + " --format yaml > /dev/full", RunDir());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("standard output"), std::string::npos) << r.err;
  r = RunArmtune("export " + report + " --format yaml >&-", RunDir());
  EXPECT_EQ(r.status, 1) << r.err;
}

TEST(ExportReports, AChangedOrIncompleteReportIsRefusedNamingTheReport) {
  const fs::path dir = RunDir() / "changed";
  fs::create_directories(dir);
  const nlohmann::json good = Report("results/puma560-drives/tune-pid/report.json");
  auto expect_refused = [&](const nlohmann::json& r, const std::string& file, const std::string& why) {
    std::ofstream(dir / file) << r.dump();
    const auto run = RunArmtune("export " + file + " --format ros2_control", dir);
    EXPECT_EQ(run.status, 2) << file << ": " << run.err;
    EXPECT_EQ(run.err.find("armtune: error: export " + file), 0u) << run.err;
    EXPECT_NE(run.err.find(why), std::string::npos) << run.err;
    EXPECT_TRUE(run.out.empty());
  };
  nlohmann::json r = good;
  r["problem"]["sha256"] = std::string(64, '0');
  expect_refused(r, "hash.json", "problem.sha256 does not match");
  r = good;
  r["problem"].erase("robot_urdf");
  expect_refused(r, "nourdf.json", "not embedded in the report");
  r = good;
  r["problem"]["text"] = r["problem"]["text"].get<std::string>() + "\n[robot]\nfoo = 1\n";
  expect_refused(r, "badtext.json", "embedded problem");
  // The problem file on disk is never read: a report from another machine's folder.
  r = good;
  r["problem"]["source"] = "/nonexistent/folder/p.toml";
  std::ofstream(dir / "moved.json") << r.dump();
  const auto run = RunArmtune("export moved.json --format ros2_control", dir);
  EXPECT_EQ(run.status, 0) << run.err;
}


// control_toolbox's Pid::compute_command (control_toolbox 5.x, the PID of
// ros2_controllers' pid_controller and of the joint_trajectory_controller's
// effort loop), transcribed for the three antiwindup strategies armtune
// writes: the command from the i_term of the samples before, clamped to the
// u_clamps, then the i_term's update and its clamp to the i_clamps.
struct ToolboxPid {
  double p, i, d, i_max, i_min, u_max, u_min, tt = 0;
  std::string strategy;
  double i_term = 0;
  double Compute(double error, double error_dot, double dt) {
    const double unsat = p * error + i_term + d * error_dot;
    const double cmd = std::isfinite(u_min) || std::isfinite(u_max) ? std::clamp(unsat, u_min, u_max) : unsat;
    if (strategy == "back_calculation" && i != 0) i_term += dt * (i * error + 1 / tt * (cmd - unsat));
    else if (strategy == "conditional_integration") {
      if (!(cmd - unsat != 0 && error * unsat > 0)) i_term += dt * i * error;
    } else if (strategy == "none") i_term += dt * i * error;
    i_term = std::clamp(i_term, i_min, i_max);
    return cmd;
  }
};

// The joint_trajectory_controller's effort command, step for step against
// armtune's sampled joint law: the exported file's gains in the
// transcription above (cmd = ff_velocity_scale v_ref + PID(e, de)), armtune's
// controller and its integral step, the same states: a held set point with
// errors large enough to saturate the drives and wind the integrals up.
TEST(Export, TheJointTrajectoryControllerFileComputesTheTunedLawStepForStep) {
  const std::string rel = "results/puma560-drives/tune-pid/report.json";
  const auto r = RunArmtune("export '" + kSrc + "/" + rel + "' --format joint_trajectory_controller", RunDir());
  ASSERT_EQ(r.status, 0) << r.err;
  const YAML::Node doc = YAML::Load(r.out);
  EXPECT_EQ(doc["controller_manager"]["ros__parameters"]["update_rate"].as<int>(), 1000);
  EXPECT_EQ(doc["controller_manager"]["ros__parameters"]["joint_trajectory_controller"]["type"].as<std::string>(),
            "joint_trajectory_controller/JointTrajectoryController");
  const YAML::Node p = doc["joint_trajectory_controller"]["ros__parameters"];
  // Exactly the documented keys.
  std::set<std::string> keys, gain_keys;
  for (const auto& kv : p) keys.insert(kv.first.as<std::string>());
  EXPECT_EQ(keys, (std::set<std::string>{"joints", "command_interfaces", "state_interfaces", "gains"}));
  EXPECT_EQ(p["command_interfaces"].as<std::vector<std::string>>(), std::vector<std::string>{"effort"});
  EXPECT_EQ(p["state_interfaces"].as<std::vector<std::string>>(), (std::vector<std::string>{"position", "velocity"}));
  const ParsedTuneReport rep = ParseTuneReport(Report(rel), rel);
  const std::vector<std::string> names = p["joints"].as<std::vector<std::string>>();
  ASSERT_EQ(names, rep.spec.joint_names());
  const int n = static_cast<int>(names.size());
  std::vector<ToolboxPid> pids;
  std::vector<double> ff;
  for (const auto& name : names) {
    const YAML::Node g = p["gains"][name];
    gain_keys.clear();
    for (const auto& kv : g) gain_keys.insert(kv.first.as<std::string>());
    EXPECT_EQ(gain_keys, (std::set<std::string>{"p", "i", "d", "i_clamp_max", "i_clamp_min", "u_clamp_max", "u_clamp_min",
                                                "antiwindup_strategy", "tracking_time_constant", "ff_velocity_scale"}))
        << name;
    ToolboxPid pid{g["p"].as<double>(),           g["i"].as<double>(),           g["d"].as<double>(),
                   g["i_clamp_max"].as<double>(), g["i_clamp_min"].as<double>(), g["u_clamp_max"].as<double>(),
                   g["u_clamp_min"].as<double>(), g["tracking_time_constant"].as<double>()};
    pid.strategy = g["antiwindup_strategy"].as<std::string>();
    pids.push_back(pid);
    ff.push_back(g["ff_velocity_scale"].as<double>());
  }
  const RunCase c = rep.spec.Case();
  const auto ctrl = MakeController(c.nominal, c.reference, c.control, c.limits, rep.tuned);
  ChainDynamics dyn(*c.nominal.chain());
  ChainNominal nominal{dyn};
  const double ts = rep.spec.sim.sample_time_s;
  const JVec qd = c.qf();
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss;
  JVec x = JVec::Zero(n), q = c.q0, dq = JVec::Zero(n);
  long saturated = 0;
  for (long k = 0; k < 4000; ++k) {
    // A random walk about the path from q0 to the target, with bursts of large error.
    const double a = std::min(1.0, static_cast<double>(k) / 2000);
    for (int i = 0; i < n; ++i) {
      dq[i] = 0.9 * dq[i] + (k % 700 < 40 ? 3.0 : 0.3) * gauss(rng);
      q[i] = (1 - a) * c.q0[i] + a * qd[i] + 0.05 * gauss(rng) + (k % 700 < 40 ? 0.5 : 0.0);
    }
    nominal.At(q);
    JVec e, dx;
    const JVec tau = ctrl->Torque(nominal, ts * static_cast<double>(k), q, dq, x, &e, &dx);
    if (!ctrl->shapes_integral()) dx = e;
    ctrl->StepIntegral(&x, dx, ts);
    for (int i = 0; i < n; ++i) {
      const double v_ref = 0.0;  // a set point
      const double cmd = v_ref * ff[static_cast<size_t>(i)] + pids[static_cast<size_t>(i)].Compute(qd[i] - q[i], v_ref - dq[i], ts);
      saturated += std::abs(cmd) == pids[static_cast<size_t>(i)].u_max;
      // armtune integrates x = sum Ts e and multiplies by Ki; control_toolbox
      // sums Ts Ki e: the same to rounding.
      ASSERT_NEAR(tau[i], cmd, 1e-9 * std::max(1.0, std::abs(cmd))) << names[static_cast<size_t>(i)] << " at sample " << k;
    }
  }
  EXPECT_GT(saturated, 200) << "the drives saturate, so the anti-windup rule is exercised";
}

}  // namespace
}  // namespace armtune
