#include <cmath>
#include <iostream>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "cli/progress.h"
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

// What relaxing each binding constraint by 10% buys: a COBYLA polish from the
// tuned point under the looser limit.
std::vector<Sensitivity> Sensitivities(const RunCase& run, const Objective& obj, const TuneResult& res,
                                       const TuneOptions& base, long* evaluations) {
  std::vector<Sensitivity> out;
  const auto names = obj.ConstraintNames();
  auto is_binding = [&](size_t j) { return res.best.ok && res.best.g[j] >= -1e-3; };
  long binding = 0;
  for (size_t j = 0; j < obj.limits().size(); ++j) binding += is_binding(j);
  if (binding > 0 && !(base.stop && base.stop->load()))
    std::cerr << fmt::format("armtune: sensitivity: a 300-evaluation polish under each of the {} binding limit{} x 1.1\n",
                             binding, binding == 1 ? "" : "s");
  for (size_t j = 0; j < obj.limits().size(); ++j) {
    Sensitivity s;
    s.constraint = names[j];
    s.binding = is_binding(j);
    s.relaxed_cost = res.best.feasible ? res.best.cost : std::nan("");
    if (s.binding && !(base.stop && base.stop->load())) {
      TuningSpec relaxed = obj.tuning();
      relaxed.constraints[j].value *= 1.1;
      const Objective o2(run, obj.paper_gains(), relaxed);
      TuneOptions o = base;
      o.optimizer = "nlopt:LN_COBYLA";
      o.restarts = 1;
      o.threads = 1;
      o.max_evals = 300;
      o.start = res.x;
      o.progress = nullptr;
      const TuneResult r2 = Tune(o2, o);
      // The tuned point stays feasible under the looser limit, so the cost
      // there is at most the tuned cost, whatever the short polish finds.
      s.relaxed_cost = r2.found_feasible ? r2.best.cost : std::nan("");
      if (res.best.feasible && !(s.relaxed_cost <= res.best.cost)) s.relaxed_cost = res.best.cost;
      *evaluations += r2.evaluations;
    }
    out.push_back(s);
  }
  return out;
}

void Run(const TuneCmdOptions& c) {
  const ProblemSpec spec = LoadProblem(c.problem);
  ControllerKind kind;
  ParseControllerKind(c.controller, &kind);
  const RunCase run = spec.Case();
  const std::string optimizer = c.optimizer.empty() ? spec.tuning.optimizer : c.optimizer;
  if (c.robust && optimizer == "ceres")
    throw InputError("--robust: the ceres optimizer tunes the nominal plant only (use default or nlopt:<ALGORITHM>)");
  const PlantSet plants = c.robust ? TrainingPlantSet(run, spec.uncertainty, spec.tuning.robust) : NominalPlantSet(run);
  if (c.robust)
    std::cerr << fmt::format("armtune: robust tuning on {} training runs ({} aggregate)\n", plants.cases.size(),
                             ToString(plants.aggregate));
  const Objective obj(plants, spec.PaperGains(kind), spec.tuning);
  const std::filesystem::path dir =
      c.out.empty() ? DefaultOutDir(spec, TuneFolder(kind, c.robust)) : std::filesystem::path(c.out);
  auto out = std::make_unique<ReportFolder>(dir);  // a bad --out fails now, not after the search

  TuneOptions o;
  o.optimizer = optimizer;
  o.max_evals = c.max_evals >= 0 ? c.max_evals : spec.tuning.max_evals;
  o.seed = c.seed >= 0 ? static_cast<std::uint64_t>(c.seed) : spec.tuning.seed;
  o.threads = ResolveThreads(c.threads, spec.tuning.threads);
  o.restarts = spec.tuning.restarts;
  if (!IsKnownOptimizer(o.optimizer))
    throw InputError(fmt::format("--optimizer {}: expected {}", o.optimizer, KnownOptimizersText()));
  o.stop = CatchInterrupt();
  const long budget = PlannedBudget(o);
  TuneProgressPrinter progress(budget, fmt::format("tune {} {}", spec.stem, ToString(kind)));
  o.progress = &progress;

  const auto t0 = std::chrono::steady_clock::now();
  TuneResult res = Tune(obj, o);
  // The sensitivity study re-tunes per binding limit: nominal tuning only
  // (on the training set it would cost as much as the search itself), and
  // not under --max-evals, which caps every evaluation of the command.
  std::string sensitivity_skipped;
  if (!c.robust && c.max_evals >= 0)
    sensitivity_skipped = fmt::format("--max-evals {} caps every evaluation of the command", c.max_evals);
  long sensitivity_evals = 0;
  std::vector<Sensitivity> sens = c.robust || !sensitivity_skipped.empty()
                                      ? std::vector<Sensitivity>{}
                                      : Sensitivities(run, obj, res, o, &sensitivity_evals);
  std::optional<RobustCheck> robust;
  if (c.robust && !Interrupted()) {
    std::cerr << fmt::format("armtune: validating on {} unseen plants (Ctrl-C stops)\n", spec.tuning.robust.validate_draws);
    robust = CheckRobust(spec, obj, res.gains, o.threads, o.stop);
    if (robust->validation.interrupted) {
      std::cerr << "armtune: validation interrupted; the report keeps the tuned gains without it\n";
      robust.reset();
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.Finish();
  res.interrupted = res.interrupted || Interrupted();

  const nlohmann::json timing{{"wall_seconds", seconds}, {"threads", o.threads},
                              {"evaluations", res.evaluations}, {"sensitivity_evaluations", sensitivity_evals},
                              {"evaluations_per_second", static_cast<double>(res.evaluations) / std::max(seconds, 1e-9)}};
  const PairedRuns nominal = SimulatePair(spec, obj.paper_gains(), res.gains);
  const TuneReportInput in{&spec, &obj, &res, &nominal, o.seed, sens, LibraryVersions(), robust ? &*robust : nullptr,
                           sensitivity_skipped};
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
                             res.evaluations, seconds, res.found_feasible ? "feasible" : "NO FEASIBLE POINT");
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
  cmd->add_option("--controller", o->controller, "pid-smc | pid (default pid-smc)")
      ->check(CLI::IsMember({"pid", "pid-smc"}));
  cmd->add_option("--optimizer", o->optimizer, "default | ceres | nlopt:<ALGORITHM> (default: the problem's [tuning])");
  cmd->add_option("--max-evals", o->max_evals, "Evaluation budget (default: the optimizer's)")->check(InRange(0, 1e8));
  cmd->add_option("--seed", o->seed, "Random seed (default: [tuning] seed, 1)")->check(InRange(0, 9007199254740992.0));
  cmd->add_option("--threads", o->threads, "Threads for restarts (default: all cores)")->check(InRange(1, kMaxThreads));
  cmd->add_option("--out", o->out, "Output folder (default results/<problem>/tune-<controller>)");
  cmd->add_flag("--json", o->json, "Print the report object on stdout");
  cmd->add_flag("--robust", o->robust,
                "Robust tuning over the [uncertainty] plants with [tuning.robust] (default output tune-<controller>-robust)");
  cmd->callback([o] { Run(*o); });
}

void SetupVerify(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("verify", "Re-simulate a tuning report and check every number in it");
  cmd->add_option("report", *file, "report.json written by armtune tune")->required();
  cmd->callback([file] {
    const nlohmann::json r = ReadJsonFile(*file, "verify");
    std::vector<std::string> fails;
    try {
      fails = VerifyTuneReport(r, *file);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(fmt::format("verify {}: not a tuning report ({})", *file, e.what()));
    }
    const bool interrupted = r.contains("interrupted") && r["interrupted"] == true;
    if (fails.empty()) {
      const bool urdf = r["problem"].is_object() && r["problem"].contains("robot_urdf");
      std::cout << "verified " << *file << ": problem hash and every metric of the " << (urdf ? "reference" : "paper's")
                << " and the tuned gains reproduce"
                << (r.contains("robust") ? ", and so do the robust training and validation" : "")
                << (interrupted ? " (an INTERRUPTED run: its gains are the best found before Ctrl-C)" : "") << "\n";
      return;
    }
    std::cout << "FAILED " << *file << ":\n";
    for (const auto& f : fails) std::cout << "  " << f << "\n";
    throw ExitFailure();
  });
}

}  // namespace armtune::cli
