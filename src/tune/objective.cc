#include "tune/objective.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include <fmt/format.h>

#include "common/cluster.h"
#include "common/error.h"
#include "cost/metric_key.h"
#include "sim/run_case.h"

namespace armtune {

double Evaluation::MaxViolation() const {
  double v = 0;
  for (double gj : g) v = std::max(v, gj);
  return v;
}

namespace {

// Writes e_i(t_k) sqrt(w_k h) of every grid point into a caller-owned buffer,
// w_k = 1/2 at both ends and 1 inside, so the sum of squares is exactly the
// trapezoid ISE of SPEC section 4.
class ErrorResiduals final : public GridObserver {
 public:
  ErrorResiduals(double* r, double h, long n) : r_(r), s_(std::sqrt(h)), end_(std::sqrt(0.5 * h)), n_(n) {}
  void OnBatch(const PointBatch& b) override {
    for (int k = 0; k < b.n; ++k, ++i_) {
      const double w = (i_ == 0 || i_ == n_ - 1) ? end_ : s_;
      for (int j = 0; j < b.nj; ++j) *r_++ = b.e[j][k] * w;
    }
  }

 private:
  double* r_;
  double s_, end_;
  long n_, i_ = 0;
};
}  // namespace

PlantSet NominalPlantSet(const RunCase& run) { return PlantSet{{run}, Aggregate::kMean, 0.9}; }

PlantSet TrainingPlantSet(const RunCase& run, const UncertaintySpec& uncertainty, const RobustSpec& robust) {
  PlantSet set{{}, robust.aggregate, robust.alpha};
  std::vector<RunCase> plants;
  if (robust.include_nominal) plants.push_back(run);
  for (long k = 0; k < robust.draws; ++k) {
    plants.push_back(DrawCase(run, uncertainty, robust.seed, k, PlantStream::kTraining));
  }
  for (const RunCase& c : plants) {
    set.cases.push_back(c);
    for (double hz : robust.sample_rates_hz) {
      RunCase s = c;
      s.sim.mode = SimMode::kSampled;
      s.sim.sample_time_s = 1.0 / hz;
      set.cases.push_back(s);
    }
  }
  return set;
}

namespace {
// The per-metric aggregate of runs that all completed. One run: a copy. A
// value that may be unset (settling time) is aggregated only if every run has it.
Metrics AggregateMetrics(const std::vector<SimResult>& runs, Aggregate a, double alpha) {
  if (runs.size() == 1) return runs[0].metrics;
  Metrics out;
  const int n = runs[0].metrics.joints;
  out.joints = n;
  out.has_final_value = runs[0].metrics.has_final_value;  // one reference for the whole set
  std::vector<double> v(runs.size());
  auto agg = [&](auto get) {
    for (size_t k = 0; k < runs.size(); ++k) v[k] = get(runs[k].metrics);
    return AggregateOf(v, a, alpha);
  };
  auto all = [&](auto has) { return std::all_of(runs.begin(), runs.end(), [&](const SimResult& r) { return has(r.metrics); }); };
  VisitMetricMembers([&](MetricKey, auto scalar, auto... per_joint) {
    if constexpr (std::is_same_v<std::remove_cvref_t<decltype(out.*scalar)>, double>) {
      out.*scalar = agg([&](const Metrics& m) { return m.*scalar; });
    } else if (all([&](const Metrics& m) { return (m.*scalar).has_value(); })) {
      out.*scalar = agg([&](const Metrics& m) { return *(m.*scalar); });
    }
    ([&](auto p) {
      if constexpr (std::is_same_v<std::remove_cvref_t<decltype(out.*p)>, JVec>) {
        (out.*p).setZero(n);
        for (int i = 0; i < n; ++i) (out.*p)[i] = agg([&](const Metrics& m) { return (m.*p)[i]; });
      } else {
        for (size_t i = 0; i < static_cast<size_t>(n); ++i)
          if (all([&](const Metrics& m) { return JointValue(m.*p, static_cast<int>(i)).has_value(); }))
            (out.*p)[i] = agg([&](const Metrics& m) { return *JointValue(m.*p, static_cast<int>(i)); });
      }
    }(per_joint), ...);
  });
  return out;
}
}  // namespace

Objective::Objective(const RunCase& run, const ControllerGains& paper, const TuningSpec& tuning)
    : Objective(NominalPlantSet(run), paper, tuning) {}

Objective::Objective(const PlantSet& set, const ControllerGains& paper, const TuningSpec& tuning)
    : set_(set), tuning_(tuning), paper_gains_(paper), codec_(paper_gains_, tuning) {
  if (set_.cases.empty()) throw InputError("a tuning objective needs at least one plant");
  paper_budget_ = set_.cases[0].sim.max_rhs_evals;
  const RunCase& run = set_.cases[0];
  grid_points_ = MetricGrid::For(run.q0, run.qf(), run.sim.duration_s, run.sim.metric_step_s).n_points;
  // The paper's gains run with the problem's own budget.
  std::vector<SimResult> runs;
  for (size_t k = 0; k < set_.cases.size(); ++k) {
    runs.push_back(SimulateCase(set_.cases[k], paper_gains_));
    const SimResult& r = runs.back();
    if (!r.status.ok())
      throw InputError(fmt::format("the paper's {} gains do not complete a run{} ({} at t = {} s)", ToString(kind()),
                                   set_.cases.size() > 1 ? fmt::format(" on training plant {}", k) : std::string(),
                                   r.status.reason, r.status.t));
  }
  for (RunCase& c : set_.cases) c.sim.max_rhs_evals = tuning.max_rhs_evals_per_candidate;
  const Metrics ref = AggregateMetrics(runs, set_.aggregate, set_.alpha);
  for (const MetricLimit& c : tuning_.constraints) {
    const double v = MetricValue(ref, c.metric);
    limits_.push_back(c.relative ? c.value * v : c.value);
  }
  for (const CostTerm& t : tuning_.cost) {
    const double v = MetricValue(ref, t.metric);
    cost_scale_.push_back(std::isfinite(v) && v > 0 ? 1.0 / v : 1.0);
  }
  paper_ = Finish(std::move(runs));
}

std::vector<std::optional<Metrics>> Objective::PerPlant(const ControllerGains& gains) const {
  std::vector<std::optional<Metrics>> out;
  for (RunCase c : set_.cases) {
    c.sim.max_rhs_evals = paper_budget_;
    const SimResult r = SimulateCase(c, gains);
    out.push_back(r.status.ok() ? std::optional<Metrics>(r.metrics) : std::nullopt);
  }
  return out;
}

std::vector<std::string> Objective::ConstraintNames() const {
  std::vector<std::string> names;
  for (size_t j = 0; j < limits_.size(); ++j)
    names.push_back(fmt::format("{} <= {:.6g}", ToString(tuning_.constraints[j].metric), limits_[j]));
  names.push_back("settled");
  return names;
}

Evaluation Objective::Finish(std::vector<SimResult>&& runs) const {
  Evaluation ev;
  const size_t nc = limits_.size() + 1;
  for (const SimResult& r : runs) ev.rhs_evals += r.rhs_evals;
  for (const SimResult& r : runs) {
    if (r.status.ok()) continue;
    ev.status = r.status;
    ev.g.assign(nc, std::numeric_limits<double>::infinity());
    ev.reason = r.status.code == SimStatusCode::kBudgetExceeded ? "rhs budget exceeded" : "diverged";
    return ev;
  }
  ev.status = runs[0].status;
  ev.ok = true;
  ev.metrics = AggregateMetrics(runs, set_.aggregate, set_.alpha);
  // The cost of each plant, then their aggregate.
  std::vector<double> costs(runs.size(), 0.0);
  for (size_t k = 0; k < runs.size(); ++k)
    for (size_t t = 0; t < tuning_.cost.size(); ++t) {
      const CostTerm& term = tuning_.cost[t];
      costs[k] += term.weight * MetricValue(runs[k].metrics, term.metric) * cost_scale_[t];
    }
  ev.cost = AggregateOf(costs, set_.aggregate, set_.alpha);
  ev.g.resize(nc);
  std::string why;
  for (size_t j = 0; j < limits_.size(); ++j) {
    ev.g[j] = MetricValue(ev.metrics, tuning_.constraints[j].metric) / limits_[j] - 1.0;
    if (ev.g[j] > kFeasibilityTolerance && why.empty())
      why = fmt::format("{} above its limit", ToString(tuning_.constraints[j].metric));
  }
  // A reference without a final value (sine) has nothing to settle to.
  const bool settled = ev.metrics.settling_time || !ev.metrics.has_final_value;
  ev.g[nc - 1] = settled ? 0.0 : 1.0;
  if (!settled) {
    why = runs.size() > 1 ? "not settled on every training plant" : "not settled";
    ev.cost = std::isfinite(ev.cost) ? ev.cost : 1e3;  // settling time in the cost: keep it finite
  }
  ev.feasible = why.empty();
  ev.reason = why;
  return ev;
}

Evaluation Objective::EvaluateGains(const ControllerGains& gains) const {
  // The plants in order up to the first that fails (the set is infeasible:
  // the rest are skipped). When every rank of an MPI job evaluates the same
  // candidate at once (the polish stage, which every rank runs in step) the
  // plants are spread over the ranks and the vector cut at the same point.
  // Alone, the plants go four at a time through the SIMD lanes where they
  // can (the same numbers as one by one).
  std::vector<SimResult> runs = cluster::DistributedUntil<SimResult>(
      static_cast<long>(set_.cases.size()), [&](long k) { return SimulateCase(set_.cases[static_cast<size_t>(k)], gains); },
      [](const SimResult& r) { return !r.status.ok(); }, [&] { return SimulateCasesUntilFailure(set_.cases, gains); });
  return Finish(std::move(runs));
}

Evaluation Objective::Evaluate(const double* x) const { return EvaluateGains(codec_.Decode(x)); }

int Objective::num_residuals() const {
  return static_cast<int>(run_case().joints() * grid_points_ + static_cast<long>(limits_.size()) + 1);
}

bool Objective::Residuals(const double* x, double penalty, double* r, Evaluation* ev) const {
  if (robust()) throw InputError("the least-squares form (--optimizer ceres) tunes the nominal plant only, not --robust");
  ErrorResiduals obs(r, run_case().sim.metric_step_s, grid_points_);
  std::vector<SimResult> res{SimulateCase(run_case(), codec_.Decode(x), &obs)};
  const bool ok = res[0].status.ok();
  *ev = Finish(std::move(res));
  if (!ok) return false;
  double* tail = r + run_case().joints() * grid_points_;
  const double w = std::sqrt(penalty);
  for (size_t j = 0; j < ev->g.size(); ++j) tail[j] = w * std::max(0.0, ev->g[j]);
  return true;
}

}  // namespace armtune
