#include <algorithm>
#include <iostream>
#include <optional>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "cli/progress.h"
#include "common/error.h"
#include "common/cluster.h"
#include "common/parallel.h"
#include "pareto/pareto.h"
#include "report/pareto_report.h"
#include "runs/pareto_runs.h"
#include "runs/requests.h"
#include "runs/tune_runs.h"
#include "tune/versions.h"

namespace armtune::cli {
namespace {

struct ParetoCmdOptions {
  ProblemArgs problem;
  std::string controller = "pid-smc";
  std::string objectives, algorithm, out;
  int pop = 0, gens = 0, threads = 0;
  double time_budget = 0;
  long long seed = -1;
  bool no_check = false;
};

// A watchdog thread that turns Ctrl-C or the end of a time budget (0: none)
// into one flag, which the search polls between evaluations.
class SearchStop {
 public:
  SearchStop(const std::atomic<bool>* sigint, double budget_s, std::chrono::steady_clock::time_point t0)
      : thread_([this, sigint, budget_s, t0] {
          while (!done_.load()) {
            if (sigint->load() ||
                (budget_s > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= budget_s))
              halt_.store(true);
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
          }
        }) {}
  ~SearchStop() {
    done_.store(true);
    thread_.join();
  }
  SearchStop(const SearchStop&) = delete;
  SearchStop& operator=(const SearchStop&) = delete;
  const std::atomic<bool>* flag() const { return &halt_; }

 private:
  std::atomic<bool> halt_{false}, done_{false};
  std::thread thread_;  // last: started once the flags exist
};

void Run(const ParetoCmdOptions& c) {
  ProblemSpec spec = LoadProblem(c.problem);
  ControllerKind kind;
  ParseControllerKind(c.controller, &kind);
  ParetoRequest request;
  if (!c.objectives.empty()) request.objectives = ParseObjectives(spec, SplitList(c.objectives), "--objectives");
  if (!c.algorithm.empty()) {
    ParetoAlgorithm a;
    if (EnumFromString(c.algorithm, &a)) request.algorithm = a;
  }
  request.pop = c.pop;
  request.gens = c.gens;
  request.seed = c.seed;
  request.cross_check = !c.no_check;
  // The flags override the problem's [pareto] keys; the report states what ran.
  spec.pareto = ResolvePareto(spec, request);
  const ParetoSpec& ps = spec.pareto;
  // A wall-clock stop would end the ranks of an MPI job at different
  // points of the search, and the ranks must agree on every batch.
  if (c.time_budget > 0 && cluster::Size() > 1)
    throw InputError(fmt::format("--time-budget {:g}: not available under mpirun with {} ranks (the ranks would stop at "
                                 "different points); bound the search with --gens instead",
                                 c.time_budget, cluster::Size()));
  ParetoOptions o;
  o.threads = ResolveThreads(c.threads, ps.threads);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  o.on_generation = [&](int g, double hv, size_t n) {
    PrintStepProgress(g, ps.gens,
                      fmt::format("pareto gen {}/{}: hypervolume {:.6g}, front {} points, {:.1f} s", g, ps.gens, hv, n, elapsed()));
  };
  // Ctrl-C and the time budget both stop the search within one evaluation.
  const std::atomic<bool>* sigint = CatchInterrupt();
  const SearchStop halt(sigint, c.time_budget, t0);
  // Across ranks the stop must be the ranks' common verdict (common/cluster.h),
  // which the watchdog's copy would not be; no time budget runs there.
  o.stop = cluster::Size() > 1 ? sigint : halt.flag();
  o.on_initial = [&](long k, long n) {
    PrintStepProgress(static_cast<int>(k), static_cast<int>(n),
                      fmt::format("pareto: initial population {}/{} evaluated, {:.1f} s", k, n, elapsed()));
  };
  o.on_eps_point = [&](int k, int n) {
    PrintStepProgress(k, n, fmt::format("pareto epsilon-constraint point {}/{}, {:.1f} s", k, n, elapsed()));
  };
  const std::filesystem::path dir =
      c.out.empty() ? DefaultOutDir(spec, ParetoFolder(kind, ps.objectives)) : std::filesystem::path(c.out);
  // Rank 0 writes (common/cluster.h); a bad --out fails now, not after the search.
  std::unique_ptr<ReportFolder> out = cluster::RootOnly<ReportFolder>([&] { return std::make_unique<ReportFolder>(dir); });
  ParetoResult r = RunPareto(spec.Case(), spec.PaperGains(kind), spec.tuning, ps, o);
  if (!out) return;  // not the writing rank
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool by_ctrl_c = r.interrupted && Interrupted();
  if (r.interrupted) r.stopped_by = by_ctrl_c ? "Ctrl-C" : fmt::format("the time budget ({:g} s)", c.time_budget);
  // A time budget is a chosen end: its front is the result. Ctrl-C's goes beside the complete one.
  if (by_ctrl_c) out = std::make_unique<ReportFolder>(dir.string() + ".interrupted");
  const std::optional<PairedRuns> knee = ParetoKneeRun(spec, kind, r);
  const std::string md = WriteParetoReport(*out, spec, kind, r, knee ? &*knee : nullptr, LibraryVersions(),
                                           nlohmann::json{{"wall_seconds", secs}, {"threads", o.threads}, {"ranks", cluster::Size()}, {"mpi_collectives", cluster::Counted().messages}, {"mpi_bytes", cluster::Counted().bytes}});
  out->Commit();
  PrintWarnings(*out);
  std::cout << md;
  std::cerr << fmt::format("armtune: wrote {}/ in {:.1f} s{}\n", out->target().string(), secs,
                           r.interrupted ? fmt::format(" (stopped by {}: the front found so far)", r.stopped_by) : "");
  if (by_ctrl_c) throw ExitFailure();
}

}  // namespace

void SetupPareto(CLI::App& app) {
  auto o = std::make_shared<ParetoCmdOptions>();
  CLI::App* cmd = app.add_subcommand("pareto", "Multi-objective Pareto front of 2 to 4 metrics");
  AddProblemOptions(cmd, &o->problem);
  AddFigureOption(cmd);
  cmd->add_option("--controller", o->controller, "pid-smc | pid (default pid-smc)")->check(CLI::IsMember({"pid", "pid-smc"}));
  // Defaults in the help are the problem's [pareto] keys, shown as a problem
  // without them has them (a test compares this text with ParetoSpec{}).
  const ParetoSpec d;
  std::vector<std::string> objectives;
  for (MetricKey k : d.objectives) objectives.emplace_back(ToString(k));
  cmd->add_option("--objectives", o->objectives,
                  fmt::format("2 to 4 comma-separated metrics (default: [pareto] objectives, {})", fmt::join(objectives, ",")));
  std::vector<std::string> algorithms;
  for (const auto& e : EnumNames(ParetoAlgorithm{})) algorithms.emplace_back(e.name);
  cmd->add_option("--algorithm", o->algorithm,
                  fmt::format("{} (default: [pareto] algorithm, {})", fmt::join(algorithms, " | "), ToString(d.algorithm)))
      ->check(CLI::IsMember(algorithms));
  cmd->add_option("--pop", o->pop, fmt::format("Population size (default: [pareto] pop, {})", d.pop))->check(InRange(8, 100000));
  cmd->add_option("--gens", o->gens, fmt::format("Generations (default: [pareto] gens, {})", d.gens))->check(InRange(1, 1000000));
  cmd->add_option("--seed", o->seed, fmt::format("Seed (default: [pareto] seed, {})", d.seed))
      ->check(InRange(0, 9007199254740992.0));
  cmd->add_option("--threads", o->threads, "Threads per rank (default: [pareto] threads, else all cores)")->check(InRange(1, kMaxThreads));
  cmd->add_flag("--no-check", o->no_check, "Skip the epsilon-constraint cross-check");
  cmd->add_option("--time-budget", o->time_budget,
                  "Stop after this many seconds and export the front found (exit 0)")
      ->check(InRange(0.001, 1e7));
  cmd->add_option("--out", o->out, "Output folder (default results/<problem>/pareto-<controller>[-objectives])");
  cmd->callback([o] { Run(*o); });
}

}  // namespace armtune::cli
