// Objective: a decision vector -> an Evaluation of the closed loop on a set
// of plants (one for nominal tuning; the training set for robust tuning).
//
// On a set of n plants every metric m is aggregated (PlantSet::aggregate)
// over the plants, and so is the cost: cost = Agg_k sum_t w_t m_t(k) /
// Agg_k m_t(paper gains, k). A limit in "<r>x" form is r x the paper gains'
// aggregate on the same plants, and every plant must settle. With one plant
// every aggregate is that plant's value, exactly, so nominal tuning is the
// n = 1 case bit for bit.
//
// Each call decodes the gains, builds fresh controllers and runs fresh
// simulations, so Evaluate is const and safe to call from several threads at
// once. No optimizer type appears here; each adapter (src/tune/*_tuner.cc)
// decides what an infeasible evaluation becomes for its library.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "control/gains.h"
#include "sim/run_case.h"
#include "sim/simulator.h"
#include "model/uncertainty.h"
#include "tune/gain_codec.h"
#include "tune/tuning_spec.h"

namespace armtune {

// A constraint g_j <= 0 counts as met when g_j <= 1e-12: the paper's own
// gains, encoded as log10 and decoded again, differ in the last bit and can
// land 1e-14 above their own limits.
inline constexpr double kFeasibilityTolerance = 1e-12;

struct Evaluation {
  bool ok = false;        // the simulation completed (no divergence, within budget)
  bool feasible = false;  // ok, settled, and every constraint satisfied
  std::string reason;     // why not feasible ("" when feasible)
  SimStatus status;
  Metrics metrics;        // meaningful when ok
  long rhs_evals = 0;
  // cost = sum_m w_m metric_m / metric_m(paper gains); +inf when not ok.
  double cost = std::numeric_limits<double>::infinity();
  // g_j = metric_j / limit_j - 1 (feasible when <= 0); +inf when not ok;
  // the last entry is the settling requirement (0 settled, 1 not settled).
  std::vector<double> g;
  double MaxViolation() const;  // max(0, max_j g_j)
  template <class Ar>
  friend void Wire(Ar& ar, Evaluation& e) {
    ar(e.ok, e.feasible, e.reason, e.status, e.metrics, e.rhs_evals, e.cost, e.g);
  }
};

// The plants every candidate meets.
struct PlantSet {
  std::vector<RunCase> cases;  // >= 1
  Aggregate aggregate = Aggregate::kMean;
  double alpha = 0.9;          // for kCvar
};
// The nominal run alone.
PlantSet NominalPlantSet(const RunCase& run);
// SPEC section 8's training set: the nominal plant (if include_nominal), then
// plants 0..draws-1 of the training stream; each also at every rate of
// robust.sample_rates_hz, sampled. The controller keeps run.nominal.
PlantSet TrainingPlantSet(const RunCase& run, const UncertaintySpec& uncertainty, const RobustSpec& robust);

class Objective {
 public:
  // Gains are evaluated on `run` (with the candidate RHS budget of
  // `tuning`). Simulates the paper's gains once, on `run` as given, for the
  // normalization and the ratio limits. Throws InputError if they do not
  // complete or `tuning` does not fit them (bounds).
  Objective(const RunCase& run, const ControllerGains& paper, const TuningSpec& tuning);
  // The same on a set of plants; `run` of the constructor above is set.cases[0].
  Objective(const PlantSet& set, const ControllerGains& paper, const TuningSpec& tuning);

  const RunCase& run_case() const { return set_.cases[0]; }
  const PlantSet& plant_set() const { return set_; }
  bool robust() const { return set_.cases.size() > 1; }
  const TuningSpec& tuning() const { return tuning_; }
  const GainCodec& codec() const { return codec_; }
  int num_params() const { return codec_.size(); }
  ControllerKind kind() const { return KindOf(paper_gains_); }
  const ControllerGains& paper_gains() const { return paper_gains_; }
  const Metrics& paper_metrics() const { return paper_.metrics; }
  const Evaluation& paper() const { return paper_; }
  // The paper's gains in decision space, clamped into the bounds.
  std::vector<double> start() const { return codec_.EncodeClamped(paper_gains_); }
  // Absolute limit of each constraint of tuning().constraints.
  const std::vector<double>& limits() const { return limits_; }
  // Names of the entries of Evaluation::g ("peak_torque <= 70.84", ..., "settled").
  std::vector<std::string> ConstraintNames() const;
  const SimConfig& sim_config() const { return set_.cases[0].sim; }

  Evaluation Evaluate(const double* x) const;
  Evaluation EvaluateGains(const ControllerGains& gains) const;
  // The metrics of `gains` on every plant of the set (nullopt where the run
  // did not complete), with the problem's own RHS budget.
  std::vector<std::optional<Metrics>> PerPlant(const ControllerGains& gains) const;

  // Least-squares form: r = [e_1(t_k) sqrt(w_k h), e_2(t_k) sqrt(w_k h) for
  // every grid point (w_k = 1/2 at both ends, else 1), then
  // sqrt(penalty) max(0, g_j) per constraint], so that
  // sum r^2 = ISE (trapezoid, exactly) + penalty sum max(0, g_j)^2. Returns false if the
  // simulation does not complete. *ev receives the full evaluation. Nominal
  // tuning only (one plant); throws InputError on a larger set.
  int num_residuals() const;
  bool Residuals(const double* x, double penalty, double* r, Evaluation* ev) const;

 private:
  Evaluation Finish(std::vector<SimResult>&& runs) const;

  PlantSet set_;         // with the candidate RHS budget of tuning_
  long paper_budget_ = 0;  // the problem's own RHS budget, for the paper's gains
  TuningSpec tuning_;
  ControllerGains paper_gains_;
  GainCodec codec_;
  Evaluation paper_;
  std::vector<double> limits_;
  std::vector<double> cost_scale_;
  long grid_points_ = 0;
};

}  // namespace armtune
