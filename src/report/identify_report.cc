#include "report/identify_report.h"

#include <cmath>

#include <fmt/format.h>

#include <filesystem>

#include "io/json_file.h"
#include "io/toml_archive.h"
#include "model/chain_arm.h"
#include "report/gnuplot.h"
#include "report/matrix_json.h"
#include "report/tune_report.h"

namespace armtune {
namespace {

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json PerJoint(const std::vector<std::string>& joints, const Eigen::VectorXd& v) {
  nlohmann::json j = nlohmann::json::object();
  if (v.size() == 0) return nullptr;
  for (size_t k = 0; k < joints.size(); ++k) j[joints[k]] = Number(v[static_cast<long>(k)]);
  return j;
}

std::string Cell(double v, const char* fmt_spec = "{:.6g}") {
  return std::isfinite(v) ? fmt::format(fmt::runtime(fmt_spec), v) : "—";
}

// The physically consistent fit's part of the report.
nlohmann::json ConsistentJson(const ident::Identification& id, const std::vector<std::string>& joints) {
  const ident::ConsistentFit& c = *id.consistent;
  // The coordinates the fit searched and their covariance: what
  // [uncertainty] identified draws from (model/uncertainty.h).
  const nlohmann::json theta_cov = c.theta_covariance.size() > 0 ? MatrixRowsJson(c.theta_covariance) : nlohmann::json(nullptr);
  nlohmann::json params = nlohmann::json::array();
  for (size_t k = 0; k < id.names.size(); ++k)
    params.push_back({{"name", id.names[k]},
                      {"value", c.pi[static_cast<long>(k)]},
                      {"std_error", Number(c.std_error[static_cast<long>(k)])},
                      {"problem_value", id.prior_pi[static_cast<long>(k)]}});
  return {{"parameters", params},
          {"data_cost", c.data_cost},
          {"prior_cost", c.prior_cost},
          {"iterations", c.iterations},
          {"converged", c.converged},
          {"solver", c.message},
          {"prior_weight", id.spec.prior_weight},
          {"theta", std::vector<double>(c.theta.data(), c.theta.data() + c.theta.size())},
          {"theta_covariance", theta_cov},
          {"residual_rms", PerJoint(joints, id.consistent_train_rms)},
          {"validation_rms", PerJoint(joints, id.consistent_validation_rms)}};
}

}  // namespace

nlohmann::json IdentifyJson(const ProblemSpec& spec, const ident::Identification& id, const nlohmann::json& versions) {
  const std::vector<std::string> joints = spec.joint_names();
  nlohmann::json j;
  j["armtune"] = ARMTUNE_VERSION;
  j["kind"] = "identification";
  j["problem"] = EmbeddedProblemJson(spec);  // what verify identifies again from
  j.update(spec.Plant().IdentityKeys(Arm::ReportKeys::kChain));
  j["libraries"] = versions;
  j["log"] = {{"source", id.log_source}, {"sha256", id.log_sha256}, {"rate_hz", id.rate_hz},
              {"trimmed_each_end", id.trimmed}, {"fit_samples", id.train_samples}};
  if (!id.log_topic.empty()) j["log"]["topic"] = id.log_topic;
  j["validation"] = id.validation_samples > 0
                        ? nlohmann::json{{"source", id.validation_source}, {"samples", id.validation_samples}}
                        : nlohmann::json(nullptr);
  if (id.validation_samples > 0 && !id.validation_sha256.empty()) j["validation"]["sha256"] = id.validation_sha256;
  j["settings"] = {{"cutoff_hz", id.spec.cutoff_hz},
                   {"filter_order", id.spec.filter_order},
                   {"validation_fraction", id.spec.validation_fraction},
                   {"max_relative_std", id.spec.max_relative_std},
                   {"min_speed", id.spec.min_speed}};
  j["standard_parameters"] = id.names;
  nlohmann::json base = nlohmann::json::array();
  for (int i = 0; i < id.base.rank(); ++i) {
    base.push_back({{"name", id.base.expressions[static_cast<size_t>(i)]},
                    {"value", id.fit.beta[i]},
                    {"std_error", Number(id.fit.std_error[i])},
                    {"relative_std", Number(id.relative_std[i])},
                    {"problem_value", id.prior[i]},
                    {"identifiable", static_cast<bool>(id.fit.identifiable[static_cast<size_t>(i)])}});
  }
  j["base_parameters"] = base;
  nlohmann::json poor = nlohmann::json::array();
  for (int i : id.poorly_excited) poor.push_back(id.base.expressions[static_cast<size_t>(i)]);
  j["poorly_excited"] = poor;
  // beta = P pi: which standard parameters each base parameter sums.
  nlohmann::json proj = nlohmann::json::array();
  for (int i = 0; i < id.base.rank(); ++i) {
    nlohmann::json row = nlohmann::json::object();
    for (long p = 0; p < id.base.projection.cols(); ++p)
      if (id.base.projection(i, p) != 0) row[id.names[static_cast<size_t>(p)]] = id.base.projection(i, p);
    proj.push_back(row);
  }
  j["projection"] = proj;
  j["covariance"] = MatrixRowsJson(id.fit.covariance);
  j["consistent"] = id.consistent ? ConsistentJson(id, joints) : nlohmann::json(nullptr);
  j["condition_number"] = Number(id.fit.condition);
  j["noise_std"] = PerJoint(joints, id.fit.noise_std);
  j["residual_rms"] = {{"fit", PerJoint(joints, id.train_rms)}, {"problem_model", PerJoint(joints, id.prior_train_rms)}};
  j["validation_rms"] = {{"fit", PerJoint(joints, id.validation_rms)},
                         {"problem_model", PerJoint(joints, id.prior_validation_rms)}};
  if (id.replay) {  // only then: reports of logs that state no run keep their bytes
    const ident::Replay& r = *id.replay;
    auto stop = [](const std::string& s) { return s.empty() ? nlohmann::json(nullptr) : nlohmann::json(s); };
    j["replay"] = {
        {"log", r.source},
        {"controller", r.controller},
        {"samples", r.samples},
        {"duration_s", r.duration_s},
        {"q_rms",
         {{"identified", PerJoint(joints, r.rms_identified)}, {"problem_model", PerJoint(joints, r.rms_problem)}}},
        {"q_max",
         {{"identified", PerJoint(joints, r.max_identified)}, {"problem_model", PerJoint(joints, r.max_problem)}}},
        {"stopped_early", {{"identified", stop(r.stop_identified)}, {"problem_model", stop(r.stop_problem)}}}};
  }
  return j;
}

std::string IdentifySummary(const ProblemSpec& spec, const ident::Identification& id) {
  const std::vector<std::string> joints = spec.joint_names();
  std::string s = fmt::format("{} ({}): identified from {} ({} samples at {:.6g} Hz)\n", spec.name, spec.source,
                              id.log_source, id.train_samples, id.rate_hz);
  s += fmt::format("{} base parameters of {} standard ones, condition number {}, {} poorly excited\n\n", id.base.rank(),
                   id.names.size(), Cell(id.fit.condition, "{:.4g}"), id.poorly_excited.size());
  const bool val = id.validation_rms.size() > 0;
  s += fmt::format("{:<16} {:>12} {:>14} {:>12}", "torque RMS [N m]", "fit", "problem model", "noise std");
  if (val) s += fmt::format(" {:>12} {:>14}", "validation", "problem model");
  s += "\n";
  for (size_t k = 0; k < joints.size(); ++k) {
    const long j = static_cast<long>(k);
    s += fmt::format("{:<16} {:>12.5g} {:>14.5g} {:>12.5g}", joints[k], id.train_rms[j], id.prior_train_rms[j],
                     id.fit.noise_std[j]);
    if (val) s += fmt::format(" {:>12.5g} {:>14.5g}", id.validation_rms[j], id.prior_validation_rms[j]);
    s += "\n";
  }
  if (val) s += fmt::format("(validation on {})\n", id.validation_source);
  if (id.replay) {
    const ident::Replay& r = *id.replay;
    s += fmt::format("\nclosed-loop replay of the {} log's run ({}, {:.6g} s): q error [mrad]\n", r.source,
                     r.controller, r.duration_s);
    s += fmt::format("{:<16} {:>12} {:>12} {:>14} {:>14}\n", "joint", "RMS, fit", "max, fit", "RMS, problem",
                     "max, problem");
    for (size_t k = 0; k < joints.size(); ++k) {
      const long j = static_cast<long>(k);
      s += fmt::format("{:<16} {:>12} {:>12} {:>14} {:>14}\n", joints[k], Cell(1e3 * r.rms_identified[j], "{:.4g}"),
                       Cell(1e3 * r.max_identified[j], "{:.4g}"), Cell(1e3 * r.rms_problem[j], "{:.4g}"),
                       Cell(1e3 * r.max_problem[j], "{:.4g}"));
    }
    for (auto [stop, model] :
         {std::pair{&r.stop_identified, "identified arm"}, std::pair{&r.stop_problem, "problem model"}})
      if (!stop->empty()) s += fmt::format("(the {}'s run stopped early, {})\n", model, *stop);
  }
  return s;
}

std::string IdentifyMarkdown(const ProblemSpec& spec, const ident::Identification& id) {
  std::string md = fmt::format("# Identification: {}\n\n", spec.name);
  md += fmt::format("Problem `{}`, {}. Log `{}`: {} samples at {:.6g} Hz fitted ({} trimmed at each end by the filter, "
                    "cutoff {:g} Hz, order {}).\n\n",
                    spec.source, spec.Plant().Describe(), id.log_source, id.train_samples, id.rate_hz, id.trimmed,
                    id.spec.cutoff_hz, id.spec.filter_order);
  md += "## Torque residuals\n\n```\n" + IdentifySummary(spec, id) + "```\n\n";
  if (id.replay)
    md += fmt::format(
        "The closed-loop replay above runs the {} log's stated controller and gains on the commanded positions "
        "it recorded, from its first q at rest, on the physically consistent identified arm and on the "
        "problem's model, and compares q with the logged q at each of its {} samples.\n\n",
        id.replay->source, id.replay->samples);
  md += fmt::format("## Base parameters\n\n{} identifiable combinations of the {} standard parameters; condition number "
                    "of the base regressor over the log {}. Relative std = std error / max(|value|, |problem value|); "
                    "above {:g} a parameter is named poorly excited.\n\n",
                    id.base.rank(), id.names.size(), Cell(id.fit.condition, "{:.4g}"), id.spec.max_relative_std);
  md += "| # | base parameter | value | std error | relative std | problem's value |\n|---|---|---|---|---|---|\n";
  for (int i = 0; i < id.base.rank(); ++i) {
    const bool poor = std::find(id.poorly_excited.begin(), id.poorly_excited.end(), i) != id.poorly_excited.end();
    md += fmt::format("| {} | `{}`{} | {:.6g} | {} | {} | {:.6g} |\n", i + 1, id.base.expressions[static_cast<size_t>(i)],
                      !id.fit.identifiable[static_cast<size_t>(i)] ? " (not excited: the problem's value kept)"
                      : poor                                        ? " (poorly excited)"
                                                                    : "",
                      id.fit.beta[i], Cell(id.fit.std_error[i], "{:.3g}"),
                      std::isfinite(id.relative_std[i]) ? fmt::format("{:.2f} %", 100 * id.relative_std[i]) : "—",
                      id.prior[i]);
  }
  if (id.consistent) {
    const ident::ConsistentFit& c = *id.consistent;
    md += fmt::format("\n## Physically consistent standard parameters\n\nEvery link a body that can exist (positive mass, an "
                      "inertia about its centre of mass that is positive definite and satisfies the triangle inequalities), "
                      "fitted by Ceres over each link's log-Cholesky coordinates: the base parameters they imply are at "
                      "Mahalanobis distance² {:.4g} from the estimate above ({} base parameters), the prior (weight {:g}) "
                      "costs {:.4g}. {}\n\n",
                      c.data_cost, id.base.rank(), id.spec.prior_weight, c.prior_cost, c.message);
    if (id.consistent_validation_rms.size() > 0) {
      md += "| joint | validation RMS, consistent model [N m] | base fit | problem model |\n|---|---|---|---|\n";
      const std::vector<std::string> joints = spec.joint_names();
      for (size_t k = 0; k < joints.size(); ++k)
        md += fmt::format("| {} | {:.5g} | {:.5g} | {:.5g} |\n", joints[k], id.consistent_validation_rms[static_cast<long>(k)],
                          id.validation_rms[static_cast<long>(k)], id.prior_validation_rms[static_cast<long>(k)]);
      md += "\n";
    }
    md += "| parameter | value | std error | problem's value |\n|---|---|---|---|\n";
    for (size_t k = 0; k < id.names.size(); ++k)
      md += fmt::format("| `{}` | {:.6g} | {} | {:.6g} |\n", id.names[k], c.pi[static_cast<long>(k)],
                        Cell(c.std_error[static_cast<long>(k)], "{:.3g}"), id.prior_pi[static_cast<long>(k)]);
  }
  md += "\n![measured and predicted torque](torque.png)\n";
  return md;
}

std::optional<IdentifiedModel> IdentifiedProblem(const ProblemSpec& spec, const ident::Identification& id) {
  if (!id.consistent || !spec.robot.urdf) return std::nullopt;
  // The identified arm as a URDF and as a problem on it: the plant and the
  // controller's model alike (no [nominal]), the drives in [robot].
  const int n = spec.joints();
  const ident::ConsistentFit& c = *id.consistent;
  std::vector<std::array<double, 10>> bodies(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < 10; ++i) bodies[static_cast<size_t>(k)][static_cast<size_t>(i)] = c.pi[10 * k + i];
  const JVec armature = c.pi.segment(10 * n, n), damping = c.pi.segment(11 * n, n), friction = c.pi.segment(12 * n, n);
  IdentifiedModel m;
  m.urdf =
      UrdfWithDynamics(spec.urdf_text, *spec.robot.urdf, *spec.robot.base, *spec.robot.tip, bodies, damping, friction);
  ProblemConfig& p = m.config;
  p = spec;
  p.name = spec.name + " (identified)";
  p.robot.urdf = "identified.urdf";
  p.robot.armature = armature, p.robot.damping = damping, p.robot.friction = friction;
  p.nominal.reset();
  // Robust tuning and the mismatch scenario over the arms the data cannot
  // tell apart (SPEC section 14).
  if (c.theta_covariance.size() > 0) {
    p.uncertainty = UncertaintySpec{};
    p.uncertainty.identified = "report.json";
  }
  p.write_identification = true;
  return m;
}

void WriteIdentifyReport(ReportFolder& out, const ProblemSpec& spec, const ident::Identification& id,
                         const nlohmann::json& versions) {
  out.Write("report.json", DumpJson(IdentifyJson(spec, id, versions), 2) + "\n");
  out.Write("report.md", out.WithFigureNotes(IdentifyMarkdown(spec, id)));
  out.Write("problem.resolved.toml", DumpResolvedProblem(spec, true));
  if (std::optional<IdentifiedModel> m = IdentifiedProblem(spec, id)) {
    out.Write("identified.urdf", m->urdf);
    ProblemConfig& p = m->config;
    for (std::optional<std::string>* file : {&p.task.file, &p.task.log})
      if (*file) {  // a csv or log reference, found from the new folder
        namespace fs = std::filesystem;
        const fs::path path = fs::path(spec.source).parent_path() / **file;
        *file = fs::relative(fs::absolute(path), fs::absolute(out.target())).generic_string();
      }
    out.Write("identified.toml", fmt::format("# {} identified from {} by armtune identify (report.json).\n", spec.source,
                                             id.log_source) +
                                     WriteToml(p));
  }
  const long n = id.plot_measured.cols();
  std::string csv = "t";
  for (long j = 1; j <= n; ++j) csv += fmt::format(",tau{0},fit{0},problem{0}", j);
  csv += "\n";
  for (long i = 0; i < id.plot_t.size(); ++i) {
    csv += fmt::format("{:.9g}", id.plot_t[i]);
    for (long j = 0; j < n; ++j)
      csv += fmt::format(",{:.9g},{:.9g},{:.9g}", id.plot_measured(i, j), id.plot_identified(i, j), id.plot_prior(i, j));
    csv += "\n";
  }
  out.Write("torque.csv", csv);
  const std::vector<std::string> joints = spec.joint_names();
  GnuplotScript gp("torque.png", 1200, 260 * static_cast<int>(n) + 80);
  gp << "set key top right\nset grid\n"
     << fmt::format("set multiplot layout {},1 title {}\n", n,
                    GnuplotScript::Str(fmt::format("{}: measured and predicted torque on {}", spec.name, id.plot_source)));
  for (long j = 0; j < n; ++j) {
    gp << fmt::format("set ylabel {}\n", GnuplotScript::Str(fmt::format("{} [N m]", joints[static_cast<size_t>(j)])));
    if (j + 1 == n) gp << "set xlabel 't [s]'\n";
    gp << fmt::format("plot 'torque.csv' every ::1 using 1:{} with lines lc rgb '#aaaaaa' title 'measured', "
                      "'' every ::1 using 1:{} with lines lw 2 lc rgb '#1f77b4' title 'identified', "
                      "'' every ::1 using 1:{} with lines dt 2 lw 2 lc rgb '#d62728' title 'problem model'\n",
                      2 + 3 * j, 3 + 3 * j, 4 + 3 * j);
  }
  gp << "unset multiplot\n";
  out.Figure(gp);
}

}  // namespace armtune
