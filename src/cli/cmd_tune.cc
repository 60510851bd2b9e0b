#include <cmath>
#include <iostream>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "cli/progress.h"
#include "common/cluster.h"
#include "common/error.h"
#include "common/parallel.h"
#include "io/json_file.h"
#include "report/compare_report.h"
#include "report/gains_json.h"
#include "report/tune_report.h"
#include "runs/tune_runs.h"
#include "tune/versions.h"

namespace armtune::cli {
namespace {

struct TuneCmdOptions {
  ProblemArgs problem;
  std::string controller = "pid-smc";
  std::string optimizer;
  long max_evals = -1;
  long long seed = -1;
  int threads = -1;
  std::string out;
  bool json = false;
  bool robust = false;
};

void Run(const TuneCmdOptions& c) {
  const ProblemSpec spec = LoadProblem(c.problem);
  ControllerKind kind;
  ParseControllerKind(c.controller, &kind);
  std::optional<OptimizerName> optimizer;
  if (!c.optimizer.empty()) optimizer = ParseOptimizerName(c.optimizer, "--optimizer");
  const std::filesystem::path dir =
      c.out.empty() ? DefaultOutDir(spec, TuneFolder(kind, c.robust)) : std::filesystem::path(c.out);
  // Rank 0 writes (common/cluster.h); a bad --out fails now, not after the search.
  std::unique_ptr<ReportFolder> out = cluster::RootOnly<ReportFolder>([&] { return std::make_unique<ReportFolder>(dir); });

  TuneRequest rq;
  rq.kind = kind;
  rq.robust = c.robust;
  rq.optimizer = optimizer;
  rq.max_evals = c.max_evals;
  rq.seed = c.seed;
  rq.threads = c.threads;
  rq.stop = CatchInterrupt();
  rq.log = &std::cerr;
  std::unique_ptr<TuneProgressPrinter> progress;
  TuneRun tr = RunTune(spec, rq, [&](const TuneOptions& o) {
    progress = std::make_unique<TuneProgressPrinter>(PlannedBudget(o), fmt::format("tune {} {}", spec.stem, ToString(kind)));
    return progress.get();
  });
  if (progress) progress->Finish();
  if (!out) return;  // not the writing rank
  TuneResult& res = tr.result;
  res.interrupted = res.interrupted || Interrupted();
  const Objective& obj = *tr.objective;
  const std::optional<RobustCheck>& robust = tr.robust;
  const nlohmann::json timing = tr.Timing();
  const TuneReportInput in = tr.ReportInput(spec, LibraryVersions());
  // An interrupted run's best-so-far report goes beside a complete one, never over it.
  if (res.interrupted) out = std::make_unique<ReportFolder>(dir.string() + ".interrupted");
  WriteTuneReport(*out, in, timing);
  out->Commit();
  PrintWarnings(*out);
  if (c.json) {
    std::cout << DumpJson(TuneReportJson(in)) << "\n";
  } else {
    const Metrics& a = obj.paper_metrics();
    const std::string reference_label = spec.reference_label();
    const Metrics& b = res.best.metrics;
    std::cout << fmt::format("{} ({}), {}: {} evaluations in {:.1f} s, {}\n", spec.name, spec.source, ToString(kind),
                             res.evaluations, tr.seconds, res.found_feasible ? "feasible" : "NO FEASIBLE POINT");
    if (obj.robust())
      std::cout << fmt::format("  (the {} over the {} training runs)\n", ToString(obj.plant_set().aggregate),
                               obj.plant_set().cases.size());
    // A metric that has no value (a joint that never settles, a sine's
    // settling time) prints as a word, never as inf or nan.
    auto value = [](double v) { return std::isfinite(v) ? fmt::format("{:>12.6f}", v) : fmt::format("{:>12}", "n/a"); };
    auto row = [&](std::string_view name, double x, double y) {
      const std::string change = std::isfinite(x) && std::isfinite(y)
                                     ? fmt::format("{:+7.1f}%", x != 0 ? 100 * (y - x) / x : 0.0)
                                     : std::string("    n/a");
      std::cout << fmt::format("  {:<16} {} {}   tuned {}   {}\n", name, reference_label, value(x), value(y), change);
    };
    if (res.best.ok) {
      for (MetricKey k : {MetricKey::kIse, MetricKey::kSettlingTime, MetricKey::kOvershoot, MetricKey::kPeakTorque,
                          MetricKey::kChatteringTv})
        row(ToString(k), MetricValue(a, k), MetricValue(b, k));
    }
    std::cout << "  tuned gains: " << DumpJson(GainsToJson(res.gains)) << "\n";
    if (robust) {
      const ScenarioResult& v = robust->validation.scenarios.at(0);
      std::cout << fmt::format("  validation on {} unseen plants ({} -> tuned):\n", v.summary[0].draws, reference_label);
      std::cout << fmt::format("    settled share     {:>11} -> {}\n", SettledShareText(v.summary[0]), SettledShareText(v.summary[1]));
      const std::vector<MetricKey> keys = AllMetricKeys();
      for (size_t k = 0; k < keys.size(); ++k)
        if (keys[k] == MetricKey::kIse || keys[k] == MetricKey::kPeakTorque || keys[k] == MetricKey::kChatteringTv)
          std::cout << fmt::format("    p95 {:<14}{:>11.4f} -> {:.4f} ({:+.1f}%)\n", ToString(keys[k]),
                                   v.summary[0].metric[k].p95, v.summary[1].metric[k].p95,
                                   100.0 * (v.summary[1].metric[k].p95 / v.summary[0].metric[k].p95 - 1.0));
    }
  }
  std::cerr << "armtune: wrote " << out->target().string() << "/" << (res.interrupted ? " (interrupted: best so far)" : "")
            << "\n";
  if (res.interrupted) throw ExitFailure();
}

}  // namespace

void SetupTune(CLI::App& app) {
  auto o = std::make_shared<TuneCmdOptions>();
  CLI::App* cmd = app.add_subcommand("tune", "Tune the gains of one controller");
  AddProblemOptions(cmd, &o->problem);
  AddFigureOption(cmd);
  cmd->add_option("--controller", o->controller, "pid-smc | pid (default pid-smc)")
      ->check(CLI::IsMember({"pid", "pid-smc"}));
  cmd->add_option("--optimizer", o->optimizer, "default | ceres | nlopt:<ALGORITHM> (default: the problem's [tuning])");
  cmd->add_option("--max-evals", o->max_evals, "Evaluation budget (default: the optimizer's)")->check(InRange(0, 1e8));
  cmd->add_option("--seed", o->seed, "Random seed (default: [tuning] seed, 1)")->check(InRange(0, 9007199254740992.0));
  cmd->add_option("--threads", o->threads, "Threads per rank (default: [tuning] threads, else all cores)")->check(InRange(1, kMaxThreads));
  cmd->add_option("--out", o->out, "Output folder (default results/<problem>/tune-<controller>)");
  cmd->add_flag("--json", o->json, "Print the report object on stdout");
  cmd->add_flag("--robust", o->robust,
                "Robust tuning over the [uncertainty] plants with [tuning.robust] (default output tune-<controller>-robust)");
  cmd->callback([o] { Run(*o); });
}

void SetupVerify(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("verify", "Re-run a tuning or identification report and check every number in it");
  cmd->add_option("report", *file, "report.json written by armtune tune or armtune identify")->required();
  cmd->callback([file] {
    const VerifyOutcome v = RunVerify(*file);
    if (v.fails.empty() && v.identification) {
      std::cout << "verified " << *file << ": problem hash, the logs' sha256 and every number of the identification reproduce\n";
      return;
    }
    if (v.fails.empty()) {
      std::cout << "verified " << *file << ": problem hash and every metric of the " << (v.urdf ? "reference" : "paper's")
                << " and the tuned gains reproduce"
                << (v.robust ? ", and so do the robust training and validation" : "")
                << (v.interrupted ? " (an INTERRUPTED run: its gains are the best found before Ctrl-C)" : "") << "\n";
      return;
    }
    std::cout << "FAILED " << *file << ":\n";
    for (const auto& f : v.fails) std::cout << "  " << f << "\n";
    throw ExitFailure();
  });
}

}  // namespace armtune::cli
