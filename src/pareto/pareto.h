// Pareto fronts of 2 to 4 metrics with pagmo (NSGA-II, MOEA/D, NSPSO) or an
// epsilon-constraint sweep (NLopt through Tune), with hypervolume and
// decision support in control terms.
//
// Objectives are raw metric values (SI units, lower is better). A candidate
// that does not complete, does not settle or breaks a [pareto] constraint
// gets every objective 1000 x the paper's value times (1 + violation), which
// every feasible point dominates (NSGA-II takes no constraints).
// Hypervolume reference point: ref_factor (2) x the paper gains' objectives;
// points outside that box do not count towards the hypervolume. The same
// point is used for the front, the epsilon-constraint front and their union.
// Knee, among the front points inside the reference box (2 objectives): the
// point farthest from the line through the two extreme points, in objectives
// normalized to [0, 1] over those points; (3-4 objectives): the point
// closest to the ideal point in that space.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pareto/pareto_spec.h"
#include "sim/run_case.h"
#include "tune/objective.h"
#include "tune/tuning_spec.h"

namespace armtune {

struct FrontPoint {
  std::vector<double> x;     // decision space
  ControllerGains gains;
  std::vector<double> f;     // objectives
  Metrics metrics;
  int rank = 0;              // non-domination rank in the final population (0 = front)
  bool feasible = false;
  std::string method;        // what found it: the evolutionary algorithm's name or "eps-constraint"
  template <class Ar>
  friend void Wire(Ar& ar, FrontPoint& p) {
    ar(p.x, p.gains, p.f, p.metrics, p.rank, p.feasible, p.method);
  }
};

// How one run is carried out; what it searches is the ParetoSpec.
struct ParetoOptions {
  int threads = 1;
  // Called after each generation with (generation, hypervolume, front size),
  // and after each epsilon-constraint point with (point, points).
  std::function<void(int, double, size_t)> on_generation;
  std::function<void(int, int)> on_eps_point;
  // Called with (evaluated, size) while the initial population is
  // evaluated (the first generation can be long on a large arm).
  std::function<void(long, long)> on_initial;
  // When it becomes true, the run stops within one evaluation (the rest of
  // an evaluation batch is skipped and that generation discarded) and
  // RunPareto returns the front of what it evaluated, marked interrupted
  // (the caller decides whether that was Ctrl-C or a time budget).
  const std::atomic<bool>* stop = nullptr;
};

struct ParetoResult {
  std::vector<MetricKey> objectives;
  std::vector<double> paper;          // the paper gains' objectives
  std::vector<double> ref_point;
  std::vector<FrontPoint> population; // final population, sorted by rank then first objective
  // THE front: the non-dominated union of every method's front, sorted by
  // the first objective, each point marked with its method.
  std::vector<FrontPoint> front;
  double hypervolume = 0;             // of `front`
  std::vector<FrontPoint> evolution_front;  // the evolutionary archive (NSGA-II, MOEA/D, NSPSO)
  double evolution_hypervolume = 0;
  std::vector<double> hv_history;     // of the archive, per generation
  std::vector<size_t> front_size_history;
  std::vector<FrontPoint> eps_front;  // epsilon-constraint points (2 objectives)
  double eps_hypervolume = 0;
  int knee = -1;                      // index into front
  int best_under = -1;                // index into front, -1 if none meets the limits
  int dominates_paper = -1;           // index into front of the most balanced dominating point
  long evaluations = 0;
  bool interrupted = false;
  std::string stopped_by;             // set by the caller when interrupted: "Ctrl-C" or "the time budget"
  nlohmann::json settings;
};

// The front of `spec`'s objectives for gains around `paper` on `run`, with
// `tuning`'s bounds and scaling (its cost and constraints are replaced by the
// objectives and [pareto] constraints). Throws InputError on bad settings.
ParetoResult RunPareto(const RunCase& run, const ControllerGains& paper, const TuningSpec& tuning,
                       const ParetoSpec& spec, const ParetoOptions& options);

// Hypervolume of the points that lie inside the reference box.
double Hypervolume(const std::vector<std::vector<double>>& points, const std::vector<double>& ref);

}  // namespace armtune
