#include "sim/run_case.h"

#include "control/factory.h"

namespace armtune {

RunCase DrawCase(const RunCase& base, const UncertaintySpec& u, std::uint64_t seed, long k, PlantStream stream) {
  RunCase c = base;
  if (base.plant_chain) {
    c.nominal_chain = base.nominal_chain ? base.nominal_chain : base.plant_chain;
    c.plant_chain = DrawPlant(*base.plant_chain, u, seed, k, stream);
  } else {
    c.plant = DrawPlant(base.plant, u, seed, k, stream);
  }
  return c;
}

SimResult SimulateCase(const RunCase& c, const ControllerGains& gains, GridObserver* observer) {
  if (c.plant_chain) {
    const Reference ref = c.reference.is_step() ? Reference::Step(c.qf) : c.reference;
    const auto ctrl = MakeController(c.nominal_chain ? c.nominal_chain : c.plant_chain, ref, c.control, c.limits, gains);
    return Simulate(*c.plant_chain, *ctrl, c.q0, c.sim, observer);
  }
  const TwoLinkArm plant(c.plant);
  const TwoLinkArm nominal(c.nominal);
  const Reference ref = c.reference.is_step() ? Reference::Step(c.qf) : c.reference;
  const auto ctrl = MakeController(nominal, ref, c.control, c.limits, gains);
  return Simulate(plant, *ctrl, c.q0, c.sim, observer);
}

}  // namespace armtune
