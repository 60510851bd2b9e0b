#include "report/tune_report.h"

#include <cmath>
#include <thread>

#include <tuple>

#include <fmt/format.h>

#include "common/error.h"
#include "common/fast_math.h"
#include "cost/metric_key.h"
#include "report/compare_report.h"
#include "report/gains_json.h"
#include "io/json_file.h"
#include "report/gnuplot.h"
#include "sim/trajectory_recorder.h"

namespace armtune {
namespace {

std::string Fixed(const nlohmann::json& v, int prec = 6) {
  if (v.is_null()) return "—";
  if (v.is_array()) {
    std::string out;
    for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + Fixed(v[i], prec);
    return out;
  }
  return fmt::format("{:.{}f}", v.get<double>(), prec);
}
nlohmann::json SummaryJson(const McSummary& m) {
  nlohmann::json j = SummaryStatsJson(m);
  j["runs"] = m.draws;
  j["completed"] = m.completed;
  j["settled_share"] = SettledShareJson(m);
  return j;
}

nlohmann::json MetricsOrNull(const SimResult& r) {
  return r.status.ok() ? MetricsToJson(r.metrics) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json RobustJson(const ProblemSpec& spec, const Objective& obj, const RobustCheck& c) {
  const RobustSpec& r = spec.tuning.robust;
  const UncertaintySpec& u = spec.uncertainty;
  const Arm plant = spec.Plant();  // the draws perturb this arm (what they apply, not what the file says)
  nlohmann::json j;
  j["settings"] = {{"draws", r.draws}, {"aggregate", ToString(r.aggregate)}, {"alpha", r.alpha},
                   {"include_nominal", r.include_nominal}, {"validate_draws", r.validate_draws}, {"seed", r.seed},
                   {"sample_rates_hz", r.sample_rates_hz},
                   {"uncertainty", {{"mass_tolerance", u.mass_tolerance}, {"length_tolerance", plant.LengthTolerance(u)},
                                    {"payload_max", plant.PayloadMax(u)}}}};
  j["training"] = {{"runs", obj.plant_set().cases.size()},
                   {"stream", "training (plants 0..draws-1), plus the nominal plant"},
                   {"aggregate", {{"paper", MetricsToJson(obj.paper().metrics)},
                                  {"tuned", c.tuned_aggregate.ok ? MetricsToJson(c.tuned_aggregate.metrics) : nlohmann::json(nullptr)}}},
                   {"paper", SummaryJson(c.train_paper)},
                   {"tuned", SummaryJson(c.train_tuned)}};
  const ScenarioResult& v = c.validation.scenarios.at(0);
  j["validation"] = {{"plants", r.validate_draws},
                     {"stream", "validation (never seen by the optimizer; the stream of compare's mismatch scenario)"},
                     {"paper", SummaryJson(v.summary.at(0))},
                     {"tuned", SummaryJson(v.summary.at(1))}};
  return j;
}

nlohmann::json TuneReportJson(const TuneReportInput& in) {
  const Objective& obj = *in.objective;
  const TuneResult& res = *in.result;
  const ProblemSpec& s = *in.problem;
  nlohmann::json j;
  j["armtune_version"] = ARMTUNE_VERSION;
  j["command"] = "tune";
  j["problem"] = EmbeddedProblemJson(s);
  j["problem"]["resolved"] = DumpResolvedProblem(s);
  j["controller"] = std::string(ToString(obj.kind()));
  const Arm plant = s.Plant();
  j["model"] = plant.dynamics_name();
  j.update(plant.IdentityKeys(Arm::ReportKeys::kChain));
  j["mode"] = std::string(ToString(s.sim.mode));
  j["simulation"] = {{"duration", s.sim.duration_s}, {"rtol", s.sim.rtol}, {"atol", s.sim.atol},
                     {"metric_step", s.sim.metric_step_s}, {"sample_time", s.sim.sample_time_s},
                     {"max_rhs_evals_per_candidate", obj.sim_config().max_rhs_evals}};
  nlohmann::json cost = nlohmann::json::array(), cons = nlohmann::json::array(), vars = nlohmann::json::array();
  for (const CostTerm& t : s.tuning.cost) cost.push_back({{"metric", ToString(t.metric)}, {"weight", t.weight}});
  for (size_t i = 0; i < s.tuning.constraints.size(); ++i) {
    const MetricLimit& c = s.tuning.constraints[i];
    nlohmann::json e{{"metric", ToString(c.metric)}, {"limit", obj.limits()[i]}};
    if (c.relative) e["ratio_to_paper"] = c.value;
    cons.push_back(e);
  }
  const std::vector<double> start = obj.start();
  for (int i = 0; i < obj.num_params(); ++i) {
    const bool lg = obj.codec().log_scaled(i);
    auto unit = [&](double v) { return lg ? FastExp10(v) : v; };
    vars.push_back({{"name", obj.codec().names()[i]}, {"scale", lg ? "log10" : "linear"},
                    {"lower", unit(obj.codec().lower()[i])}, {"upper", unit(obj.codec().upper()[i])},
                    {"start", unit(start[i])}});
  }
  j["tuning"] = {{"cost", cost}, {"constraints", cons}, {"decision_variables", vars},
                 {"cost_definition", "sum of weight * metric / metric(paper gains)"}};
  j["optimizer"] = res.settings;
  j["seed"] = in.seed;
  j["evaluations"] = res.evaluations;
  j["stop_reason"] = StopSummary(res.restart_stops);
  j["interrupted"] = res.interrupted;
  j["feasible"] = res.found_feasible;
  j["gains"] = {{"paper", GainsToJson(obj.paper_gains())}, {"tuned", GainsToJson(res.gains)}};
  const Evaluation& ref = obj.paper();
  if (obj.robust())  // the nominal plant's metrics; the training aggregate is in robust.training
    j["metrics"] = {{"paper", MetricsOrNull(in.nominal->paper)}, {"tuned", MetricsOrNull(in.nominal->other)}};
  else
    j["metrics"] = {{"paper", MetricsToJson(ref.metrics)},
                    {"tuned", res.best.ok ? MetricsToJson(res.best.metrics) : nlohmann::json(nullptr)}};
  if (in.robust) j["robust"] = RobustJson(s, obj, *in.robust);
  j["cost"] = {{"paper", ref.cost}, {"tuned", FiniteOrNull(res.best.cost)}};
  nlohmann::json cj = nlohmann::json::array();
  const auto names = obj.ConstraintNames();
  for (size_t k = 0; k < names.size(); ++k) {
    const bool is_settle = k + 1 == names.size();
    nlohmann::json e{{"name", names[k]},
                     {"g_paper", FiniteOrNull(ref.g[k])},
                     {"g_tuned", res.best.ok ? FiniteOrNull(res.best.g[k]) : nlohmann::json(nullptr)},
                     {"satisfied", res.best.ok && res.best.g[k] <= 0}};
    if (!is_settle) e["binding"] = res.best.ok && res.best.g[k] >= -1e-3;
    cj.push_back(e);
  }
  j["constraints"] = cj;
  nlohmann::json sens = nlohmann::json::array();
  for (const Sensitivity& x : in.sensitivity)
    sens.push_back({{"constraint", x.constraint}, {"binding", x.binding}, {"cost_with_limit_x1.1", FiniteOrNull(x.relaxed_cost)}});
  j["sensitivity"] = sens;
  if (!in.sensitivity_skipped.empty()) j["sensitivity_skipped"] = in.sensitivity_skipped;
  j["libraries"] = in.libraries;
  return j;
}

std::string TuneReportMarkdown(const TuneReportInput& in, const nlohmann::json& j) {
  const Objective& obj = *in.objective;
  std::string md = fmt::format("# Tuning report: {} — {}\n\n", j["problem"]["name"].get<std::string>(),
                               j["controller"].get<std::string>());
  const std::string arm = in.problem->Plant().Describe();
  md += fmt::format("Problem `{}` (sha256 `{}`), {}, mode `{}`, rtol {:g}, atol {:g}, metric step {:g} s.\n\n",
                    j["problem"]["source"].get<std::string>(), j["problem"]["sha256"].get<std::string>().substr(0, 16),
                    arm, j["mode"].get<std::string>(), in.problem->sim.rtol,
                    in.problem->sim.atol, in.problem->sim.metric_step_s);
  md += fmt::format("Optimizer `{}`, seed {}, {} evaluations, stop: {}{}. Result: **{}**.\n\n",
                    j["optimizer"]["optimizer"].get<std::string>(), in.seed, in.result->evaluations,
                    StopSummary(in.result->restart_stops), in.result->interrupted ? " (INTERRUPTED: best so far)" : "",
                    in.result->found_feasible ? "feasible" : "no feasible point found");
  const std::string ref_label = in.problem->reference_label();
  md += fmt::format("## Gains\n\n| gain | {} | tuned |\n|---|---|---|\n", ref_label);
  const auto& gr = j["gains"]["paper"];
  const auto& gt = j["gains"]["tuned"];
  for (auto it = gr.begin(); it != gr.end(); ++it)
    md += fmt::format("| {} | {} | {} |\n", it.key(), Fixed(*it, 4), Fixed(gt[it.key()], 4));
  md += fmt::format("\n## Metrics\n\n| metric | {} | tuned | change |\n|---|---|---|---|\n", ref_label);
  const auto& mr = j["metrics"]["paper"];
  const auto& mt = j["metrics"]["tuned"];
  for (MetricKey k : AllMetricKeys()) {
    const std::string key(ToString(k));
    const nlohmann::json& a = mr[key];
    const nlohmann::json b = mt.is_null() ? nlohmann::json(nullptr) : mt[key];
    std::string change = "—";
    if (a.is_number() && b.is_number() && a.get<double>() != 0)
      change = fmt::format("{:+.1f}%", 100.0 * (b.get<double>() - a.get<double>()) / a.get<double>());
    md += fmt::format("| {} | {} | {} | {} |\n", key, Fixed(a), Fixed(b), change);
  }
  md += fmt::format("\n## Constraints (g = metric / limit − 1, satisfied when ≤ 0)\n\n| constraint | {} g | tuned g | binding |\n|---|---|---|---|\n",
                    ref_label);
  for (const auto& c : j["constraints"])
    md += fmt::format("| {} | {} | {} | {} |\n", c["name"].get<std::string>(), Fixed(c["g_paper"], 4),
                      Fixed(c["g_tuned"], 4), c.contains("binding") ? (c["binding"].get<bool>() ? "yes" : "no") : "");
  if (!in.sensitivity_skipped.empty())
    md += fmt::format("\n## Sensitivity\n\nNot run: {}.\n", in.sensitivity_skipped);
  if (!j["sensitivity"].empty()) {
    md += fmt::format("\n## Sensitivity: the cost if one limit were 10% looser (tuned cost {})\n\n"
                      "| constraint | binding | cost with limit × 1.1 |\n|---|---|---|\n",
                      Fixed(j["cost"]["tuned"], 4));
    for (const auto& s : j["sensitivity"])
      md += fmt::format("| {} | {} | {} |\n", s["constraint"].get<std::string>(), s["binding"].get<bool>() ? "yes" : "no",
                        Fixed(s["cost_with_limit_x1.1"], 4));
  }
  if (j.contains("robust")) {
    const auto& rb = j["robust"];
    const auto& st = rb["settings"];
    md += fmt::format("\n## Robustness: training and unseen validation plants\n\n"
                      "Training: {} runs (the nominal plant{} and {} plants of the training stream), aggregate `{}`"
                      " (alpha {}); every candidate met the same plants. Validation: {} plants of a stream the optimizer "
                      "never saw (seed {}; {}). Metrics above are the nominal plant's.\n\n",
                      rb["training"]["runs"].get<long>(), st["include_nominal"].get<bool>() ? "" : " excluded", st["draws"].get<int>(),
                      st["aggregate"].get<std::string>(), st["alpha"].get<double>(), st["validate_draws"].get<int>(),
                      st["seed"].get<std::uint64_t>(), in.problem->Plant().DrawBounds(in.problem->uncertainty));
    md += fmt::format("| | training: {0} | training: tuned | validation: {0} | validation: tuned |\n|---|---|---|---|---|\n",
                      ref_label);
    auto share = [&](const nlohmann::json& x) {
      return x["settled_share"].is_null() ? std::string("n/a") : fmt::format("{:.1f}%", 100.0 * x["settled_share"].get<double>());
    };
    md += fmt::format("| settled | {} | {} | {} | {} |\n", share(rb["training"]["paper"]), share(rb["training"]["tuned"]),
                      share(rb["validation"]["paper"]), share(rb["validation"]["tuned"]));
    for (const char* stat : {"median", "p95", "worst"})
      for (const char* key : {"ise", "settling_time", "peak_torque", "chattering_tv"})
        md += fmt::format("| {} {} | {} | {} | {} | {} |\n", stat, key, Fixed(rb["training"]["paper"][stat][key], 4),
                          Fixed(rb["training"]["tuned"][stat][key], 4), Fixed(rb["validation"]["paper"][stat][key], 4),
                          Fixed(rb["validation"]["tuned"][stat][key], 4));
  }
  md += "\n## Figures\n\n![" + ref_label + " vs tuned](response.png)\n\n![convergence](convergence.png)\n\n";
  if (j.contains("robust")) md += "![training and validation plants](robust.png)\n\n";
  md += "Verify this report: `armtune verify report.json`. Simulate the tuned gains: "
        "`armtune simulate --problem " + in.problem->source + " --controller " + std::string(ToString(obj.kind())) +
        " --gains report.json`.\n";
  return md;
}

void WriteTuneReport(ReportFolder& out, const TuneReportInput& in, const nlohmann::json& timing) {
  const nlohmann::json j = TuneReportJson(in);
  const Objective& obj = *in.objective;
  std::string hist = "eval,restart,cost,max_violation,feasible,best_feasible\n";
  auto num = [](double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : std::string("NaN"); };
  for (const HistoryPoint& h : in.result->history)
    hist += fmt::format("{},{},{},{},{},{}\n", h.eval, h.restart, num(h.cost), num(h.max_violation), h.feasible ? 1 : 0,
                        num(h.best_feasible));
  out.Write("history.csv", hist);
  out.Write("trajectory-paper.csv", in.nominal->paper_trajectory.ToCsv());
  out.Write("trajectory-tuned.csv", in.nominal->other_trajectory.ToCsv());
  const std::string ctrl(ToString(obj.kind()));
  const std::string ref_label = in.problem->reference_label();
  out.Figure(ResponseFigure({{"trajectory-paper.csv", ctrl + " (" + ref_label + " gains)"}, {"trajectory-tuned.csv", ctrl + " (tuned)"}},
                            "response.png", in.problem->name + ": " + ref_label + " vs tuned " + ctrl,
                            in.problem->task.reference != ReferenceKind::kStep, in.problem->joints()));
  GnuplotScript conv("convergence.png", 1000, 600);
  conv << "set grid\nset logscale y\nset key top right\n"
       << "set title " +
              GnuplotScript::Str(fmt::format("{}: convergence of {} ({})", in.problem->name, ctrl,
                                             j["optimizer"]["optimizer"].get<std::string>())) +
              "\n"
       << "set xlabel 'evaluation'\nset ylabel " + GnuplotScript::Str("cost (1 = " + ref_label + " gains)") + "\n"
          "plot 'history.csv' using 1:($5==1 ? $3 : 1/0) every ::1 with points pt 7 ps 0.3 lc rgb '#9999cc' title 'feasible evaluations', \\\n"
          "     'history.csv' using 1:6 every ::1 with lines lw 2 lc rgb '#cc3333' title 'best feasible so far'\n";
  out.Figure(conv);
  if (in.robust) {
    const bool has_final = in.problem->task.reference != ReferenceKind::kSine;
    std::string csv = BoxPlotHeader(has_final);
    const ScenarioResult& v = in.robust->validation.scenarios.at(0);
    const std::vector<RunOutcome>* groups[] = {&in.robust->train_paper_runs, &in.robust->train_tuned_runs, &v.samples[0],
                                               &v.samples[1]};
    for (size_t g = 0; g < 4; ++g)
      for (const RunOutcome& x : *groups[g])
        if (x.ok) csv += BoxPlotRow(g, x.metrics);
    out.Write("robust.csv", csv);
    out.Figure(BoxPlotFigure("robust.png", "robust.csv",
                             {ref_label + ", training", "tuned, training", ref_label + ", validation", "tuned, validation"},
                             in.problem->name + ": " + ctrl + ", training plants and unseen validation plants", has_final));
  }
  out.Write("timing.json", DumpJson(timing, 2) + "\n");
  out.Write("report.md", out.WithFigureNotes(TuneReportMarkdown(in, j)));
  out.Write("report.json", DumpJson(j, 2) + "\n");
}

ProblemSpec ParseEmbeddedProblem(const nlohmann::json& problem, const std::string& where, const std::string& what_report) {
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw InputError(fmt::format("{}: not {} ({})", where, what_report, what));
  };
  need(problem.is_object() && problem.contains("text") && problem["text"].is_string() && problem.contains("source") &&
           problem["source"].is_string(),
       "no embedded problem");
  const std::string text = problem["text"].get<std::string>();
  // The files the problem refers to, embedded so that verify reads none.
  ProblemAttachments files;
  for (auto [key, slot, what] : {std::tuple{"reference_csv", &files.reference_csv, "the reference CSV's text"},
                                 std::tuple{"robot_urdf", &files.robot_urdf, "the robot's URDF text"},
                                 std::tuple{"nominal_urdf", &files.nominal_urdf, "the nominal model's URDF text"},
                                 std::tuple{"identified_draws", &files.identified_draws, "the identified arm's distribution"}}) {
    if (!problem.contains(key)) continue;
    need(problem[key].is_string(), fmt::format("problem.{}: expected {}", key, what));
    *slot = problem[key].get<std::string>();
  }
  // Nothing outside the report is read, and an error in the embedded problem
  // names the report (the file it was once read from may be gone, or another).
  files.sealed = true;
  const std::string source = problem["source"].get<std::string>();
  try {
    return ParseProblem(text, source, files);
  } catch (const InputError& e) {
    std::string msg = e.what();
    if (msg.rfind(source, 0) == 0) msg = msg.substr(source.size());
    if (msg.rfind(": ", 0) == 0) msg = msg.substr(2);
    throw InputError(fmt::format("{}: its embedded problem (problem.text, once read from {}): {}", where, source, msg));
  }
}

nlohmann::json EmbeddedProblemJson(const ProblemSpec& s) {
  nlohmann::json j = {{"source", s.source}, {"name", s.name}, {"sha256", s.IdentityHash()}, {"text", s.text}};
  if (!s.csv_text.empty()) j["reference_csv"] = s.csv_text;
  if (!s.urdf_text.empty()) j["robot_urdf"] = s.urdf_text;
  if (!s.nominal_urdf_text.empty()) j["nominal_urdf"] = s.nominal_urdf_text;
  if (s.uncertainty.draws) j["identified_draws"] = s.uncertainty.draws->text;
  return j;
}

ParsedTuneReport ParseTuneReport(const nlohmann::json& r, const std::string& where) try {
  auto need = [&](bool ok, const char* what) {
    if (!ok) throw InputError(fmt::format("{}: not a tuning report ({})", where, what));
  };
  need(r.is_object() && r.contains("command") && r["command"].is_string() && r["command"] == "tune",
       "\"command\" is not \"tune\"");
  need(r.contains("problem") && r["problem"].is_object() && r["problem"].contains("text") && r["problem"]["text"].is_string() &&
           r["problem"].contains("sha256") && r["problem"].contains("source") && r["problem"]["source"].is_string(),
       "no embedded problem");
  need(r.contains("gains") && r["gains"].is_object() && r["gains"].contains("paper") && r["gains"].contains("tuned"),
       "no gains");
  need(r.contains("metrics") && r["metrics"].is_object() && r["metrics"].contains("paper") && r["metrics"].contains("tuned"),
       "no metrics");
  ControllerKind kind = ControllerKind::kPidSmc;
  need(r.contains("controller") && r["controller"].is_string() && ParseControllerKind(r["controller"].get<std::string>(), &kind),
       "no controller");
  ProblemSpec spec = ParseEmbeddedProblem(r["problem"], where, "a tuning report");
  const ControllerGains paper = GainsFromJson(r["gains"]["paper"], kind, where + " gains.paper", spec.joints());
  const ControllerGains tuned = GainsFromJson(r["gains"]["tuned"], kind, where + " gains.tuned", spec.joints());
  return {std::move(spec), kind, paper, tuned};
} catch (const nlohmann::json::exception& e) {
  throw InputError(fmt::format("{}: not a tuning report ({})", where, e.what()));
}

}  // namespace armtune
