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
#include "io/problem_file.h"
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
  // cost = sum_m w_m metric_m / metric_m(reference); +inf when not ok.
  double cost = std::numeric_limits<double>::infinity();
  // g_j = metric_j / limit_j - 1 (feasible when <= 0); +inf when not ok;
  // the last entry is the settling requirement (0 settled, 1 not settled).
  std::vector<double> g;
  double MaxViolation() const;  // max(0, max_j g_j)
};

class Objective {
 public:
  // Simulates the reference gains of `kind` once (for normalization and
  // ratio limits). Throws InputError if they are missing or do not complete.
  Objective(const ProblemSpec& spec, ControllerKind kind);

  const ProblemSpec& spec() const { return spec_; }
  const GainCodec& codec() const { return codec_; }
  int num_params() const { return codec_.size(); }
  ControllerKind kind() const { return kind_; }
  const ControllerGains& reference_gains() const { return reference_gains_; }
  const Metrics& reference_metrics() const { return reference_.metrics; }
  const Evaluation& reference() const { return reference_; }
  // The paper's gains in decision space, clamped into the bounds.
  std::vector<double> start() const { return codec_.EncodeClamped(reference_gains_); }
  // Absolute limit of each constraint of spec().tuning.constraints.
  const std::vector<double>& limits() const { return limits_; }
  // Names of the entries of Evaluation::g ("peak_torque <= 70.84", ..., "settled").
  std::vector<std::string> ConstraintNames() const;
  const SimConfig& sim_config() const { return sim_; }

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

  ProblemSpec spec_;
  ControllerKind kind_;
  ControllerGains reference_gains_;
  GainCodec codec_;
  SimConfig sim_;        // the problem's, with the tuning RHS budget
  Evaluation reference_;
  std::vector<double> limits_;
  std::vector<double> cost_scale_;
  long grid_points_ = 0;
};

}  // namespace armtune
