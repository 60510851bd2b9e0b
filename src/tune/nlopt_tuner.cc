// NLopt adapter: the one file that runs NLopt (versions.cc reads its version).
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <nlopt.hpp>

#include "common/error.h"
#include "tune/optimizer.h"

namespace armtune {
namespace {

struct Algo {
  const char* name;
  nlopt::algorithm id;
  bool constraints;  // supports nonlinear inequality constraints
  bool local;        // a local method (gets an initial step)
};
constexpr Algo kAlgos[] = {
    {"GN_CRS2_LM", nlopt::GN_CRS2_LM, false, false},  {"GN_ISRES", nlopt::GN_ISRES, true, false},
    {"GN_DIRECT_L", nlopt::GN_DIRECT_L, false, false}, {"GN_ESCH", nlopt::GN_ESCH, false, false},
    {"GN_MLSL_LDS", nlopt::GN_MLSL_LDS, false, false}, {"LN_BOBYQA", nlopt::LN_BOBYQA, false, true},
    {"LN_SBPLX", nlopt::LN_SBPLX, false, true},        {"LN_NELDERMEAD", nlopt::LN_NELDERMEAD, false, true},
    {"LN_COBYLA", nlopt::LN_COBYLA, true, true},       {"AUGLAG", nlopt::AUGLAG, true, false},
};

// One evaluation shared by NLopt's objective and constraint callbacks at the same x.
struct Cache {
  const BoxProblem* p;
  const std::atomic<bool>* stop;
  std::vector<double> x;
  double cost = 0;
  std::vector<double> g;
  bool ok = false;
  long evals = 0;
  long max_evals = 0;        // a hard cap: some algorithms (AUGLAG, MLSL) can overshoot maxeval
  bool budget_hit = false;
  void At(const double* xs) {
    if (!x.empty() && std::equal(x.begin(), x.end(), xs)) return;
    if (stop && stop->load()) throw nlopt::forced_stop();
    if (max_evals > 0 && evals >= max_evals) {
      budget_hit = true;
      throw nlopt::forced_stop();
    }
    x.assign(xs, xs + p->n);
    ok = p->eval(xs, &cost, &g);
    ++evals;
  }
};

}  // namespace

std::vector<std::string> NloptAlgorithms() {
  std::vector<std::string> v;
  for (const Algo& a : kAlgos) v.push_back(a.name);
  return v;
}

RestartOutcome RunNlopt(const BoxProblem& p, const std::string& algorithm, long max_evals,
                        std::uint64_t seed, const std::atomic<bool>* stop, nlohmann::json* settings) {
  const Algo* algo = nullptr;
  for (const Algo& a : kAlgos)
    if (algorithm == a.name) algo = &a;
  if (!algo)
    throw InputError(fmt::format("--optimizer nlopt:{}: unknown NLopt algorithm (expected one of {})", algorithm,
                                 fmt::join(NloptAlgorithms(), ", ")));
  nlopt::srand(seed);  // NLopt's generator is thread-local: this seeds only this thread's run
  const unsigned n = static_cast<unsigned>(p.n);
  nlopt::opt opt(algo->id, n);
  opt.set_lower_bounds(p.lower);
  opt.set_upper_bounds(p.upper);
  opt.set_maxeval(static_cast<int>(max_evals));
  opt.set_xtol_rel(1e-7);
  opt.set_ftol_rel(1e-10);
  std::vector<double> step(n);
  for (unsigned i = 0; i < n; ++i) step[i] = 0.05 * (p.upper[i] - p.lower[i]);
  if (algo->local) opt.set_initial_step(step);
  if (algo->id == nlopt::GN_MLSL_LDS || algo->id == nlopt::AUGLAG) {
    nlopt::opt local(algo->id == nlopt::AUGLAG ? nlopt::LN_SBPLX : nlopt::LN_BOBYQA, n);
    local.set_xtol_rel(1e-6);
    local.set_ftol_rel(1e-9);
    local.set_initial_step(step);
    local.set_maxeval(static_cast<int>(std::max(50L, max_evals / 10)));
    opt.set_local_optimizer(local);
  }

  Cache cache{&p, stop, {}, 0, {}, false, 0, max_evals, false};
  const bool native = algo->constraints;
  using Fn = double (*)(unsigned, const double*, double*, void*);
  Fn objective = native ? static_cast<Fn>([](unsigned, const double* x, double*, void* d) {
                   auto* c = static_cast<Cache*>(d);
                   c->At(x);
                   return c->ok ? c->cost : kFailedCost;
                 })
                        : static_cast<Fn>([](unsigned, const double* x, double*, void* d) {
                            auto* c = static_cast<Cache*>(d);
                            c->At(x);
                            if (!c->ok) return kFailedCost;
                            double pen = 0;
                            for (double gj : c->g) pen += std::max(0.0, gj);
                            return c->cost + kPenaltyWeight * pen;
                          });
  opt.set_min_objective(objective, &cache);
  // Constraint j reads the cached evaluation; the index travels in a small table.
  struct ConstraintRef { Cache* cache; size_t j; };
  std::vector<ConstraintRef> refs;
  if (native) {
    refs.resize(static_cast<size_t>(p.num_constraints));
    for (size_t j = 0; j < refs.size(); ++j) {
      refs[j] = {&cache, j};
      opt.add_inequality_constraint(
          [](unsigned, const double* x, double*, void* d) {
            auto* r = static_cast<ConstraintRef*>(d);
            r->cache->At(x);
            if (!r->cache->ok) return 1e3;
            const double gj = r->cache->g[r->j];
            return std::isfinite(gj) ? gj : 1e3;
          },
          &refs[j], 1e-9);
    }
  }

  std::vector<double> x = p.start;
  double f = 0;
  RestartOutcome out;
  try {
    const nlopt::result r = opt.optimize(x, f);
    switch (r) {
      case nlopt::SUCCESS: out.stop_reason = StopReason::kSuccess; break;
      case nlopt::STOPVAL_REACHED: out.stop_reason = StopReason::kStopvalReached; break;
      case nlopt::FTOL_REACHED: out.stop_reason = StopReason::kFtolReached; break;
      case nlopt::XTOL_REACHED: out.stop_reason = StopReason::kXtolReached; break;
      case nlopt::MAXEVAL_REACHED: out.stop_reason = StopReason::kMaxEvaluations; break;
      case nlopt::MAXTIME_REACHED: out.stop_reason = StopReason::kMaxTime; break;
      default: out.stop_reason = StopReason::kStopped; break;
    }
  } catch (const nlopt::roundoff_limited&) {
    out.stop_reason = StopReason::kRoundoffLimited;
  } catch (const nlopt::forced_stop&) {
    out.stop_reason = cache.budget_hit ? StopReason::kMaxEvaluations : StopReason::kInterrupted;
  }
  out.x = x;
  out.f = f;
  out.evaluations = cache.evals;
  if (settings)
    *settings = {{"library", "nlopt"},
                 {"algorithm", algo->name},
                 {"constraints", native ? "native inequality constraints" : "exact penalty 10 * sum max(0, g)"},
                 {"max_evals", max_evals},
                 {"xtol_rel", 1e-7},
                 {"ftol_rel", 1e-10},
                 {"initial_step", algo->local ? "0.05 of each bound range" : "n/a"}};
  return out;
}

}  // namespace armtune
