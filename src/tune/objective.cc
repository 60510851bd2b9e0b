#include "tune/objective.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "common/error.h"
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
      *r_++ = b.e[0][k] * w;
      *r_++ = b.e[1][k] * w;
    }
  }

 private:
  double* r_;
  double s_, end_;
  long n_, i_ = 0;
};
}  // namespace

Objective::Objective(const RunCase& run, const ControllerGains& paper, const TuningSpec& tuning)
    : run_(run), tuning_(tuning), paper_gains_(paper), codec_(paper_gains_, tuning) {
  run_.sim.max_rhs_evals = tuning.max_rhs_evals_per_candidate;
  grid_points_ = MetricGrid::For(run.q0, run.qf, run.sim.duration_s, run.sim.metric_step_s).n_points;
  SimResult r = SimulateCase(run, paper_gains_);  // the paper's gains run with the problem's own budget
  if (!r.status.ok())
    throw InputError(fmt::format("the paper's {} gains do not complete a run ({} at t = {} s)", ToString(kind()),
                                 r.status.reason, r.status.t));
  for (const MetricLimit& c : tuning_.constraints) {
    const double ref = MetricValue(r.metrics, c.metric);
    limits_.push_back(c.relative ? c.value * ref : c.value);
  }
  for (const CostTerm& t : tuning_.cost) {
    const double ref = MetricValue(r.metrics, t.metric);
    cost_scale_.push_back(std::isfinite(ref) && ref > 0 ? 1.0 / ref : 1.0);
  }
  paper_ = Finish(std::move(r));
}

std::vector<std::string> Objective::ConstraintNames() const {
  std::vector<std::string> names;
  for (size_t j = 0; j < limits_.size(); ++j)
    names.push_back(fmt::format("{} <= {:.6g}", ToString(tuning_.constraints[j].metric), limits_[j]));
  names.push_back("settled");
  return names;
}

Evaluation Objective::Finish(SimResult&& r) const {
  Evaluation ev;
  ev.status = r.status;
  ev.rhs_evals = r.rhs_evals;
  ev.ok = r.status.ok();
  const size_t nc = limits_.size() + 1;
  if (!ev.ok) {
    ev.g.assign(nc, std::numeric_limits<double>::infinity());
    ev.reason = r.status.code == SimStatusCode::kBudgetExceeded ? "rhs budget exceeded" : "diverged";
    return ev;
  }
  ev.metrics = r.metrics;
  ev.cost = 0;
  for (size_t t = 0; t < tuning_.cost.size(); ++t) {
    const CostTerm& term = tuning_.cost[t];
    ev.cost += term.weight * MetricValue(ev.metrics, term.metric) * cost_scale_[t];
  }
  ev.g.resize(nc);
  std::string why;
  for (size_t j = 0; j < limits_.size(); ++j) {
    ev.g[j] = MetricValue(ev.metrics, tuning_.constraints[j].metric) / limits_[j] - 1.0;
    if (ev.g[j] > kFeasibilityTolerance && why.empty())
      why = fmt::format("{} above its limit", ToString(tuning_.constraints[j].metric));
  }
  ev.g[nc - 1] = ev.metrics.settling_time ? 0.0 : 1.0;
  if (!ev.metrics.settling_time) {
    why = "not settled";
    ev.cost = std::isfinite(ev.cost) ? ev.cost : 1e3;  // settling time in the cost: keep it finite
  }
  ev.feasible = why.empty();
  ev.reason = why;
  return ev;
}

Evaluation Objective::EvaluateGains(const ControllerGains& gains) const {
  return Finish(SimulateCase(run_, gains));
}

Evaluation Objective::Evaluate(const double* x) const { return EvaluateGains(codec_.Decode(x)); }

int Objective::num_residuals() const { return static_cast<int>(2 * grid_points_ + limits_.size() + 1); }

bool Objective::Residuals(const double* x, double penalty, double* r, Evaluation* ev) const {
  ErrorResiduals obs(r, run_.sim.metric_step_s, grid_points_);
  SimResult res = SimulateCase(run_, codec_.Decode(x), &obs);
  const bool ok = res.status.ok();
  *ev = Finish(std::move(res));
  if (!ok) return false;
  double* tail = r + 2 * grid_points_;
  const double w = std::sqrt(penalty);
  for (size_t j = 0; j < ev->g.size(); ++j) tail[j] = w * std::max(0.0, ev->g[j]);
  return true;
}

}  // namespace armtune
