#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "common/error.h"
#include "report/simulate_report.h"
#include "runs/requests.h"

namespace armtune::cli {
namespace {

struct SimulateOptions {
  ProblemArgs problem;
  std::string controller = "pid-smc";
  std::string gains_file;
  std::string mode, model, antiwindup, out;
  double rtol = 0, atol = 0, sample_time = 0;
  bool json = false;
};

void Run(const SimulateOptions& o) {
  const ProblemSpec spec = LoadProblem(o.problem);
  SimulateRequest rq;
  ParseControllerKind(o.controller, &rq.kind);  // CLI11 checked each name
  if (!o.model.empty()) ParseDynamicsModel(o.model, &rq.model.emplace());
  if (!o.mode.empty()) ParseSimMode(o.mode, &rq.mode.emplace());
  if (!o.antiwindup.empty()) EnumFromString(o.antiwindup, &rq.antiwindup.emplace());
  rq.rtol = o.rtol;
  rq.atol = o.atol;
  rq.sample_time_s = o.sample_time;
  if (!o.gains_file.empty()) rq.gains = ReadGainsFile(o.gains_file, rq.kind, spec.joints(), &rq.gains_label);
  const SimulateOutcome sim = RunSimulate(spec, rq);
  const std::vector<SimulateRun>& runs = sim.runs;
  const SimConfig& cfg = sim.run_case.sim;

  std::vector<const SimulateRun*> ptrs;
  for (const auto& r : runs) ptrs.push_back(&r);
  ReportFolder out(o.out.empty() ? DefaultOutDir(spec, "simulate") : std::filesystem::path(o.out));
  WriteSimulateReport(out, spec, ptrs);
  out.Commit();
  PrintWarnings(out);

  const SimulateRun& main_run = runs[sim.main];
  if (o.json) {
    std::cout << DumpJson(SimulateJson(spec, main_run)) << "\n";
  } else {
    const std::string arm = sim.run_case.plant.Label();
    std::cout << fmt::format("{} ({}): {}, mode {}, rtol {:g}, atol {:g}\n\n", spec.name, spec.source, arm,
                             ToString(cfg.mode), cfg.rtol, cfg.atol)
              << MetricsTable(ptrs);
  }
  for (const auto& r : runs)
    if (!r.result.status.ok())
      std::cerr << fmt::format("armtune: {} {} at t = {:.4f} s: {}\n", r.label,
                               r.result.status.code == SimStatusCode::kBudgetExceeded ? "stopped" : "diverged",
                               r.result.status.t, r.result.status.reason);
  std::cerr << "armtune: wrote " << out.target().string() << "/\n";
}

}  // namespace

void SetupSimulate(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand("simulate", "Simulate one controller and report its metrics");
  AddProblemOptions(cmd, &o->problem);
  AddFigureOption(cmd);
  cmd->add_option("--controller", o->controller, "pid | pid-smc (default pid-smc)")
      ->check(CLI::IsMember({"pid", "pid-smc"}));
  cmd->add_option("--gains", o->gains_file,
                  "JSON gains (keys of a [gains.*] table) or a tuning report (its tuned gains)");
  cmd->add_option("--mode", o->mode, "continuous | sampled (default: the problem's)")
      ->check(CLI::IsMember({"continuous", "sampled"}));
  cmd->add_option("--model", o->model, "lagrange | paper-printed (default: the problem's)")
      ->check(CLI::IsMember({"lagrange", "paper-printed"}));
  cmd->add_option("--antiwindup", o->antiwindup, "none | clamp | back_calculation (default: the problem's)")
      ->check(CLI::IsMember({"none", "clamp", "back_calculation"}));
  cmd->add_option("--rtol", o->rtol, "Integrator relative tolerance (default: the problem's)")
      ->check(InRange(1e-14, 0.5));
  cmd->add_option("--atol", o->atol, "Integrator absolute tolerance (default: the problem's)")
      ->check(InRange(1e-16, 1.0));
  cmd->add_option("--sample-time", o->sample_time, "Controller period Ts in sampled mode [s]")
      ->check(InRange(1e-7, 1e5));
  cmd->add_option("--out", o->out, "Output folder (default results/<problem>/simulate)");
  cmd->add_flag("--json", o->json, "Print one JSON object on stdout (SPEC section 7)");
  cmd->callback([o] { Run(*o); });
}

}  // namespace armtune::cli
