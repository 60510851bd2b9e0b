#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "common/error.h"
#include "io/json_file.h"
#include "report/gains_json.h"
#include "report/simulate_report.h"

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

SimulateRun RunOne(const RunCase& c, ControllerKind kind, const ControllerGains& gains, std::string label) {
  SimulateRun run{std::move(label), kind, gains, c.sim, c.plant.dynamics_name(), c.plant.Label(), {}, {}};
  run.result = SimulateCase(c, gains, &run.trajectory);
  return run;
}

void Run(const SimulateOptions& o) {
  ProblemSpec spec = LoadProblem(o.problem);
  ControllerKind kind;
  ParseControllerKind(o.controller, &kind);

  RunCase run_case = spec.Case();  // the flags override the problem's plant model and settings
  SimConfig& cfg = run_case.sim;
  if (!o.model.empty()) {
    DynamicsModel model;
    ParseDynamicsModel(o.model, &model);
    run_case.plant = run_case.plant.WithDynamicsModel(model, "--model " + o.model);
  }
  if (!o.mode.empty()) ParseSimMode(o.mode, &cfg.mode);
  if (!o.antiwindup.empty()) {
    AntiWindup aw = AntiWindup::kNone;
    EnumFromString(o.antiwindup, &aw);  // CLI11 checked the name
    run_case.control.antiwindup = aw;
    if (aw != AntiWindup::kBackCalculation) run_case.control.tracking_time_constant_s.reset();
    if (aw == AntiWindup::kBackCalculation && !run_case.control.tracking_time_constant_s)
      throw InputError("--antiwindup back_calculation: the problem sets no [controller] tracking_time_constant (its Tt)");
  }
  if (o.rtol > 0) cfg.rtol = o.rtol;
  if (o.atol > 0) cfg.atol = o.atol;
  if (o.sample_time > 0) cfg.sample_time_s = o.sample_time;
  if (std::string err = cfg.Validate(); !err.empty()) throw InputError("flags: " + err);

  ControllerGains gains;
  std::string label = fmt::format("{} ({} gains)", ToString(kind), spec.reference_label());
  if (!o.gains_file.empty()) {
    const nlohmann::json j = ReadJsonFile(o.gains_file, "--gains");
    if (j.is_object() && j.contains("gains") && j["gains"].is_object() && j["gains"].contains("tuned"))
      gains = GainsFromJson(j["gains"]["tuned"], kind, "--gains " + o.gains_file + " (gains.tuned)", spec.joints());
    else
      gains = GainsFromJson(j, kind, "--gains " + o.gains_file, spec.joints());
    label = fmt::format("{} ({})", ToString(kind), std::filesystem::path(o.gains_file).filename().string());
  } else {
    gains = spec.PaperGains(kind);
  }

  std::vector<SimulateRun> runs;
  runs.push_back(RunOne(run_case, kind, gains, label));
  // The figure overlays PID and PID-SMC, as the paper's do: the other
  // controller runs with the problem's reference gains when it has them.
  const ControllerKind other = kind == ControllerKind::kPid ? ControllerKind::kPidSmc : ControllerKind::kPid;
  if (spec.HasGains(other))
    runs.push_back(RunOne(run_case, other, spec.PaperGains(other),
                          fmt::format("{} ({} gains)", ToString(other), spec.reference_label())));
  if (runs.size() == 2 && kind == ControllerKind::kPidSmc) std::swap(runs[0], runs[1]);

  std::vector<const SimulateRun*> ptrs;
  for (const auto& r : runs) ptrs.push_back(&r);
  ReportFolder out(o.out.empty() ? DefaultOutDir(spec, "simulate") : std::filesystem::path(o.out));
  WriteSimulateReport(out, spec, ptrs);
  out.Commit();
  PrintWarnings(out);

  const SimulateRun& main_run = runs[0].kind == kind ? runs[0] : runs[1];
  if (o.json) {
    std::cout << DumpJson(SimulateJson(spec, main_run)) << "\n";
  } else {
    const std::string arm = run_case.plant.Label();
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
