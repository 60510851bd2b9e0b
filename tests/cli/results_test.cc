// Every committed output under results/ is re-checked here, so none can
// drift unnoticed (tuning reports are re-verified in tune_cli_test):
//   simulate*/metrics.json  each run re-simulated from its problem and settings
//   compare/compare.json    the whole comparison recomputed from its rows
//   pareto*/front.json      every front and epsilon-front point re-simulated
// Numbers must agree to 1e-9 relative (they are deterministic on one build;
// the tolerance only absorbs FMA differences between CPUs).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "compare/compare.h"
#include "cost/metric_key.h"
#include "problem/problem_file.h"
#include "report/compare_report.h"
#include "report/gains_json.h"
#include "sim/run_case.h"
#include "support/run_cli.h"
#include "support/scratch_dir.h"

namespace armtune {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kSrc = ARMTUNE_SOURCE_DIR;

json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

// Walks two JSON values: numbers to 1e-9 relative, everything else equal.
void ExpectSame(const json& want, const json& got, const std::string& path, int* numbers) {
  if (want.is_number() && got.is_number()) {
    const double a = want.get<double>(), b = got.get<double>();
    EXPECT_LE(std::abs(a - b), 1e-9 * std::max(std::abs(a), std::abs(b)) + 1e-300) << path << ": " << a << " vs " << b;
    ++*numbers;
    return;
  }
  ASSERT_EQ(want.type(), got.type()) << path << ": " << want.dump() << " vs " << got.dump();
  if (want.is_object()) {
    // Reports written before the tracking metrics (SPEC section 9) lack them.
    for (auto it = got.begin(); it != got.end(); ++it)
      if (!want.contains(it.key()))
        EXPECT_TRUE(it.key() == "max_error" || it.key() == "rms_error") << path << "." << it.key() << " is not in the committed file";
    for (auto it = want.begin(); it != want.end(); ++it) {
      if (it.key() == "source" && path == "problem") continue;  // the path as the command was given it
      ASSERT_TRUE(got.contains(it.key())) << path << "." << it.key();
      ExpectSame(*it, got[it.key()], path.empty() ? it.key() : path + "." + it.key(), numbers);
    }
  } else if (want.is_array()) {
    ASSERT_EQ(want.size(), got.size()) << path;
    for (size_t i = 0; i < want.size(); ++i) ExpectSame(want[i], got[i], path + "[" + std::to_string(i) + "]", numbers);
  } else {
    EXPECT_EQ(want, got) << path;
  }
}

std::vector<fs::path> Committed(const std::string& file) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(kSrc / "results"))
    if (e.path().filename() == file && e.path().string().find(".interrupted") == std::string::npos) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

ControllerKind Kind(const json& j) {
  ControllerKind k;
  EXPECT_TRUE(ParseControllerKind(j.get<std::string>(), &k));
  return k;
}

TEST(CommittedResults, SimulateMetricsResimulate) {
  const auto files = Committed("metrics.json");
  ASSERT_GE(files.size(), 6u);
  for (const fs::path& f : files) {
    for (const json& run : ReadJson(f)) {
      const ProblemSpec spec = LoadProblemFile(kSrc / run["problem"].get<std::string>());
      RunCase c = spec.Case();
      if (run["model"] != "urdf") {  // a URDF arm has no model choice
        DynamicsModel model;
        ASSERT_TRUE(ParseDynamicsModel(run["model"].get<std::string>(), &model));
        c.plant = c.plant.WithDynamicsModel(model, "metrics.json");
      }
      ASSERT_TRUE(ParseSimMode(run["mode"].get<std::string>(), &c.sim.mode));
      c.sim.rtol = run["rtol"];
      c.sim.atol = run["atol"];
      c.sim.metric_step_s = run["metric_step"];
      if (run.contains("sample_time")) c.sim.sample_time_s = run["sample_time"];
      const ControllerKind kind = Kind(run["controller"]);
      const SimResult r = SimulateCase(c, GainsFromJson(run["gains"], kind, f.string()));
      ASSERT_TRUE(r.status.ok()) << f;
      int n = 0;
      ExpectSame(run["metrics"], MetricsToJson(r.metrics), f.string() + ": metrics", &n);
      EXPECT_GT(n, 10);
      EXPECT_EQ(run["rhs_evals"].get<long>(), r.rhs_evals) << f;
    }
  }
}

TEST(CommittedResults, CompareTablesRecompute) {
  const auto files = Committed("compare.json");
  ASSERT_GE(files.size(), 3u);
  for (const fs::path& f : files) {
    const json want = ReadJson(f);
    const ProblemSpec spec = LoadProblemFile(kSrc / want["problem"]["source"].get<std::string>());
    std::vector<GainSet> rows;
    for (const json& r : want["rows"]) {
      const ControllerKind kind = Kind(r["controller"]);
      rows.push_back({r["label"], r["source"], kind, GainsFromJson(r["gains"], kind, f.string())});
    }
    const CompareResult res = RunCompare(spec.Case(), spec.compare, spec.uncertainty, rows, spec.compare.scenarios, 2, false);
    int n = 0;
    ExpectSame(want, CompareJson(spec, res), "", &n);
    EXPECT_GT(n, 500) << f;
  }
}

// Issue 12's measure of the committed set-2 front (ISE vs peak torque): the
// points with chattering TV <= 3 x the paper's, hypervolume against (ISE 5,
// peak torque 200 N m) as a staircase sum written here (not pagmo's), at
// least 99.5% of the best front known (830.7).
TEST(CommittedResults, TheSet2FrontReachesTheBestKnownHypervolume) {
  const fs::path front = kSrc / "results/set2/pareto-pid-smc/front.csv";
  std::ifstream in(front);
  std::string line;
  ASSERT_TRUE(std::getline(in, line)) << front;
  std::vector<std::string> head;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) head.push_back(c);
  }
  auto col = [&](const std::string& name) {
    const auto it = std::find(head.begin(), head.end(), name);
    EXPECT_NE(it, head.end()) << name;
    return static_cast<size_t>(it - head.begin());
  };
  const size_t ise = col("ise"), peak = col("peak_torque"), tv = col("chattering_tv"), feas = col("feasible");
  const double tv_max = 3 * 152.93869;  // SPEC section 5: the paper's set-2 PID-SMC chattering TV
  std::vector<std::pair<double, double>> pts;
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string v; std::getline(ss, v, ',');) c.push_back(v);
    if (c[feas] != "1" || std::stod(c[tv]) > tv_max) continue;
    const double a = std::stod(c[ise]), b = std::stod(c[peak]);
    if (a < 5.0 && b < 200.0) pts.emplace_back(a, b);
  }
  std::sort(pts.begin(), pts.end());
  double hv = 0, prev = 200.0;
  for (const auto& [a, b] : pts)
    if (b < prev) {
      hv += (5.0 - a) * (prev - b);
      prev = b;
    }
  RecordProperty("hypervolume", std::to_string(hv));
  EXPECT_GE(hv, 0.995 * 830.7) << "hypervolume " << hv;
}

TEST(CommittedResults, ParetoFrontPointsResimulateToTheirObjectives) {
  const auto files = Committed("front.json");
  ASSERT_GE(files.size(), 4u);
  for (const fs::path& f : files) {
    const json j = ReadJson(f);
    const ProblemSpec spec = LoadProblemFile(kSrc / j["problem"]["source"].get<std::string>());
    const ControllerKind kind = Kind(j["controller"]);
    const RunCase c = spec.Case();
    std::vector<json> points(j["front"].begin(), j["front"].end());
    if (j.contains("eps_constraint")) points.insert(points.end(), j["eps_constraint"]["front"].begin(), j["eps_constraint"]["front"].end());
    ASSERT_GT(points.size(), 10u) << f;
    for (const json& p : points) {
      const SimResult r = SimulateCase(c, GainsFromJson(p["gains"], kind, f.string()));
      ASSERT_TRUE(r.status.ok());
      int n = 0;
      ExpectSame(p["metrics"], MetricsToJson(r.metrics), f.string() + ": metrics", &n);
      for (auto it = p["objectives"].begin(); it != p["objectives"].end(); ++it) {
        MetricKey k;
        ASSERT_TRUE(ParseMetricKey(it.key(), &k));
        ExpectSame(*it, json(MetricValue(r.metrics, k)), f.string() + ": objective " + it.key(), &n);
      }
    }
  }
}

TEST(CommittedResults, OnlyCheckableFilesAreCommittedAndTheyStayUnder12MiB) {
  const std::string cmd = "git -C '" + kSrc.string() + "' ls-files results > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) GTEST_SKIP() << "not a git checkout";
  const testing::ScratchDir scratch("results_files");
  const fs::path list = scratch / "files.txt";
  ASSERT_EQ(std::system(("git -C '" + kSrc.string() + "' ls-files results > '" + list.string() + "'").c_str()), 0);
  std::ifstream in(list);
  std::uintmax_t bytes = 0;
  int files = 0;
  for (std::string line; std::getline(in, line);) {
    const fs::path p = kSrc / line;
    if (!fs::exists(p)) continue;
    ++files;
    bytes += fs::file_size(p);
    const std::string name = p.filename().string();
    EXPECT_FALSE(name.rfind("trajectory", 0) == 0) << line << ": trajectories are regenerated, not committed";
    EXPECT_NE(name, "timing.json") << line << ": wall times are not results";
    for (const char* data : {"history.csv", "population.csv", "montecarlo.csv", "robust.csv", "compare.csv"})
      EXPECT_NE(name, data) << line << ": the data behind a figure is regenerated, not committed";
    EXPECT_FALSE(name.rfind("front-", 0) == 0) << line << ": the per-method fronts are regenerated; front.csv is committed";
  }
  EXPECT_GT(files, 20);
  // Reports, fronts and figures: 8.1 MB, 5.0 MB of it figures; the
  // identification example 3.7 MB more, 2.4 MB of it the two robot logs
  // that verify of its identification reads.
  EXPECT_LT(bytes, 12u << 20) << bytes << " bytes";
}

// ', " and \ in a problem's name reach every figure title: each command's
// figures must still be drawn.
TEST(Figures, EveryCommandDrawsItsFiguresWhateverTheProblemName) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  const testing::ScratchDir scratch("figures_name");
  const fs::path& d = scratch.path();
  std::ifstream in(kSrc / "problems/set2.toml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(0, text.find('\n'), R"(name = "O'Brien \"arm\" \\ 'test' \\\"")");
  text += "\n[compare]\nscenarios = [\"nominal\", \"mismatch\"]\ndraws = 4\n"
          "[pareto]\npop = 8\ngens = 3\neps_points = 2\neps_evals = 60\n";
  std::ofstream(d / "p.toml") << text;
  using testing::RunArmtune;
  auto ok = [&](const std::string& args) {
    const auto r = RunArmtune(args, d);
    EXPECT_EQ(r.status, 0) << args << ": " << r.err;
    EXPECT_EQ(r.err.find("warning"), std::string::npos) << args << ": " << r.err;
  };
  ok("simulate --problem p.toml --out s");
  ok("tune --problem p.toml --max-evals 60 --out t");
  ok("compare --problem p.toml --tuned t/report.json --out c");
  ok("pareto --problem p.toml --out pa");
  for (const char* png : {"s/response.png", "t/response.png", "t/convergence.png", "c/response.png", "c/montecarlo.png",
                          "pa/front.png", "pa/hypervolume.png"})
    EXPECT_TRUE(fs::exists(d / png)) << png;
  fs::remove_all(d);
}

}  // namespace
}  // namespace armtune
