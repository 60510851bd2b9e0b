// The requests in runs/ that the command line, the Python module and the web
// page share: one set of rules for objectives and scenarios, the folder names
// the commands write, compare's rows, and the export file writer.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "common/error.h"
#include "problem/problem_file.h"
#include "runs/requests.h"
#include "runs/tune_runs.h"

namespace armtune {
namespace {

namespace fs = std::filesystem;

ProblemSpec Load(const std::string& name) { return LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/" + name); }

// The InputError's text of fn(), or "" if it threw none.
template <class Fn>
std::string InputErrorOf(Fn fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

TEST(Requests, ObjectivesFollowOneSetOfRules) {
  const ProblemSpec step = Load("set2.toml"), sine = Load("set2-sine.toml");
  EXPECT_EQ(ParseObjectives(step, {"ise", "settling_time"}, "--objectives"),
            (std::vector<MetricKey>{MetricKey::kIse, MetricKey::kSettlingTime}));
  EXPECT_NE(InputErrorOf([&] { ParseObjectives(step, {"ise"}, "--objectives"); }).find("give 2 to 4 metrics"), std::string::npos);
  EXPECT_NE(InputErrorOf([&] { ParseObjectives(step, {"ise", "iae", "itae", "peak_torque", "rms_error"}, "--objectives"); })
                .find("give 2 to 4 metrics"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { ParseObjectives(step, {"ise", "ise"}, "--objectives"); }).find("ise is named twice"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { ParseObjectives(step, {"ise", "speed"}, "--objectives"); }).find("unknown metric 'speed'"),
            std::string::npos);
  // No settling time or overshoot on a sine: it has no final value.
  const std::string why = InputErrorOf([&] { ParseObjectives(sine, {"ise", "settling_time"}, "serve: objectives"); });
  EXPECT_EQ(why.rfind("serve: objectives: settling_time has no meaning", 0), 0u) << why;
  EXPECT_TRUE(InputErrorOf([&] { ParseObjectives(sine, {"ise", "peak_torque"}, "--objectives"); }).empty());
}

TEST(Requests, AnUnknownScenarioIsNamedWithTheOnesThereAre) {
  EXPECT_EQ(ParseScenarios({"nominal", "noise"}, "--scenarios"),
            (std::vector<CompareScenario>{CompareScenario::kNominal, CompareScenario::kNoise}));
  const std::string why = InputErrorOf([] { ParseScenarios({"nominal", "wind"}, "--scenarios"); });
  EXPECT_NE(why.find("--scenarios wind: unknown scenario"), std::string::npos) << why;
  EXPECT_NE(why.find("mismatch"), std::string::npos) << why;
}

// The names are the folders the commands wrote for the committed results.
TEST(Requests, TheFolderNamesAreTheOnesTheCommittedResultsHave) {
  const fs::path set2 = fs::path(ARMTUNE_SOURCE_DIR) / "results/set2";
  const std::string def = ParetoFolder(ControllerKind::kPidSmc, {MetricKey::kIse, MetricKey::kPeakTorque});
  const std::string tv = ParetoFolder(ControllerKind::kPidSmc, {MetricKey::kIse, MetricKey::kChatteringTv});
  EXPECT_EQ(def, "pareto-pid-smc");
  EXPECT_EQ(tv, "pareto-pid-smc-ise-chattering_tv");
  EXPECT_TRUE(fs::exists(set2 / def / "front.json"));
  EXPECT_TRUE(fs::exists(set2 / tv / "front.json"));
  for (const bool robust : {false, true})
    for (const ControllerKind k : {ControllerKind::kPid, ControllerKind::kPidSmc})
      EXPECT_TRUE(fs::exists(set2 / TuneFolder(k, robust) / "report.json")) << TuneFolder(k, robust);
  EXPECT_EQ(DefaultOutDir(Load("set2.toml"), "compare"), fs::path("results/set2/compare"));
}

// Rows given as they are (the web page's gains) join the problem's own, and
// the same gains give the same numbers in either row.
TEST(Requests, GivenCompareRowsFollowTheReferenceRowsAndMeetTheSameRuns) {
  const ProblemSpec spec = Load("set2.toml");
  CompareRequest rq;
  rq.given.push_back({"pid-smc (page)", "page", ControllerKind::kPidSmc, spec.PaperGains(ControllerKind::kPidSmc)});
  rq.scenarios = std::vector<CompareScenario>{CompareScenario::kNominal, CompareScenario::kTorqueLimit};
  rq.keep_samples = false;
  const CompareRun run = ResolveCompare(spec, rq);
  ASSERT_EQ(run.rows.size(), 3u);
  EXPECT_EQ(run.rows[0].source, "paper");
  EXPECT_EQ(run.rows[1].source, "paper");
  EXPECT_EQ(run.rows[2].label, "pid-smc (page)");
  const CompareResult r = RunCompare(spec, run, rq);
  for (const ScenarioResult& s : r.scenarios) {
    ASSERT_TRUE(s.runs[1].ok && s.runs[2].ok) << s.name;
    EXPECT_EQ(s.runs[2].metrics.ise, s.runs[1].metrics.ise) << s.name;
    EXPECT_EQ(s.runs[2].metrics.peak_torque, s.runs[1].metrics.peak_torque) << s.name;
  }
}

TEST(Requests, AnExportFileReplacesOnlyWhatArmtuneExportWrote) {
  const fs::path dir = fs::temp_directory_path() / ("armtune_requests_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string text =
      RunExport(std::string(ARMTUNE_SOURCE_DIR) + "/results/set2/tune-pid-smc/report.json", ExportFormat::kYaml);
  ASSERT_EQ(text.rfind("# Written by armtune export", 0), 0u);
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const fs::path mine = dir / "gains.yaml";
  WriteExportFile(mine.string(), text, "serve: export");
  EXPECT_EQ(slurp(mine), text);
  WriteExportFile(mine.string(), text + "# again\n", "serve: export");  // its own file: replaced
  EXPECT_EQ(slurp(mine), text + "# again\n");
  const fs::path theirs = dir / "notes.yaml";
  std::ofstream(theirs) << "mine, not armtune's\n";
  const std::string why = InputErrorOf([&] { WriteExportFile(theirs.string(), text, "serve: export"); });
  EXPECT_EQ(why.rfind("serve: export " + theirs.string() + ": the file exists and armtune export did not write it", 0), 0u)
      << why;
  EXPECT_EQ(slurp(theirs), "mine, not armtune's\n");
  EXPECT_NE(InputErrorOf([&] { WriteExportFile(dir.string(), text, "serve: export"); }).find("not a regular file"),
            std::string::npos);
  // Nothing but the two files: no temporary file left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 2);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace armtune
