// Objective: a decision vector -> an Evaluation of the closed loop.
//
// Each call decodes the gains, builds a fresh controller and runs a fresh
// simulation, so Evaluate is const and safe to call from several threads at
// once. No optimizer type appears here; each adapter (src/tune/*_tuner.cc)
// decides what an infeasible evaluation becomes for its library.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "control/gains.h"
#include "sim/run_case.h"
#include "sim/simulator.h"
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
};

class Objective {
 public:
  // Gains are evaluated on `run` (with the candidate RHS budget of
  // `tuning`). Simulates the paper's gains once, on `run` as given, for the
  // normalization and the ratio limits. Throws InputError if they do not
  // complete or `tuning` does not fit them (bounds).
  Objective(const RunCase& run, const ControllerGains& paper, const TuningSpec& tuning);

  const RunCase& run_case() const { return run_; }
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
  const SimConfig& sim_config() const { return run_.sim; }

  Evaluation Evaluate(const double* x) const;
  Evaluation EvaluateGains(const ControllerGains& gains) const;

  // Least-squares form: r = [e_1(t_k) sqrt(w_k h), e_2(t_k) sqrt(w_k h) for
  // every grid point (w_k = 1/2 at both ends, else 1), then
  // sqrt(penalty) max(0, g_j) per constraint], so that
  // sum r^2 = ISE (trapezoid, exactly) + penalty sum max(0, g_j)^2. Returns false if the
  // simulation does not complete. *ev receives the full evaluation.
  int num_residuals() const;
  bool Residuals(const double* x, double penalty, double* r, Evaluation* ev) const;

 private:
  Evaluation Finish(SimResult&& r) const;

  RunCase run_;          // with the candidate RHS budget of tuning_
  TuningSpec tuning_;
  ControllerGains paper_gains_;
  GainCodec codec_;
  Evaluation paper_;
  std::vector<double> limits_;
  std::vector<double> cost_scale_;
  long grid_points_ = 0;
};

}  // namespace armtune
