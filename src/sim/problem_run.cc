#include "sim/problem_run.h"

#include "control/factory.h"

namespace armtune {

SimResult SimulateProblem(const ProblemSpec& spec, const ControllerGains& gains, GridObserver* observer,
                          const SimConfig* config) {
  const TwoLinkArm plant(spec.robot);
  const TwoLinkArm nominal(spec.NominalOrRobot());
  const auto ctrl = MakeController(nominal, spec.qf, spec.limits, gains);
  return Simulate(plant, *ctrl, spec.q0, config ? *config : spec.sim, observer);
}

}  // namespace armtune
