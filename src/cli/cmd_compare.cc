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
#include "runs/requests.h"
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
  CompareRequest request;
  request.tuned = o.tuned;
  request.discover_reports = true;
  if (!o.scenarios.empty()) request.scenarios = ParseScenarios(SplitList(o.scenarios), "--scenarios");
  request.threads = o.threads;
  request.stop = CatchInterrupt();
  const CompareRun run = ResolveCompare(spec, request);
  const int threads = run.threads;
  // Rank 0 writes (common/cluster.h).
  std::unique_ptr<ReportFolder> folder = cluster::RootOnly<ReportFolder>([&] {
    return std::make_unique<ReportFolder>(o.out.empty() ? DefaultOutDir(spec, "compare") : std::filesystem::path(o.out));
  });
  const auto t0 = std::chrono::steady_clock::now();
  std::cerr << fmt::format("armtune: compare {}: {} gain sets x {} scenarios on {} threads\n", spec.stem, run.rows.size(),
                           run.scenarios.size(), threads);
  const CompareResult res = RunCompare(spec, run, request);
  if (!folder) return;  // not the writing rank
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
  cmd->add_option("--threads", o->threads, "Threads per rank (default: [compare] threads, else all cores)")->check(InRange(1, kMaxThreads));
  cmd->add_option("--out", o->out, "Output folder (default results/<problem>/compare)");
  cmd->add_flag("--json", o->json, "Print compare.json's object on stdout");
  cmd->callback([o] { Run(*o); });
}

}  // namespace armtune::cli
