// The tuning interface shared by every optimizer adapter; independent of
// NLopt, Ceres and pagmo (their types appear only in src/tune/*_tuner.cc).
//
// Optimizer names (--optimizer, [tuning] optimizer):
//   default            the measured default pipeline (see Tune in tune/tuner.cc)
//   nlopt:<ALGORITHM>  GN_CRS2_LM, GN_ISRES, GN_DIRECT_L, GN_ESCH, GN_MLSL_LDS,
//                      LN_BOBYQA, LN_SBPLX, LN_NELDERMEAD, LN_COBYLA, AUGLAG
//   ceres              Levenberg-Marquardt on the least-squares form (numeric
//                      central differences, parameter bounds)
// Constraints: native NLopt inequality constraints for GN_ISRES, LN_COBYLA
// and AUGLAG; an exact penalty cost + 10 sum max(0, g_j) for the others; a
// quadratic penalty residual for Ceres. An evaluation that does not complete
// (divergence, RHS budget) costs kFailedCost with every constraint at +1e3.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/name_value.h"
#include "tune/objective.h"

namespace armtune {

inline constexpr double kFailedCost = 1e3;  // what an optimizer sees for a run that did not complete
inline constexpr double kPenaltyWeight = 10.0;

// Called from any thread after every evaluation (must be thread-safe).
class TuneProgress {
 public:
  virtual ~TuneProgress() = default;
  virtual void OnEvaluation(const Evaluation& ev) = 0;
};

struct TuneOptions {
  OptimizerName optimizer;  // the default pipeline unless set
  long max_evals = 0;        // 0 = the optimizer's default budget
  std::uint64_t seed = 1;
  int threads = 1;           // restarts run on this many threads
  int restarts = 0;          // 0 = the optimizer's default
  const std::atomic<bool>* stop = nullptr;  // set (e.g. by Ctrl-C) to stop early
  TuneProgress* progress = nullptr;
  std::vector<double> start;  // restart 0's start point (default: the reference gains)
};

// The evaluation budget Tune will use for these options (for progress bars).
long PlannedBudget(const TuneOptions& options);

struct HistoryPoint {
  long eval = 0;         // 1-based, numbered restart by restart (thread-count independent)
  int restart = 0;
  double cost = 0;       // the evaluation's cost (inf if it did not complete)
  double max_violation = 0;
  bool feasible = false;
  double best_feasible = 0;  // best feasible cost so far (inf if none yet)
  template <class Ar>
  friend void Wire(Ar& ar, HistoryPoint& h) {
    ar(h.eval, h.restart, h.cost, h.max_violation, h.feasible, h.best_feasible);
  }
};

// Why one restart ended: NLopt's result codes, Ceres's termination types
// (their own upper-case names), the evaluation budget, a stop request.
enum class StopReason {
  kSuccess, kStopvalReached, kFtolReached, kXtolReached, kMaxEvaluations, kMaxTime, kStopped, kRoundoffLimited,
  kInterrupted, kCeresConvergence, kCeresNoConvergence, kCeresFailure, kCeresUserSuccess, kCeresUserFailure,
};
std::span<const EnumName<StopReason>> EnumNames(StopReason);
// The restarts' reasons as a report states them: each reason once, in name
// order, with its count when more than one restart ended so
// ("max evaluations reached x7; xtol reached").
std::string StopSummary(const std::vector<StopReason>& restarts);

struct TuneResult {
  std::vector<double> x;    // best point in decision space
  ControllerGains gains;
  Evaluation best;
  bool found_feasible = false;
  long evaluations = 0;
  std::vector<StopReason> restart_stops;  // one per restart, in restart order
  bool interrupted = false;
  std::vector<HistoryPoint> history;
  nlohmann::json settings;  // the optimizer, its parameters and budget as run
};

// Throws InputError for an unknown optimizer name.
TuneResult Tune(const Objective& objective, const TuneOptions& options);

// A box-bounded test problem for the adapters (bowl, Rosenbrock): the
// adapters work on any function of this shape.
struct BoxProblem {
  int n = 0;
  int num_constraints = 0;
  std::vector<double> lower, upper, start;
  // Returns cost and fills g (<= 0 feasible); returns false if not computable.
  std::function<bool(const double* x, double* cost, std::vector<double>* g)> eval;
  // Least-squares residuals for Ceres (optional).
  int num_residuals = 0;
  std::function<bool(const double* x, double* r)> residuals;
};

// Lower-level entry used by Tune and by the adapter tests.
struct RestartOutcome {
  std::vector<double> x;  // the algorithm's final point
  double f = 0;           // the algorithm's objective there (penalized where it penalizes)
  long evaluations = 0;
  StopReason stop_reason = StopReason::kStopped;
};
RestartOutcome RunNlopt(const BoxProblem& p, const std::string& algorithm, long max_evals,
                        std::uint64_t seed, const std::atomic<bool>* stop, nlohmann::json* settings);
RestartOutcome RunCeres(const BoxProblem& p, long max_evals, const std::atomic<bool>* stop,
                        nlohmann::json* settings);
// Every algorithm name RunNlopt accepts.
std::vector<std::string> NloptAlgorithms();

}  // namespace armtune
