// RunCase: everything one closed-loop run needs except the gains: the
// simulated plant, the controller's own model of it, the actuator limits,
// the start and target angles and the simulator settings. A problem file
// resolves to one; compare's scenarios and robust tuning vary its plant or
// settings, and the objective of tuning evaluates gains on it.
#pragma once

#include <span>
#include <vector>

#include "control/controller.h"
#include "control/gains.h"
#include "model/arm.h"
#include "sim/simulator.h"
#include "model/uncertainty.h"

namespace armtune {

struct RunCase {
  Arm plant{ArmParams{}};    // the arm that is simulated
  Arm nominal{ArmParams{}};  // the controller's model B^ of it (tau = B^(q) f)
  TorqueLimits limits;  // actuator saturation (none by default)
  JVec q0 = JVec::Zero(2);  // start angles [rad]; the arm starts at rest
  SimConfig sim;        // mode, horizon, tolerances, metric grid, RHS budget
  Reference reference = Reference::Step(JVec::Zero(2));  // q_d(t) (SPEC section 9); a step's target is qf
  ControlOptions control;  // feedforward, model compensation

  int joints() const { return plant.joints(); }
  // The final value of the reference (qf for a step).
  const JVec& qf() const { return reference.final_value(); }
};

// Plant k of a stream (model/uncertainty.h) in place of c's plant; the
// controller keeps its model.
RunCase DrawCase(const RunCase& c, const UncertaintySpec& u, std::uint64_t seed, long k, PlantStream stream);

// One run of `gains` on `c`. Throws InputError for invalid gains or settings;
// divergence is a status in the result.
SimResult SimulateCase(const RunCase& c, const ControllerGains& gains, GridObserver* observer = nullptr);

// Runs of `gains` on the cases in order: element k equals
// SimulateCase(cases[k], gains) bit for bit. Consecutive cases that differ
// in their plant only share one controller and go through SimulateEach
// (built-in arms four at a time, in SIMD lanes).
std::vector<SimResult> SimulateCases(std::span<const RunCase> cases, const ControllerGains& gains);
// The same up to and including the first run that does not complete (the
// rest are not run).
std::vector<SimResult> SimulateCasesUntilFailure(std::span<const RunCase> cases, const ControllerGains& gains);

}  // namespace armtune
