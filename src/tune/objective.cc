#include "tune/objective.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "common/error.h"
#include "sim/problem_run.h"

namespace armtune {

double Evaluation::MaxViolation() const {
  double v = 0;
  for (double gj : g) v = std::max(v, gj);
  return v;
}

namespace {
void EvaluateRaw(const ProblemSpec& spec, const ControllerGains& gains, const SimConfig& cfg, GridObserver* obs,
                 SimResult* out) {
  *out = SimulateProblem(spec, gains, obs, &cfg);
}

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

Objective::Objective(const ProblemSpec& spec, ControllerKind kind)
    : spec_(spec),
      kind_(kind),
      reference_gains_(spec.RequireGains(kind)),
      codec_(reference_gains_, spec.tuning),
      sim_(spec.sim) {
  sim_.max_rhs_evals = spec.tuning.max_rhs_evals;
  grid_points_ = MetricGrid::For(spec.q0, spec.qf, sim_.duration_s, sim_.metric_step_s).n_points;
  SimResult r;
  EvaluateRaw(spec_, reference_gains_, spec_.sim, nullptr, &r);
  if (!r.status.ok())
    throw InputError(fmt::format("{}: the reference {} gains do not complete a run ({} at t = {} s)",
                                 spec.source, ToString(kind), r.status.reason, r.status.t));
  for (const MetricLimit& c : spec_.tuning.constraints) {
    const double ref = MetricValue(r.metrics, c.metric);
    limits_.push_back(c.relative ? c.value * ref : c.value);
  }
  for (const CostTerm& t : spec_.tuning.cost) {
    const double ref = MetricValue(r.metrics, t.metric);
    cost_scale_.push_back(std::isfinite(ref) && ref > 0 ? 1.0 / ref : 1.0);
  }
  reference_ = Finish(std::move(r));
}

std::vector<std::string> Objective::ConstraintNames() const {
  std::vector<std::string> names;
  for (size_t j = 0; j < limits_.size(); ++j)
    names.push_back(fmt::format("{} <= {:.6g}", ToString(spec_.tuning.constraints[j].metric), limits_[j]));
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
  for (size_t t = 0; t < spec_.tuning.cost.size(); ++t) {
    const CostTerm& term = spec_.tuning.cost[t];
    ev.cost += term.weight * MetricValue(ev.metrics, term.metric) * cost_scale_[t];
  }
  ev.g.resize(nc);
  std::string why;
  for (size_t j = 0; j < limits_.size(); ++j) {
    ev.g[j] = MetricValue(ev.metrics, spec_.tuning.constraints[j].metric) / limits_[j] - 1.0;
    if (ev.g[j] > kFeasibilityTolerance && why.empty())
      why = fmt::format("{} above its limit", ToString(spec_.tuning.constraints[j].metric));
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
  SimResult r;
  EvaluateRaw(spec_, gains, sim_, nullptr, &r);
  return Finish(std::move(r));
}

Evaluation Objective::Evaluate(const double* x) const { return EvaluateGains(codec_.Decode(x)); }

int Objective::num_residuals() const { return static_cast<int>(2 * grid_points_ + limits_.size() + 1); }

bool Objective::Residuals(const double* x, double penalty, double* r, Evaluation* ev) const {
  ErrorResiduals obs(r, sim_.metric_step_s, grid_points_);
  SimResult res;
  EvaluateRaw(spec_, codec_.Decode(x), sim_, &obs, &res);
  const bool ok = res.status.ok();
  *ev = Finish(std::move(res));
  if (!ok) return false;
  double* tail = r + 2 * grid_points_;
  const double w = std::sqrt(penalty);
  for (size_t j = 0; j < ev->g.size(); ++j) tail[j] = w * std::max(0.0, ev->g[j]);
  return true;
}

}  // namespace armtune
