#include "report/pareto_report.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cost/metric_key.h"
#include "io/json_file.h"
#include "report/gains_json.h"
#include "tune/gain_codec.h"

namespace armtune {
namespace {

// The evolutionary front's file: front-<algorithm>.csv.
std::string EvolutionCsv(const ParetoResult& r) {
  return r.evolution_front.empty() ? std::string() : "front-" + r.evolution_front.front().method + ".csv";
}

std::string Row(const FrontPoint& p, const GainCodec& codec, bool on_front) {
  std::string s;
  for (double v : codec.GainValues(p.x.data())) s += fmt::format("{:.10g},", v);
  for (double v : p.f) s += fmt::format("{:.10g},", v);
  for (MetricKey k : AllMetricKeys()) {
    const double v = MetricValue(p.metrics, k);
    s += p.feasible && std::isfinite(v) ? fmt::format("{:.10g},", v) : std::string(",");
  }
  return s + fmt::format("{},{},{},{}\n", p.rank, p.feasible ? 1 : 0, on_front ? 1 : 0, p.method);
}

GnuplotScript FrontFigure(const ParetoResult& r, const std::string& title, const std::vector<std::string>& names,
                          const std::string& ref_label) {
  const size_t m = r.objectives.size(), ng = names.size();
  GnuplotScript s("front.png", 1200, 900);
  s << "set grid\nset key top right\n";
  const size_t panels = m == 2 ? 1 : m * (m - 1) / 2;
  if (panels > 1) s << fmt::format("set multiplot layout {},{} title {}\n", panels > 3 ? 2 : 1, panels > 3 ? 3 : panels, GnuplotScript::Str(title));
  else s << "set title " + GnuplotScript::Str(title) + "\n";
  for (size_t a = 0; a < m; ++a)
    for (size_t b = a + 1; b < m; ++b) {
      const size_t ca = ng + 1 + a, cb = ng + 1 + b;  // columns of the objectives in front.csv
      const std::string xa(ToString(r.objectives[a])), yb(ToString(r.objectives[b]));
      // Zoomed to the hypervolume reference box (the region of interest);
      // the csv files hold the points beyond it.
      s << fmt::format("set xlabel '{}'\nset ylabel '{}'\nset xrange [0:{:.6g}]\nset yrange [0:{:.6g}]\n", xa, yb,
                       1.05 * r.ref_point[a], 1.05 * r.ref_point[b]);
      const size_t feasible = ng + m + AllMetricKeys().size() + 2;
      s << "plot ";
      if (!r.evolution_front.empty())
        s << fmt::format("'population.csv' using (column({2})==1 ? ${0} : 1/0):{1} every ::1 with points pt 7 ps 0.5 lc rgb '#bbbbbb' title 'final population', \\\n"
                         "     {3} using {0}:{1} every ::1 with points pt 7 ps 0.6 lc rgb '#7fa7df' title 'front of {4}', \\\n",
                         ca, cb, feasible, GnuplotScript::Str(EvolutionCsv(r)), r.evolution_front.front().method);
      if (!r.eps_front.empty())
        s << fmt::format("     'front-eps.csv' using {}:{} every ::1 with points pt 2 ps 1.5 lw 2 lc rgb '#cc3333' title 'epsilon-constraint points', \\\n", ca, cb);
      s << fmt::format("     'front.csv' using {}:{} every ::1 with lines lw 2 lc rgb '#1f5fbf' title 'the front (union of both)', \\\n", ca, cb);
      s << fmt::format("     '-' using 1:2 with points pt 3 ps 3 lw 2 lc rgb 'black' title '{} gains', \\\n"
                       "     '-' using 1:2 with points pt 6 ps 3 lw 2 lc rgb '#22aa22' title 'knee'\n"
                       "{:.10g},{:.10g}\ne\n", ref_label, r.paper[a], r.paper[b]);
      if (r.knee >= 0) s << fmt::format("{:.10g},{:.10g}\n", r.front[static_cast<size_t>(r.knee)].f[a], r.front[static_cast<size_t>(r.knee)].f[b]);
      s << "e\n";
    }
  if (panels > 1) s << "unset multiplot\n";
  return s;
}

}  // namespace

nlohmann::json ParetoJson(const ProblemSpec& spec, ControllerKind kind, const ParetoResult& r) {
  auto point = [&](const FrontPoint& p) {
    nlohmann::json f;
    for (size_t i = 0; i < r.objectives.size(); ++i) f[std::string(ToString(r.objectives[i]))] = p.f[i];
    return nlohmann::json{{"gains", GainsToJson(p.gains)}, {"objectives", f}, {"metrics", MetricsToJson(p.metrics)},
                          {"rank", p.rank}, {"feasible", p.feasible}, {"method", p.method}};
  };
  nlohmann::json j;
  j["command"] = "pareto";
  j["problem"] = {{"source", spec.source}, {"name", spec.name}, {"sha256", spec.IdentityHash()}};
  j["controller"] = std::string(ToString(kind));
  std::vector<std::string> names;
  for (MetricKey k : r.objectives) names.emplace_back(ToString(k));
  j["objectives"] = names;
  j["settings"] = r.settings;
  j["paper"] = nlohmann::json::object();
  for (size_t i = 0; i < names.size(); ++i) j["paper"][names[i]] = r.paper[i];
  j["reference_point"] = r.ref_point;
  j["reference_point_rule"] = fmt::format("{:g} x the {} gains' objectives", spec.pareto.ref_factor, spec.reference_label());
  j["hypervolume"] = r.hypervolume;
  j["hypervolume_history"] = r.hv_history;
  j["front_size_history"] = r.front_size_history;
  j["evaluations"] = r.evaluations;
  j["front"] = nlohmann::json::array();  // the union; per-method fronts are in front-<method>.csv
  for (const auto& p : r.front) j["front"].push_back(point(p));
  j["front_rule"] = "the non-dominated union of every method's front; each point names the method that found it";
  nlohmann::json by = nlohmann::json::object();
  if (!r.evolution_front.empty())
    by[r.evolution_front.front().method] = {{"hypervolume", r.evolution_hypervolume}, {"points", r.evolution_front.size()},
                                            {"share_of_front", r.hypervolume > 0 ? r.evolution_hypervolume / r.hypervolume : 0.0}};
  if (!r.eps_front.empty())
    by["eps-constraint"] = {{"hypervolume", r.eps_hypervolume}, {"points", r.eps_front.size()},
                            {"share_of_front", r.hypervolume > 0 ? r.eps_hypervolume / r.hypervolume : 0.0}};
  j["by_method"] = by;
  j["knee"] = r.knee >= 0 ? nlohmann::json(r.knee) : nlohmann::json(nullptr);
  j["best_under"] = r.best_under >= 0 ? nlohmann::json(r.best_under) : nlohmann::json(nullptr);
  nlohmann::json dom{{"dominated", r.dominates_paper >= 0}};
  if (r.dominates_paper >= 0) {
    dom["by_front_point"] = r.dominates_paper;
    for (size_t i = 0; i < names.size(); ++i) {
      const double v = r.front[static_cast<size_t>(r.dominates_paper)].f[i];
      dom["improvement"][names[i]] = {{"abs", r.paper[i] - v}, {"pct", 100.0 * (r.paper[i] - v) / r.paper[i]}};
    }
  }
  j["paper_dominated"] = dom;
  return j;
}


nlohmann::json ParetoFrontJson(const ProblemSpec& spec, ControllerKind kind, const ParetoResult& r,
                               const nlohmann::json& libraries) {
  nlohmann::json j = ParetoJson(spec, kind, r);
  j["libraries"] = libraries;
  j["threads_do_not_change_results"] = true;
  return j;
}

namespace {
// pareto.md before its figure notes: the run, each method's share of the
// front, and the decision support (the reference gains, the knee, best_under).
std::string ParetoMarkdown(const ProblemSpec& spec, ControllerKind kind, const ParetoResult& r) {
  const ParetoSpec& ps = spec.pareto;
  std::vector<std::string> on;
  for (MetricKey k : ps.objectives) on.emplace_back(ToString(k));
  std::string md = fmt::format("# Pareto front: {} — {}\n\nObjectives {} (all minimized), algorithm `{}`, pop {}, gens {}, seed {}, "
                               "{} evaluations.{}\n\n",
                               spec.name, ToString(kind), fmt::join(on, " vs "), ToString(ps.algorithm), ps.pop, ps.gens, ps.seed, r.evaluations,
                               r.interrupted ? fmt::format(" **Stopped by {}: the front found until then.**",
                                                           r.stopped_by.empty() ? "Ctrl-C" : r.stopped_by)
                                             : std::string());
  md += fmt::format("The front ({} points, `front.csv`) is the non-dominated union of every method's front. Its hypervolume "
                    "is {:.6g} against the reference point ({:.6g}) = {:g} x the {} gains' objectives.\n",
                    r.front.size(), r.hypervolume, fmt::join(r.ref_point, ", "), ps.ref_factor, spec.reference_label());
  if (!r.evolution_front.empty())
    md += fmt::format("- {} (`{}`): {} points, hypervolume {:.6g} ({:.4f} of the front's).\n", r.evolution_front.front().method,
                      EvolutionCsv(r), r.evolution_front.size(), r.evolution_hypervolume,
                      r.hypervolume > 0 ? r.evolution_hypervolume / r.hypervolume : 0.0);
  if (!r.eps_front.empty())
    md += fmt::format("- epsilon-constraint (`front-eps.csv`): {} points, hypervolume {:.6g} ({:.4f} of the front's).\n",
                      r.eps_front.size(), r.eps_hypervolume, r.hypervolume > 0 ? r.eps_hypervolume / r.hypervolume : 0.0);
  auto desc = [&](const FrontPoint& p) {
    std::string s;
    for (size_t i = 0; i < on.size(); ++i) s += fmt::format("{}{} = {:.4f}", i ? ", " : "", on[i], p.f[i]);
    return s + "; gains " + DumpJson(GainsToJson(p.gains));
  };
  md += "\n## Decision support\n\n";
  md += fmt::format("- Paper gains: {}.\n", [&] {
    std::string s;
    for (size_t i = 0; i < on.size(); ++i) s += fmt::format("{}{} = {:.4f}", i ? ", " : "", on[i], r.paper[i]);
    return s;
  }());
  if (r.dominates_paper >= 0) {
    const FrontPoint& d = r.front[static_cast<size_t>(r.dominates_paper)];
    std::string imp;
    for (size_t i = 0; i < on.size(); ++i)
      imp += fmt::format("{}{} {:.1f}% lower", i ? ", " : "", on[i], 100 * (r.paper[i] - d.f[i]) / r.paper[i]);
    md += fmt::format("- **The {} gains are dominated** (by front point {}, the most balanced of those that dominate them): {}. "
                      "That point: {}.\n", spec.reference_possessive(), r.dominates_paper, imp, desc(d));
  } else {
    md += fmt::format("- The {} gains are not dominated by any front point.\n", spec.reference_possessive());
  }
  if (r.knee >= 0) md += fmt::format("- Knee point (front point {}): {}.\n", r.knee, desc(r.front[static_cast<size_t>(r.knee)]));
  if (!ps.best_under.empty())
    md += r.best_under >= 0 ? fmt::format("- Lowest {} under the [pareto] best_under limits: {}.\n", on[0], desc(r.front[static_cast<size_t>(r.best_under)]))
                            : "- No front point meets the [pareto] best_under limits.\n";
  md += "\n## Figures\n\n![front](front.png)\n";
  md += r.hv_history.empty() ? "\n*(no hypervolume figure: no generation ran)*\n" : "\n![hypervolume](hypervolume.png)\n";
  md += r.knee >= 0 ? "\n![knee response](response.png)\n" : "\n*(no knee response figure: the front has no knee point)*\n";
  return md;
}
}  // namespace

std::string WriteParetoReport(ReportFolder& out, const ProblemSpec& spec, ControllerKind kind, const ParetoResult& r,
                              const PairedRuns* knee, const nlohmann::json& libraries, const nlohmann::json& timing) {
  const ParetoSpec& ps = spec.pareto;
  const GainCodec codec(spec.PaperGains(kind), spec.tuning);
  std::string header;
  for (const auto& n : codec.names()) header += n + ",";
  for (MetricKey k : ps.objectives) header += "objective_" + std::string(ToString(k)) + ",";
  for (MetricKey k : AllMetricKeys()) header += std::string(ToString(k)) + ",";
  header += "rank,feasible,on_front,method\n";
  auto on_front = [&](const FrontPoint& p) {
    return std::any_of(r.front.begin(), r.front.end(), [&](const FrontPoint& q) { return q.x == p.x; });
  };
  auto file = [&](const std::vector<FrontPoint>& pts) {
    std::string csv = header;
    for (const auto& p : pts) csv += Row(p, codec, on_front(p));
    return csv;
  };
  const nlohmann::json j = ParetoFrontJson(spec, kind, r, libraries);
  out.Write("front.csv", file(r.front));
  out.Write("population.csv", file(r.population));
  if (!r.evolution_front.empty()) out.Write(EvolutionCsv(r), file(r.evolution_front));
  if (!r.eps_front.empty()) out.Write("front-eps.csv", file(r.eps_front));
  std::string hv = "generation,hypervolume,front_size\n";
  for (size_t g = 0; g < r.hv_history.size(); ++g) hv += fmt::format("{},{:.10g},{}\n", g + 1, r.hv_history[g], r.front_size_history[g]);
  out.Write("hypervolume.csv", hv);
  const std::string title = fmt::format("{}: {} Pareto front (inside the hypervolume reference box)", spec.name, ToString(kind));
  out.Figure(FrontFigure(r, title, codec.names(), spec.reference_label()));
  if (!r.hv_history.empty()) {
    GnuplotScript hvs("hypervolume.png", 900, 500);
    hvs << "set grid\nset xlabel 'generation'\nset ylabel 'hypervolume'\n"
        << "set title " + GnuplotScript::Str(title + ": hypervolume per generation") + "\n"
        << "plot 'hypervolume.csv' using 1:2 every ::1 with lines lw 2 notitle\n";
    out.Figure(hvs);
  }
  if (knee) {
    out.Write("trajectory-paper.csv", knee->paper_trajectory.ToCsv());
    out.Write("trajectory-knee.csv", knee->other_trajectory.ToCsv());
    out.Figure(ResponseFigure({{"trajectory-paper.csv", spec.reference_label() + " gains"}, {"trajectory-knee.csv", "knee point"}}, "response.png",
                              title + ": response of the knee point", spec.task.reference != ReferenceKind::kStep,
                              spec.joints()));
  }
  const std::string md = out.WithFigureNotes(ParetoMarkdown(spec, kind, r));
  out.Write("pareto.md", md);
  out.Write("timing.json", DumpJson(timing, 2) + "\n");
  out.Write("front.json", DumpJson(j, 2) + "\n");
  return md;
}


}  // namespace armtune
