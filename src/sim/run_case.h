// RunCase: everything one closed-loop run needs except the gains: the
// simulated plant, the controller's own model of it, the actuator limits,
// the start and target angles and the simulator settings. A problem file
// resolves to one; compare's scenarios and robust tuning vary its plant or
// settings, and the objective of tuning evaluates gains on it.
#pragma once

#include "control/controller.h"
#include "control/gains.h"
#include "model/arm_params.h"
#include "model/chain_arm.h"
#include "sim/simulator.h"
#include "sim/uncertainty.h"

namespace armtune {

struct RunCase {
  ArmParams plant;      // the arm that is simulated (the built-in model)
  ArmParams nominal;    // the controller's model B^ of it (tau = B^(q) f)
  // A URDF arm (SPEC section 10): when set, these replace plant and nominal.
  std::shared_ptr<const ChainArm> plant_chain, nominal_chain;
  TorqueLimits limits;  // actuator saturation (none by default)
  JVec q0 = JVec::Zero(2);  // start angles [rad]; the arm starts at rest
  JVec qf = JVec::Zero(2);  // target angles [rad]
  SimConfig sim;        // mode, horizon, tolerances, metric grid, RHS budget
  Reference reference;  // q_d(t) (SPEC section 9); a step goes to qf whatever its own target
  ControlOptions control;  // feedforward, model compensation

  int joints() const { return plant_chain ? plant_chain->joints() : 2; }
};

// Plant k of a stream (sim/uncertainty.h) in place of c's plant: the
// built-in arm's or the URDF chain's draw; the controller keeps its model.
RunCase DrawCase(const RunCase& c, const UncertaintySpec& u, std::uint64_t seed, long k, PlantStream stream);

// One run of `gains` on `c`. Throws InputError for invalid gains or settings;
// divergence is a status in the result.
SimResult SimulateCase(const RunCase& c, const ControllerGains& gains, GridObserver* observer = nullptr);

}  // namespace armtune
