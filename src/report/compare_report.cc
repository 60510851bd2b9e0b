#include "report/compare_report.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cost/metric_key.h"
#include "io/json_file.h"
#include "report/gains_json.h"

namespace armtune {
namespace {

// The row of the paper's gains for the same controller as `row`, if any.
const GainSet* PaperRowOf(const CompareResult& r, size_t row, size_t* index) {
  for (size_t k = 0; k < r.rows.size(); ++k)
    if (r.rows[k].source == "paper" && r.rows[k].kind == r.rows[row].kind) return *index = k, &r.rows[k];
  return nullptr;
}
const RunOutcome* PaperRun(const CompareResult& r, const ScenarioResult& s, size_t row) {
  size_t k;
  return PaperRowOf(r, row, &k) && !s.runs.empty() ? &s.runs[k] : nullptr;
}
const McSummary* PaperSummary(const CompareResult& r, const ScenarioResult& s, size_t row) {
  size_t k;
  return PaperRowOf(r, row, &k) && !s.summary.empty() ? &s.summary[k] : nullptr;
}

nlohmann::json Change(double v, double ref) {
  if (!std::isfinite(v) || !std::isfinite(ref)) return nullptr;
  return {{"abs", v - ref}, {"pct", ref != 0 ? FiniteOrNull(100.0 * (v - ref) / ref) : nlohmann::json(nullptr)}};
}



}  // namespace

nlohmann::json SettledShareJson(const McSummary& m) {
  return m.has_final ? nlohmann::json(static_cast<double>(m.settled) / std::max(1, m.draws)) : nlohmann::json(nullptr);
}

std::string SettledShareText(const McSummary& m) {
  return m.has_final ? fmt::format("{:.1f}%", 100.0 * m.settled / std::max(1, m.draws)) : std::string("n/a");
}

nlohmann::json SummaryStatsJson(const McSummary& m) {
  nlohmann::json med, p95, worst;
  const std::vector<MetricKey> keys = AllMetricKeys();
  for (size_t k = 0; k < keys.size(); ++k) {
    const std::string key(ToString(keys[k]));
    med[key] = FiniteOrNull(m.metric[k].median);
    p95[key] = FiniteOrNull(m.metric[k].p95);
    worst[key] = FiniteOrNull(m.metric[k].worst);
  }
  return {{"median", med}, {"p95", p95}, {"worst", worst}};
}

nlohmann::json CompareJson(const ProblemSpec& spec, const CompareResult& r) {
  nlohmann::json j;
  j["command"] = "compare";
  j["problem"] = {{"source", spec.source}, {"name", spec.name}, {"sha256", spec.IdentityHash()}};
  const Arm plant = spec.Plant();
  j["model"] = plant.dynamics_name();
  j.update(plant.IdentityKeys(Arm::ReportKeys::kFile));
  j["rows"] = nlohmann::json::array();
  for (const GainSet& g : r.rows)
    j["rows"].push_back({{"label", g.label}, {"source", g.source}, {"controller", ToString(g.kind)}, {"gains", GainsToJson(g.gains)}});
  const std::vector<MetricKey> keys = AllMetricKeys();
  j["scenarios"] = nlohmann::json::array();
  for (const ScenarioResult& s : r.scenarios) {
    nlohmann::json sj{{"name", s.name}, {"description", s.description}, {"settings", s.settings}, {"monte_carlo", s.monte_carlo}};
    sj["results"] = nlohmann::json::array();
    for (size_t row = 0; row < r.rows.size(); ++row) {
      nlohmann::json e{{"row", r.rows[row].label}};
      if (!s.monte_carlo) {
        const RunOutcome& o = s.runs[row];
        e["ok"] = o.ok;
        if (!o.ok) e["reason"] = o.reason;
        e["metrics"] = o.ok ? MetricsToJson(o.metrics) : nlohmann::json(nullptr);
        const RunOutcome* p = PaperRun(r, s, row);
        nlohmann::json ch;
        for (MetricKey k : keys)
          ch[std::string(ToString(k))] = o.ok && p && p->ok ? Change(MetricValue(o.metrics, k), MetricValue(p->metrics, k))
                                                           : nlohmann::json(nullptr);
        e["change_vs_paper"] = ch;
      } else {
        const McSummary& m = s.summary[row];
        e["draws"] = m.draws;
        e["completed"] = m.completed;
        e["settled_share"] = SettledShareJson(m);
        e.update(SummaryStatsJson(m));
        nlohmann::json ch;
        const McSummary* p = PaperSummary(r, s, row);
        for (size_t k = 0; k < keys.size(); ++k)
          ch[std::string(ToString(keys[k]))] = p ? Change(m.metric[k].median, p->metric[k].median) : nlohmann::json(nullptr);
        e["median_change_vs_paper"] = ch;
      }
      sj["results"].push_back(e);
    }
    j["scenarios"].push_back(sj);
  }
  return j;
}

namespace {
// The table's metrics; a tracking reference adds its error measures, and a
// sine drops settling time and overshoot (no final value).
std::vector<MetricKey> Shown(const ProblemSpec& spec) {
  std::vector<MetricKey> keys = {MetricKey::kIse,          MetricKey::kIae,        MetricKey::kItae,
                                 MetricKey::kSettlingTime, MetricKey::kOvershoot,  MetricKey::kPeakTorque,
                                 MetricKey::kChatteringTv, MetricKey::kControlEnergy};
  if (spec.task.reference != ReferenceKind::kStep) {
    keys.push_back(MetricKey::kMaxError);
    keys.push_back(MetricKey::kRmsError);
  }
  if (spec.task.reference == ReferenceKind::kSine) std::erase_if(keys, NeedsFinalValue);
  return keys;
}
std::string Cell(double v, double ref, bool show_change) {
  if (!std::isfinite(v)) return "not settled";
  std::string c = fmt::format("{:.4g}", v);
  if (show_change && std::isfinite(ref) && ref != 0) c += fmt::format(" ({:+.1f}%)", 100 * (v - ref) / ref);
  return c;
}
}  // namespace

std::string CompareMarkdown(const ProblemSpec& spec, const CompareResult& r) {
  std::string md = fmt::format("# Comparison: {}\n\nProblem `{}`. Every metric is lower-is-better; "
                               "(±%) is the change against the {} gains of the same controller in the same scenario.\n",
                               spec.name, spec.source, spec.reference_possessive());
  const std::vector<MetricKey> kShown = Shown(spec);
  std::string head = "| gain set |";
  std::string rule = "|---|";
  for (MetricKey k : kShown) {
    head += fmt::format(" {} [{}] |", ToString(k), UnitOf(k));
    rule += "---|";
  }
  for (const ScenarioResult& s : r.scenarios) {
    md += fmt::format("\n## {}\n\n{}.\n\n", s.name, s.description);
    if (!s.monte_carlo) {
      md += head + "\n" + rule + "\n";
      for (size_t row = 0; row < r.rows.size(); ++row) {
        const RunOutcome& o = s.runs[row];
        const RunOutcome* p = PaperRun(r, s, row);
        md += fmt::format("| {} |", r.rows[row].label);
        for (MetricKey k : kShown) {
          if (!o.ok) { md += fmt::format(" {} |", o.reason); continue; }
          const double ref = p && p->ok ? MetricValue(p->metrics, k) : std::nan("");
          md += fmt::format(" {} |", Cell(MetricValue(o.metrics, k), ref, r.rows[row].source != "paper"));
        }
        md += "\n";
      }
    } else {
      md += "Median / 95th percentile / worst over the draws; settled = share of draws that settle.\n\n";
      md += "| gain set | settled |";
      for (MetricKey k : kShown) md += fmt::format(" {} [{}] |", ToString(k), UnitOf(k));
      md += "\n|---|---|";
      for (size_t i = 0; i < kShown.size(); ++i) md += "---|";
      md += "\n";
      const std::vector<MetricKey> keys = AllMetricKeys();
      for (size_t row = 0; row < r.rows.size(); ++row) {
        const McSummary& m = s.summary[row];
        md += fmt::format("| {} | {} |", r.rows[row].label, SettledShareText(m));
        for (MetricKey k : kShown) {
          const size_t idx = static_cast<size_t>(std::find(keys.begin(), keys.end(), k) - keys.begin());
          const MetricSummary& x = m.metric[idx];
          md += fmt::format(" {} / {} / {} |", Cell(x.median, 0, false), Cell(x.p95, 0, false), Cell(x.worst, 0, false));
        }
        md += "\n";
      }
    }
  }
  md += "\n## Figures\n\n![nominal responses](response.png)\n\n";
  if (std::any_of(r.scenarios.begin(), r.scenarios.end(), [](const auto& s) { return s.monte_carlo; }))
    md += "![Monte Carlo](montecarlo.png)\n";
  return md;
}

std::string CompareCsv(const CompareResult& r) {
  std::string csv = "scenario,gain_set,statistic,metric,value\n";
  const std::vector<MetricKey> keys = AllMetricKeys();
  auto v = [](double x) { return std::isfinite(x) ? fmt::format("{:.10g}", x) : std::string(""); };
  for (const ScenarioResult& s : r.scenarios) {
    for (size_t row = 0; row < r.rows.size(); ++row) {
      const std::string lead = fmt::format("{},\"{}\",", s.name, r.rows[row].label);
      if (!s.monte_carlo) {
        for (MetricKey k : keys)
          csv += lead + "value," + std::string(ToString(k)) + "," +
                 (s.runs[row].ok ? v(MetricValue(s.runs[row].metrics, k)) : std::string("")) + "\n";
      } else {
        const McSummary& m = s.summary[row];
        csv += lead + "settled_share,," + (m.has_final ? v(static_cast<double>(m.settled) / std::max(1, m.draws)) : std::string("")) + "\n";
        for (size_t k = 0; k < keys.size(); ++k)
          for (const auto& [stat, x] : {std::pair{"median", m.metric[k].median}, std::pair{"p95", m.metric[k].p95},
                                        std::pair{"worst", m.metric[k].worst}})
            csv += lead + stat + "," + std::string(ToString(keys[k])) + "," + v(x) + "\n";
      }
    }
  }
  return csv;
}


void WriteCompareReport(ReportFolder& out, const ProblemSpec& spec, const CompareResult& res) {
  std::vector<PlotSeries> series;
  for (size_t k = 0; k < res.rows.size(); ++k) {
    if (res.nominal_trajectories.size() <= k || res.nominal_trajectories[k].rows().empty()) continue;
    const std::string csv = fmt::format("trajectory-{}.csv", k + 1);
    out.Write(csv, res.nominal_trajectories[k].ToCsv());
    series.push_back({csv, res.rows[k].label});
  }
  if (!series.empty()) out.Figure(ResponseFigure(series, "response.png", spec.name + ": nominal responses",
                                                  spec.task.reference != ReferenceKind::kStep, spec.joints()));
  for (const ScenarioResult& s : res.scenarios) {
    if (!s.monte_carlo) continue;
    const bool has_final = spec.task.reference != ReferenceKind::kSine;
    std::string mc = BoxPlotHeader(has_final);
    for (size_t k = 0; k < s.samples.size(); ++k)
      for (const RunOutcome& x : s.samples[k])
        if (x.ok) mc += BoxPlotRow(k, x.metrics);
    out.Write("montecarlo.csv", mc);
    std::vector<std::string> labels;
    for (const GainSet& g : res.rows) labels.push_back(g.label);
    out.Figure(BoxPlotFigure("montecarlo.png", "montecarlo.csv", labels, spec.name + ": " + s.description, has_final));
  }
  out.Write("compare.csv", CompareCsv(res));
  out.Write("compare.md", out.WithFigureNotes(CompareMarkdown(spec, res)));
  out.Write("compare.json", DumpJson(CompareJson(spec, res), 2) + "\n");
}

}  // namespace armtune
