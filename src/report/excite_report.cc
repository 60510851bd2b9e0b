#include "report/excite_report.h"

#include <fmt/format.h>

#include "io/json_file.h"
#include "report/gnuplot.h"
#include "report/matrix_json.h"

namespace armtune {
namespace {

std::vector<double> Std(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

Eigen::VectorXd MaxAbs(const Eigen::MatrixXd& m) { return m.cwiseAbs().colwise().maxCoeff().transpose(); }

}  // namespace

nlohmann::json ExcitationJson(const ProblemSpec& spec, const ident::Excitation& e) {
  nlohmann::json j;
  j["armtune"] = ARMTUNE_VERSION;
  j["kind"] = "excitation";
  j["problem"] = {{"source", spec.source}, {"sha256", spec.IdentityHash()}};
  j.update(spec.Plant().IdentityKeys(Arm::ReportKeys::kChain));
  j["settings"] = {{"harmonics", e.spec.harmonics},   {"base_frequency", e.spec.base_frequency},
                   {"duration", e.spec.Duration()},   {"rate_hz", e.spec.rate_hz},
                   {"max_evals", e.spec.max_evals},   {"seed", e.spec.seed}};
  j["fourier"] = {{"base_hz", e.trajectory.base_hz}, {"a", MatrixRowsJson(e.trajectory.a)}, {"b", MatrixRowsJson(e.trajectory.b)},
                  {"q0", Std(e.trajectory.q0)}};
  j["limits"] = {{"lower", Std(e.lower)}, {"upper", Std(e.upper)}, {"max_velocity", Std(e.max_velocity)},
                 {"max_acceleration", Std(e.max_acceleration)}};
  j["reached"] = {{"min_q", Std(e.q.colwise().minCoeff().transpose())},
                  {"max_q", Std(e.q.colwise().maxCoeff().transpose())},
                  {"max_abs_dq", Std(MaxAbs(e.dq))},
                  {"max_abs_ddq", Std(MaxAbs(e.ddq))}};
  j["base_parameters"] = e.base_parameters;
  j["condition_number"] = e.condition;
  j["random_condition_number"] = e.random_condition;
  j["start_condition_number"] = e.start_condition;
  j["evaluations"] = e.evaluations;
  j["samples"] = e.t.size();
  return j;
}

std::string ExcitationSummary(const ProblemSpec& spec, const ident::Excitation& e) {
  const std::vector<std::string> joints = spec.joint_names();
  std::string s = fmt::format("{} ({}): exciting trajectory of {} s, {} harmonics of {:g} Hz, {} samples\n", spec.name,
                              spec.source, e.spec.Duration(), e.spec.harmonics, e.spec.base_frequency, e.t.size());
  s += fmt::format("condition number of the base regressor ({} base parameters): {:.4g}; a random feasible trajectory's "
                   "(median of 10): {:.4g} ({:.2f} x); {} evaluations\n\n",
                   e.base_parameters, e.condition, e.random_condition, e.condition / e.random_condition, e.evaluations);
  s += fmt::format("{:<12} {:>22} {:>22} {:>18} {:>20}\n", "joint", "q range [rad]", "limits [rad]", "max |dq| / limit",
                   "max |ddq| / limit");
  const Eigen::VectorXd vq = MaxAbs(e.dq), aq = MaxAbs(e.ddq);
  for (size_t k = 0; k < joints.size(); ++k) {
    const long j = static_cast<long>(k);
    s += fmt::format("{:<12} {:>22} {:>22} {:>18} {:>20}\n", joints[k],
                     fmt::format("[{:.3f}, {:.3f}]", e.q.col(j).minCoeff(), e.q.col(j).maxCoeff()),
                     fmt::format("[{:.3f}, {:.3f}]", e.lower[j], e.upper[j]),
                     fmt::format("{:.3f} / {:.3g}", vq[j], e.max_velocity[j]),
                     fmt::format("{:.3f} / {:.3g}", aq[j], e.max_acceleration[j]));
  }
  return s;
}

void WriteExciteReport(ReportFolder& out, const ProblemSpec& spec, const ident::Excitation& e) {
  const long n = e.q.cols();
  std::string csv = "t";
  for (const char* p : {"q", "dq", "ddq"})
    for (long j = 1; j <= n; ++j) csv += fmt::format(",{}{}", p, j);
  csv += "\n";
  for (long i = 0; i < e.t.size(); ++i) {
    csv += fmt::format("{:.17g}", e.t[i]);
    for (const Eigen::MatrixXd* m : {&e.q, &e.dq, &e.ddq})
      for (long j = 0; j < n; ++j) csv += fmt::format(",{:.17g}", (*m)(i, j));
    csv += "\n";
  }
  out.Write("trajectory.csv", csv);
  out.Write("excitation.json", DumpJson(ExcitationJson(spec, e), 2) + "\n");
  out.Write("problem.resolved.toml", DumpResolvedProblem(spec, true));
  std::string md = fmt::format("# Exciting trajectory: {}\n\n", spec.name);
  md += "```\n" + ExcitationSummary(spec, e) + "```\n\n";
  md += "`trajectory.csv` is the run for the robot (t, q, dq, ddq at every sample) and a `[task] reference = \"csv\"` file "
        "for `armtune simulate`. Log q and tau while the robot runs it, then `armtune identify --log`.\n\n"
        "![the trajectory](trajectory.png)\n";
  out.Write("report.md", out.WithFigureNotes(md));
  GnuplotScript gp("trajectory.png", 1100, 700);
  gp << "set key outside right\nset grid\nset multiplot layout 3,1 title "
     << GnuplotScript::Str(fmt::format("{}: exciting trajectory", spec.name)) << "\n";
  const std::vector<std::string> joints = spec.joint_names();
  const char* labels[] = {"q [rad]", "dq [rad/s]", "ddq [rad/s^2]"};
  for (int g = 0; g < 3; ++g) {
    gp << fmt::format("set ylabel '{}'\n", labels[g]);
    if (g == 2) gp << "set xlabel 't [s]'\n";
    gp << "plot ";
    for (long j = 0; j < n; ++j)
      gp << fmt::format("{}'trajectory.csv' using 1:{} every ::1 with lines lw 1.5 title {}", j ? ", " : "", 2 + g * n + j,
                        GnuplotScript::Str(joints[static_cast<size_t>(j)]));
    gp << "\n";
  }
  gp << "unset multiplot\n";
  out.Figure(gp);
}

}  // namespace armtune
