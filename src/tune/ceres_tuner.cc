// Ceres adapter: the one file that runs Ceres (versions.cc reads its version header). Levenberg-Marquardt on
// the least-squares form of the problem (BoxProblem::residuals), Jacobians by
// central differences with a step well above the integrator's noise, bounds
// on every parameter. A residual evaluation that cannot be computed returns
// false, which keeps the solver out of that region.
#include <ceres/ceres.h>
#include <fmt/format.h>

#include "tune/optimizer.h"

namespace armtune {

namespace {
StopReason CeresStop(ceres::TerminationType t) {
  switch (t) {
    case ceres::CONVERGENCE: return StopReason::kCeresConvergence;
    case ceres::NO_CONVERGENCE: return StopReason::kCeresNoConvergence;
    case ceres::USER_SUCCESS: return StopReason::kCeresUserSuccess;
    case ceres::USER_FAILURE: return StopReason::kCeresUserFailure;
    default: return StopReason::kCeresFailure;
  }
}
}  // namespace
namespace {

struct Residuals {
  const BoxProblem* p;
  long* evals;
  long max;  // a hard cap: past it nothing is evaluated ("not computable"), and the callback ends the solve
  bool operator()(double const* const* params, double* r) const {
    if (max > 0 && *evals >= max) return false;
    ++*evals;
    return p->residuals(params[0], r);
  }
};

class Budget final : public ceres::IterationCallback {
 public:
  Budget(const long* evals, long max, const std::atomic<bool>* stop) : evals_(evals), max_(max), stop_(stop) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    if (stop_ && stop_->load()) {
      interrupted = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    if (max_ > 0 && *evals_ >= max_) {
      exhausted = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }
  bool interrupted = false, exhausted = false;

 private:
  const long* evals_;
  long max_;
  const std::atomic<bool>* stop_;
};

}  // namespace

RestartOutcome RunCeres(const BoxProblem& p, long max_evals, const std::atomic<bool>* stop,
                        nlohmann::json* settings) {
  constexpr double kRelStep = 1e-4;  // the simulation is accurate to ~1e-8: 1e-6 would differentiate noise
  long evals = 0;
  std::vector<double> x = p.start;
  ceres::NumericDiffOptions nd;
  nd.relative_step_size = kRelStep;
  auto* cost = new ceres::DynamicNumericDiffCostFunction<Residuals, ceres::CENTRAL>(
      new Residuals{&p, &evals, max_evals}, ceres::TAKE_OWNERSHIP, nd);
  cost->AddParameterBlock(p.n);
  cost->SetNumResiduals(p.num_residuals);
  ceres::Problem problem;
  problem.AddResidualBlock(cost, nullptr, x.data());
  for (int i = 0; i < p.n; ++i) {
    problem.SetParameterLowerBound(x.data(), i, p.lower[i]);
    problem.SetParameterUpperBound(x.data(), i, p.upper[i]);
  }
  ceres::Solver::Options opt;
  opt.minimizer_type = ceres::TRUST_REGION;
  opt.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.max_num_iterations = 200;
  opt.function_tolerance = 1e-10;
  opt.parameter_tolerance = 1e-9;
  opt.logging_type = ceres::SILENT;
  opt.num_threads = 1;
  Budget budget(&evals, max_evals, stop);
  opt.callbacks.push_back(&budget);
  opt.update_state_every_iteration = true;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);

  RestartOutcome out;
  out.x = x;
  out.f = 2 * summary.final_cost;  // Ceres reports half the sum of squares
  out.evaluations = evals;
  out.stop_reason = budget.interrupted ? StopReason::kInterrupted
                    : budget.exhausted ? StopReason::kMaxEvaluations
                                       : CeresStop(summary.termination_type);
  if (settings)
    *settings = {{"library", "ceres"},
                 {"method", "Levenberg-Marquardt, DENSE_QR"},
                 {"jacobian", fmt::format("numeric, central differences, relative step {:g}", kRelStep)},
                 {"constraints", "quadratic penalty residuals"},
                 {"max_evals", max_evals},
                 {"iterations", summary.iterations.size()},
                 {"termination", summary.message}};
  return out;
}

}  // namespace armtune
