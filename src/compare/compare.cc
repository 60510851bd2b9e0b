#include "compare/compare.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "common/error.h"
#include "common/parallel.h"
#include "common/random.h"
#include "control/factory.h"
#include "io/gains_json.h"
#include "io/sha256.h"
#include "tune/tuning_spec.h"

namespace armtune {
namespace {

// What one run of one scenario sees.
struct Condition {
  ArmParams plant, nominal;
  TorqueLimits limits;
  SimConfig sim;
};

struct Scenario {
  std::string name, description;
  nlohmann::json settings;
  int draws = 0;  // 0 = deterministic
  std::function<Condition(long draw)> make;
};

RunOutcome RunOne(const ProblemSpec& spec, const GainSet& row, const Condition& c, GridObserver* obs) {
  RunOutcome out;
  const TwoLinkArm plant(c.plant), nominal(c.nominal);
  const auto ctrl = MakeController(nominal, spec.qf, c.limits, row.gains);
  const SimResult r = Simulate(plant, *ctrl, spec.q0, c.sim, obs);
  out.ok = r.status.ok();
  out.reason = r.status.reason;
  out.metrics = r.metrics;
  return out;
}


std::vector<Scenario> MakeScenarios(const ProblemSpec& spec, const std::vector<std::string>& names,
                                    const Vec2& paper_peak) {
  const CompareSpec& cs = spec.compare;
  Condition base{spec.robot, spec.NominalOrRobot(), spec.limits, spec.sim};
  std::vector<Scenario> out;
  for (const std::string& name : names) {
    if (name == "nominal") {
      out.push_back({"nominal", "the problem as written", {}, 0, [base](long) { return base; }});
    } else if (name == "sampled") {
      for (double hz : cs.sample_rates_hz) {
        Condition c = base;
        c.sim.mode = SimMode::kSampled;
        c.sim.sample_time_s = 1.0 / hz;
        out.push_back({fmt::format("sampled-{:g}hz", hz),
                       fmt::format("sampled-data control at {:g} Hz with zero-order hold", hz),
                       {{"sample_time", c.sim.sample_time_s}}, 0, [c](long) { return c; }});
      }
    } else if (name == "paper-printed") {
      Condition c = base;
      c.plant.model = DynamicsModel::kPaperPrinted;
      out.push_back({"paper-printed", "the plant follows eq. 16 as printed (misprinted C2)", {}, 0,
                     [c](long) { return c; }});
    } else if (name == "torque-limit") {
      Condition c = base;
      c.limits.max_abs = cs.torque_limit ? *cs.torque_limit : Vec2(cs.torque_limit_ratio * paper_peak);
      out.push_back({"torque-limit",
                     fmt::format("actuators saturate at +-{:.2f} / +-{:.2f} N m", c.limits.max_abs[0], c.limits.max_abs[1]),
                     {{"torque_limit", {c.limits.max_abs[0], c.limits.max_abs[1]}}}, 0, [c](long) { return c; }});
    } else if (name == "mismatch") {
      const double payload = cs.payload_max ? *cs.payload_max : 0.2 * spec.robot.m[1];
      const double tm = cs.mass_tolerance, tl = cs.length_tolerance;
      const std::uint64_t seed = cs.seed;
      out.push_back({"mismatch",
                     fmt::format("plant masses and lengths x U(1-{0:g}, 1+{0:g}) / U(1-{1:g}, 1+{1:g}), payload U(0, {2:g}) kg "
                                 "on link 2; the controller keeps the nominal model ({3} draws)",
                                 tm, tl, payload, cs.draws),
                     {{"draws", cs.draws}, {"mass_tolerance", tm}, {"length_tolerance", tl}, {"payload_max", payload},
                      {"seed", seed}},
                     cs.draws, [base, tm, tl, payload, seed](long d) {
                       Condition c = base;
                       auto u = [&](int ch) { return 2.0 * Uniform01(seed, d, ch) - 1.0; };
                       for (int i = 0; i < 2; ++i) {
                         c.plant.m[i] *= 1.0 + tm * u(i);
                         c.plant.l[i] *= 1.0 + tl * u(2 + i);
                       }
                       c.plant.m[1] += payload * Uniform01(seed, d, 4);
                       return c;
                     }});
    } else if (name == "noise") {
      Condition c = base;
      c.sim.mode = SimMode::kSampled;
      c.sim.sample_time_s = 1.0 / cs.noise_rate_hz;
      c.sim.noise_q_std = cs.noise_q;
      c.sim.noise_dq_std = cs.noise_dq;
      c.sim.noise_seed = cs.seed;
      out.push_back({"noise",
                     fmt::format("sampled at {:g} Hz, Gaussian measurement noise sd {:g} rad on q and {:g} rad/s on dq",
                                 cs.noise_rate_hz, cs.noise_q, cs.noise_dq),
                     {{"sample_time", c.sim.sample_time_s}, {"noise_q", cs.noise_q}, {"noise_dq", cs.noise_dq},
                      {"seed", cs.seed}},
                     0, [c](long) { return c; }});
    } else {
      throw InputError(fmt::format("--scenarios {}: unknown scenario (expected {})", name,
                                   fmt::join(CompareScenarioNames(), ", ")));
    }
  }
  return out;
}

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

double Percentile(std::vector<double>& v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = p / 100.0 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  const double f = pos - static_cast<double>(lo);
  if (!std::isfinite(v[hi]) || !std::isfinite(v[lo])) return f > 0 ? v[hi] : v[lo];
  return v[lo] + f * (v[hi] - v[lo]);
}

std::vector<GainSet> PaperGainSets(const ProblemSpec& spec) {
  std::vector<GainSet> rows;
  if (spec.pid) rows.push_back({"pid (paper)", "paper", ControllerKind::kPid, *spec.pid});
  if (spec.pid_smc) rows.push_back({"pid-smc (paper)", "paper", ControllerKind::kPidSmc, *spec.pid_smc});
  return rows;
}

CompareResult RunCompare(const ProblemSpec& spec, const std::vector<GainSet>& rows,
                         const std::vector<std::string>& names, int threads, bool record_nominal) {
  CompareResult res;
  res.rows = rows;
  // The paper gains' peak torque per joint (for the default torque limit).
  Vec2 paper_peak(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
  for (const GainSet& g : PaperGainSets(spec)) {
    const RunOutcome o = RunOne(spec, g, {spec.robot, spec.NominalOrRobot(), spec.limits, spec.sim}, nullptr);
    if (o.ok) paper_peak = paper_peak.cwiseMin(o.metrics.peak_torque_per_joint);
  }
  const std::vector<Scenario> scen = MakeScenarios(spec, names, paper_peak);
  res.scenarios.resize(scen.size());
  if (record_nominal) res.nominal_trajectories.resize(rows.size());
  // Flatten (scenario, row, draw) into one task list.
  struct Task { size_t s, row; long draw; };
  std::vector<Task> tasks;
  for (size_t s = 0; s < scen.size(); ++s) {
    ScenarioResult& sr = res.scenarios[s];
    sr.name = scen[s].name;
    sr.description = scen[s].description;
    sr.settings = scen[s].settings;
    sr.monte_carlo = scen[s].draws > 0;
    if (sr.monte_carlo) {
      sr.samples.assign(rows.size(), std::vector<RunOutcome>(static_cast<size_t>(scen[s].draws)));
      for (size_t r = 0; r < rows.size(); ++r)
        for (long d = 0; d < scen[s].draws; ++d) tasks.push_back({s, r, d});
    } else {
      sr.runs.resize(rows.size());
      for (size_t r = 0; r < rows.size(); ++r) tasks.push_back({s, r, -1});
    }
  }
  try {
    ParallelFor(static_cast<long>(tasks.size()), threads, [&](long i) {
      const Task& t = tasks[static_cast<size_t>(i)];
      const Condition c = scen[t.s].make(t.draw);
      if (t.draw < 0) {
        GridObserver* obs = record_nominal && scen[t.s].name == "nominal" ? &res.nominal_trajectories[t.row] : nullptr;
        res.scenarios[t.s].runs[t.row] = RunOne(spec, rows[t.row], c, obs);
      } else {
        res.scenarios[t.s].samples[t.row][static_cast<size_t>(t.draw)] = RunOne(spec, rows[t.row], c, nullptr);
      }
    });
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(e.what());
  }
  const std::vector<MetricKey> keys = AllMetricKeys();
  for (ScenarioResult& sr : res.scenarios) {
    if (!sr.monte_carlo) continue;
    for (const auto& draws : sr.samples) {
      McSummary m;
      m.draws = static_cast<int>(draws.size());
      for (const RunOutcome& o : draws) {
        m.completed += o.ok;
        m.settled += o.ok && o.metrics.settling_time.has_value();
      }
      for (MetricKey k : keys) {
        std::vector<double> v;
        for (const RunOutcome& o : draws)
          if (o.ok) v.push_back(MetricValue(o.metrics, k));
        MetricSummary s;
        std::vector<double> w = v;
        s.median = Percentile(w, 50);
        s.p95 = Percentile(w, 95);
        s.worst = v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
        m.metric.push_back(s);
      }
      sr.summary.push_back(m);
    }
  }
  return res;
}

nlohmann::json CompareJson(const ProblemSpec& spec, const CompareResult& r) {
  nlohmann::json j;
  j["command"] = "compare";
  j["problem"] = {{"source", spec.source}, {"name", spec.name}, {"sha256", Sha256Hex(spec.text)}};
  j["model"] = std::string(ToString(spec.robot.model));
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
        e["settled_share"] = static_cast<double>(m.settled) / std::max(1, m.draws);
        nlohmann::json med, p95, worst, ch;
        const McSummary* p = PaperSummary(r, s, row);
        for (size_t k = 0; k < keys.size(); ++k) {
          const std::string key(ToString(keys[k]));
          med[key] = FiniteOrNull(m.metric[k].median);
          p95[key] = FiniteOrNull(m.metric[k].p95);
          worst[key] = FiniteOrNull(m.metric[k].worst);
          ch[key] = p ? Change(m.metric[k].median, p->metric[k].median) : nlohmann::json(nullptr);
        }
        e["median"] = med;
        e["p95"] = p95;
        e["worst"] = worst;
        e["median_change_vs_paper"] = ch;
      }
      sj["results"].push_back(e);
    }
    j["scenarios"].push_back(sj);
  }
  return j;
}

namespace {
const MetricKey kShown[] = {MetricKey::kIse, MetricKey::kSettlingTime, MetricKey::kOvershoot,
                            MetricKey::kPeakTorque, MetricKey::kChatteringTv, MetricKey::kControlEnergy};
std::string Cell(double v, double ref, bool show_change) {
  if (!std::isfinite(v)) return "not settled";
  std::string c = fmt::format("{:.4g}", v);
  if (show_change && std::isfinite(ref) && ref != 0) c += fmt::format(" ({:+.1f}%)", 100 * (v - ref) / ref);
  return c;
}
}  // namespace

std::string CompareMarkdown(const ProblemSpec& spec, const CompareResult& r) {
  std::string md = fmt::format("# Comparison: {}\n\nProblem `{}`. Every metric is lower-is-better; "
                               "(±%) is the change against the paper's gains of the same controller in the same scenario.\n",
                               spec.name, spec.source);
  std::string head = "| gain set |";
  std::string rule = "|---|";
  for (MetricKey k : kShown) {
    head += fmt::format(" {} |", ToString(k));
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
      for (MetricKey k : kShown) md += fmt::format(" {} |", ToString(k));
      md += "\n|---|---|";
      for (size_t i = 0; i < std::size(kShown); ++i) md += "---|";
      md += "\n";
      const std::vector<MetricKey> keys = AllMetricKeys();
      for (size_t row = 0; row < r.rows.size(); ++row) {
        const McSummary& m = s.summary[row];
        md += fmt::format("| {} | {:.1f}% |", r.rows[row].label, 100.0 * m.settled / std::max(1, m.draws));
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
        csv += lead + "settled_share,," + v(static_cast<double>(m.settled) / std::max(1, m.draws)) + "\n";
        for (size_t k = 0; k < keys.size(); ++k)
          for (const auto& [stat, x] : {std::pair{"median", m.metric[k].median}, std::pair{"p95", m.metric[k].p95},
                                        std::pair{"worst", m.metric[k].worst}})
            csv += lead + stat + "," + std::string(ToString(keys[k])) + "," + v(x) + "\n";
      }
    }
  }
  return csv;
}

}  // namespace armtune
