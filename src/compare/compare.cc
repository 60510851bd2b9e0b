#include "compare/compare.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "common/error.h"
#include "common/cluster.h"
#include "common/lanes.h"
#include "common/parallel.h"
#include "common/random.h"
#include "cost/metric_key.h"

namespace armtune {
namespace {

struct Scenario {
  std::string name, description;
  nlohmann::json settings;
  int draws = 0;  // 0 = deterministic
  std::function<RunCase(long draw)> make;
};

RunOutcome Outcome(const SimResult& r) {
  RunOutcome out;
  out.ok = r.status.ok();
  out.reason = r.status.reason;
  out.metrics = r.metrics;
  return out;
}

RunOutcome RunOne(const GainSet& row, const RunCase& c, GridObserver* obs) { return Outcome(SimulateCase(c, row.gains, obs)); }


std::vector<Scenario> MakeScenarios(const RunCase& base, const CompareSpec& cs, const UncertaintySpec& uncertainty,
                                    const std::vector<CompareScenario>& names, const JVec& paper_peak) {
  std::vector<Scenario> out;
  for (const CompareScenario name : names) {
    switch (name) {
    case CompareScenario::kNominal: {
      out.push_back({"nominal", "the problem as written", {}, 0, [base](long) { return base; }});
      break;
    }
    case CompareScenario::kSampled: {
      for (double hz : cs.sample_rates_hz) {
        RunCase c = base;
        c.sim.mode = SimMode::kSampled;
        c.sim.sample_time_s = 1.0 / hz;
        out.push_back({fmt::format("sampled-{:g}hz", hz),
                       fmt::format("sampled-data control at {:g} Hz with zero-order hold", hz),
                       {{"sample_time", c.sim.sample_time_s}}, 0, [c](long) { return c; }});
      }
      break;
    }
    case CompareScenario::kPaperPrinted: {
      RunCase c = base;
      try {
        c.plant = base.plant.WithDynamicsModel(DynamicsModel::kPaperPrinted, "--scenarios paper-printed");
      } catch (const InputError& e) {
        // Eq. 16's misprint belongs to the built-in arm's equations; a URDF arm has none.
        if (names == AllCompareScenarios()) continue;  // dropped from the default list
        throw InputError(fmt::format("{} (choose from nominal, sampled, torque-limit, mismatch, noise)", e.what()));
      }
      out.push_back({"paper-printed", "the plant follows eq. 16 as printed (misprinted C2)", {}, 0,
                     [c](long) { return c; }});
      break;
    }
    case CompareScenario::kTorqueLimit: {
      RunCase c = base;
      c.limits.max_abs = cs.torque_limit ? *cs.torque_limit : JVec(cs.torque_limit_ratio * paper_peak);
      std::vector<double> lim(c.limits.max_abs.begin(), c.limits.max_abs.end());
      // Two decimals, as the paper's arm needs; small wrist limits in significant digits.
      const bool tiny = c.limits.max_abs.minCoeff() < 0.1;
      out.push_back({"torque-limit",
                     tiny ? fmt::format("actuators saturate at +-{:.3g} N m", fmt::join(lim, " / +-"))
                          : fmt::format("actuators saturate at +-{:.2f} N m", fmt::join(lim, " / +-")),
                     {{"torque_limit", lim}}, 0, [c](long) { return c; }});
      break;
    }
    case CompareScenario::kMismatch: {
      const double payload = base.plant.PayloadMax(uncertainty);
      const double tm = uncertainty.mass_tolerance, tl = base.plant.LengthTolerance(uncertainty);
      const std::uint64_t seed = cs.seed;
      out.push_back({"mismatch",
                     fmt::format("{}; the controller keeps the nominal model ({} draws)", base.plant.DescribeDraw(uncertainty),
                                 cs.draws),
                     {{"draws", cs.draws}, {"mass_tolerance", tm}, {"length_tolerance", tl}, {"payload_max", payload},
                      {"seed", seed}},
                     cs.draws, [base, uncertainty, seed](long d) {
                       return DrawCase(base, uncertainty, seed, d, PlantStream::kValidation);
                     }});
      break;
    }
    case CompareScenario::kNoise: {
      RunCase c = base;
      c.sim.mode = SimMode::kSampled;
      c.sim.sample_time_s = 1.0 / cs.noise_rate_hz;
      c.sim.noise_q_std = cs.noise_q_rad;
      c.sim.noise_dq_std = cs.noise_dq_rad_s;
      c.sim.noise_seed = cs.seed;
      out.push_back({"noise",
                     fmt::format("sampled at {:g} Hz, Gaussian measurement noise sd {:g} rad on q and {:g} rad/s on dq",
                                 cs.noise_rate_hz, cs.noise_q_rad, cs.noise_dq_rad_s),
                     {{"sample_time", c.sim.sample_time_s}, {"noise_q", cs.noise_q_rad}, {"noise_dq", cs.noise_dq_rad_s},
                      {"seed", cs.seed}},
                     0, [c](long) { return c; }});
      break;
    }
    }
  }
  return out;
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

CompareResult RunCompare(const RunCase& base, const CompareSpec& spec, const UncertaintySpec& uncertainty,
                         const std::vector<GainSet>& rows,
                         const std::vector<CompareScenario>& names, int threads, bool record_nominal,
                         const std::atomic<bool>* stop) {
  CompareResult res;
  res.rows = rows;
  // The paper gains' peak torque per joint (for the default torque limit).
  JVec paper_peak = JVec::Constant(base.joints(), std::numeric_limits<double>::infinity());
  for (const GainSet& g : rows) {
    if (g.source != "paper") continue;
    const RunOutcome o = RunOne(g, base, nullptr);
    if (o.ok) paper_peak = paper_peak.cwiseMin(o.metrics.peak_torque_per_joint);
  }
  const std::vector<Scenario> scen = MakeScenarios(base, spec, uncertainty, names, paper_peak);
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
  // Bad gains or settings throw InputError from the runs; anything else is a
  // defect and propagates as what it is.
  auto run_fixed = [&](const Task& t) {
    GridObserver* obs = record_nominal && scen[t.s].name == "nominal" ? &res.nominal_trajectories[t.row] : nullptr;
    res.scenarios[t.s].runs[t.row] = RunOne(rows[t.row], scen[t.s].make(t.draw), obs);
  };
  // The fixed scenarios (a few runs each, the nominal one recording its
  // trajectories) on this process's threads, on every rank alike; the Monte
  // Carlo draws as the batch (common/cluster.h: spread over the ranks under
  // MPI), gathered in task order.
  // A batch item is kLanes consecutive draws of one row and scenario, which
  // SimulateCases runs in SIMD lanes where it can (the same numbers as one
  // by one).
  std::vector<size_t> fixed, mc_tasks;
  for (size_t i = 0; i < tasks.size(); ++i)
    if (tasks[i].draw < 0) fixed.push_back(i);
    else if (tasks[i].draw % kLanes == 0) mc_tasks.push_back(i);  // the first draw of an item
  ParallelFor(static_cast<long>(fixed.size()), threads, [&](long k) {
    if (stop && stop->load()) return;
    run_fixed(tasks[fixed[static_cast<size_t>(k)]]);
  });
  auto item_size = [&](const Task& t) { return std::min<long>(kLanes, scen[t.s].draws - t.draw); };
  std::vector<std::vector<RunOutcome>> drawn =
      cluster::DistributedMap<std::vector<RunOutcome>>(static_cast<long>(mc_tasks.size()), threads, [&](long k) {
        const Task& t = tasks[mc_tasks[static_cast<size_t>(k)]];
        std::vector<RunOutcome> outcomes(static_cast<size_t>(item_size(t)));
        if (stop && stop->load()) return outcomes;
        std::vector<RunCase> cases;
        for (long d = t.draw; d < t.draw + item_size(t); ++d) cases.push_back(scen[t.s].make(d));
        const std::vector<SimResult> runs = SimulateCases(cases, rows[t.row].gains);
        for (size_t j = 0; j < runs.size(); ++j) outcomes[j] = Outcome(runs[j]);
        return outcomes;
      });
  for (size_t k = 0; k < mc_tasks.size(); ++k) {
    const Task& t = tasks[mc_tasks[k]];
    for (size_t j = 0; j < drawn[k].size(); ++j)
      res.scenarios[t.s].samples[t.row][static_cast<size_t>(t.draw) + j] = std::move(drawn[k][j]);
  }
  if (stop && stop->load()) {
    res.interrupted = true;
    return res;
  }
  for (ScenarioResult& sr : res.scenarios) {
    if (!sr.monte_carlo) continue;
    for (const auto& draws : sr.samples) sr.summary.push_back(SummarizeDraws(draws));
  }
  return res;
}

McSummary SummarizeDraws(const std::vector<RunOutcome>& draws) {
  McSummary m;
  m.draws = static_cast<int>(draws.size());
  for (const RunOutcome& o : draws) {
    m.completed += o.ok;
    m.settled += o.ok && o.metrics.settling_time.has_value();
    if (o.ok) m.has_final = o.metrics.has_final_value;
  }
  for (MetricKey k : AllMetricKeys()) {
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
  return m;
}

}  // namespace armtune
