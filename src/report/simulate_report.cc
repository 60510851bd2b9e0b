#include "report/simulate_report.h"

#include <type_traits>

#include <fmt/format.h>

#include "cost/metric_key.h"
#include "io/json_file.h"

#include "report/gains_json.h"
#include "report/gnuplot.h"

namespace armtune {

nlohmann::json SimulateJson(const ProblemSpec& spec, const SimulateRun& run) {
  nlohmann::json j;
  j["problem"] = spec.source;
  j["controller"] = std::string(ToString(run.kind));
  j["model"] = run.model;
  const Arm arm = spec.Plant();
  j.update(arm.IdentityKeys(Arm::ReportKeys::kFileAndJoints));
  j["mode"] = std::string(ToString(run.config.mode));
  j["gains"] = GainsToJson(run.gains);
  j["metrics"] = run.result.status.ok() ? MetricsToJson(run.result.metrics) : nlohmann::json(nullptr);
  j["rhs_evals"] = run.result.rhs_evals;
  // A run that used up its right-hand-side budget stopped; it did not diverge.
  const SimStatusCode code = run.result.status.code;
  j["diverged"] = code == SimStatusCode::kDiverged;
  j["status"] = code == SimStatusCode::kCompleted ? "completed" : code == SimStatusCode::kDiverged ? "diverged" : "budget_exceeded";
  return j;
}

namespace {
std::string Num(double v, int prec = 6) { return fmt::format("{:.{}f}", v, prec); }
std::string Opt(const std::optional<double>& v) { return v ? Num(*v, 3) : std::string("not settled"); }
}  // namespace

std::string MetricsTable(const std::vector<const SimulateRun*>& runs) {
  std::vector<std::pair<std::string, std::vector<std::string>>> rows;
  int nj = 2;
  for (const SimulateRun* r : runs)
    if (r->result.status.ok()) nj = r->result.metrics.joints;
  // Per-joint values joined by " / ".
  const std::string per_joint = nj == 2 ? "  joint 1 / joint 2" : fmt::format("  joint 1 / ... / joint {}", nj);
  auto joined = [](int n, auto cell) {
    std::string out;
    for (int i = 0; i < n; ++i) out += (i ? " / " : "") + cell(i);
    return out;
  };
  auto add = [&](std::string name, auto fn) {
    std::vector<std::string> cells;
    for (const SimulateRun* r : runs)
      cells.push_back(r->result.status.ok() ? fn(r->result.metrics)
                                            : fmt::format("{} at t = {:.3f} s",
                                                          r->result.status.code == SimStatusCode::kBudgetExceeded
                                                              ? "RHS budget exhausted"
                                                              : "diverged",
                                                          r->result.status.t));
    rows.emplace_back(std::move(name), std::move(cells));
  };
  // A reference without a final value (sine) has no settling time or overshoot.
  const std::string na = "n/a (no final value)";
  VisitMetricMembers([&](MetricKey key, auto scalar, auto... joint_member) {
    const int digits = key == MetricKey::kOvershoot || key == MetricKey::kControlEnergy ? 4 : 6;
    auto cell = [&](const auto& v) {
      if constexpr (std::is_same_v<std::remove_cvref_t<decltype(v)>, double>) return Num(v, digits);
      else return Opt(v);
    };
    auto undefined = [&](const Metrics& m) { return !m.has_final_value && NeedsFinalValue(key); };
    add(fmt::format("{} [{}]", ToString(key), UnitOf(key)),
        [&](const Metrics& m) { return undefined(m) ? na : cell(m.*scalar); });
    ([&](auto p) {
      add(per_joint, [&](const Metrics& m) {
        return undefined(m) ? na : joined(m.joints, [&](int i) { return cell(JointValue(m.*p, i)); });
      });
    }(joint_member), ...);
  });
  std::vector<std::string> evals;
  for (const SimulateRun* r : runs) evals.push_back(fmt::format("{}", r->result.rhs_evals));
  rows.emplace_back("rhs_evals", evals);

  size_t w0 = 6;
  std::vector<size_t> w(runs.size());
  for (size_t c = 0; c < runs.size(); ++c) w[c] = runs[c]->label.size();
  for (const auto& [name, cells] : rows) {
    w0 = std::max(w0, name.size());
    for (size_t c = 0; c < cells.size(); ++c) w[c] = std::max(w[c], cells[c].size());
  }
  std::string out = fmt::format("{:<{}}", "metric", w0);
  for (size_t c = 0; c < runs.size(); ++c) out += fmt::format("  {:>{}}", runs[c]->label, w[c]);
  out += "\n";
  for (const auto& [name, cells] : rows) {
    out += fmt::format("{:<{}}", name, w0);
    for (size_t c = 0; c < cells.size(); ++c) out += fmt::format("  {:>{}}", cells[c], w[c]);
    out += "\n";
  }
  return out;
}

void WriteSimulateReport(ReportFolder& out, const ProblemSpec& spec, const std::vector<const SimulateRun*>& runs) {
  nlohmann::json all = nlohmann::json::array();
  std::vector<PlotSeries> series;
  for (const SimulateRun* r : runs) {
    const std::string csv = fmt::format("trajectory-{}.csv", ToString(r->kind));
    out.Write(csv, r->trajectory.ToCsv());
    nlohmann::json j = SimulateJson(spec, *r);
    j["label"] = r->label;
    j["rtol"] = r->config.rtol;
    j["atol"] = r->config.atol;
    j["metric_step"] = r->config.metric_step_s;
    if (r->config.mode == SimMode::kSampled) j["sample_time"] = r->config.sample_time_s;
    if (!r->result.status.ok()) j["status"] = {{"t", r->result.status.t}, {"reason", r->result.status.reason}};
    all.push_back(j);
    series.push_back({csv, r->label});
  }
  out.Write("metrics.json", DumpJson(all, 2) + "\n");
  out.Write("problem.resolved.toml", DumpResolvedProblem(spec));
  const std::string title = fmt::format("{}: {}, mode {}, rtol {:g}, atol {:g}", spec.name, runs.front()->arm,
                                        ToString(runs.front()->config.mode), runs.front()->config.rtol,
                                        runs.front()->config.atol);
  out.Figure(ResponseFigure(series, "response.png", title, spec.task.reference != ReferenceKind::kStep, spec.joints()));
}

}  // namespace armtune
