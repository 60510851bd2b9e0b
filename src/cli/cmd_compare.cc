#include <iostream>
#include <thread>

#include <fmt/format.h>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "common/cluster.h"
#include "common/error.h"
#include "common/parallel.h"
#include "compare/compare.h"
#include "io/json_file.h"
#include "report/compare_report.h"
#include "report/gains_json.h"
#include "runs/tune_runs.h"

namespace armtune::cli {
namespace {

struct CompareOptions {
  ProblemArgs problem;
  std::vector<std::string> tuned;
  std::string scenarios;
  std::string out;
  int threads = 0;
  bool json = false;
};

void Run(const CompareOptions& o) {
  const ProblemSpec spec = LoadProblem(o.problem);
  std::vector<std::string> reports = o.tuned;
  if (reports.empty()) {
    for (const bool robust : {false, true})
      for (const ControllerKind kind : {ControllerKind::kPid, ControllerKind::kPidSmc}) {
        const auto p = DefaultOutDir(spec, TuneFolder(kind, robust)) / "report.json";
        if (cluster::OnRoot([&] { return std::filesystem::exists(p); })) reports.push_back(p.string());
      }
  }
  const std::vector<GainSet> rows = CompareRows(spec, reports);
  std::vector<CompareScenario> scenarios = spec.compare.scenarios;
  if (!o.scenarios.empty()) {
    scenarios.clear();
    std::stringstream ss(o.scenarios);
    for (std::string item; std::getline(ss, item, ',');) {
      CompareScenario s;
      if (!EnumFromString(item, &s)) {
        std::vector<std::string_view> all;
        for (const auto& e : EnumNames(CompareScenario{})) all.push_back(e.name);
        throw InputError(fmt::format("--scenarios {}: unknown scenario (expected {})", item, fmt::join(all, ", ")));
      }
      scenarios.push_back(s);
    }
  }
  const int threads = ResolveThreads(o.threads, spec.compare.threads);
  std::unique_ptr<ReportFolder> folder;  // rank 0 writes (common/cluster.h)
  cluster::OnRootDo([&] {
    folder = std::make_unique<ReportFolder>(o.out.empty() ? DefaultOutDir(spec, "compare") : std::filesystem::path(o.out));
  });
  const auto t0 = std::chrono::steady_clock::now();
  std::cerr << fmt::format("armtune: compare {}: {} gain sets x {} scenarios on {} threads\n", spec.stem, rows.size(),
                           scenarios.size(), threads);
  const CompareResult res = RunCompare(spec.Case(), spec.compare, spec.uncertainty, rows, scenarios, threads, true, CatchInterrupt());
  if (!cluster::Root()) return;
  if (res.interrupted) {
    std::cerr << "armtune: compare interrupted: nothing written\n";
    throw ExitFailure();
  }
  ReportFolder& out = *folder;
  WriteCompareReport(out, spec, res);
  out.Commit();
  PrintWarnings(out);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (o.json) {
    std::cout << DumpJson(CompareJson(spec, res)) << "\n";
  } else {
    std::cout << CompareMarkdown(spec, res);
  }
  std::cerr << fmt::format("armtune: wrote {}/ in {:.1f} s\n", out.target().string(), secs);
}

}  // namespace

void SetupCompare(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand("compare", "Paper and tuned gains side by side under nominal and off-nominal conditions");
  AddProblemOptions(cmd, &o->problem);
  AddFigureOption(cmd);
  cmd->add_option("--tuned", o->tuned,
                  "Tuning report(s) whose tuned gains join the comparison (default: results/<problem>/tune-*/report.json)");
  cmd->add_option("--scenarios", o->scenarios,
                  "Comma-separated subset of nominal,sampled,paper-printed,torque-limit,mismatch,noise");
  cmd->add_option("--threads", o->threads, "Threads (default: all cores)")->check(InRange(1, kMaxThreads));
  cmd->add_option("--out", o->out, "Output folder (default results/<problem>/compare)");
  cmd->add_flag("--json", o->json, "Print compare.json's object on stdout");
  cmd->callback([o] { Run(*o); });
}

}  // namespace armtune::cli
