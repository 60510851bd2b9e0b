#include "sim/run_case.h"

#include "control/factory.h"

namespace armtune {

RunCase DrawCase(const RunCase& base, const UncertaintySpec& u, std::uint64_t seed, long k, PlantStream stream) {
  RunCase c = base;
  c.plant = base.plant.Perturbed(u, seed, stream, k);
  return c;
}

SimResult SimulateCase(const RunCase& c, const ControllerGains& gains, GridObserver* observer) {
  const auto ctrl = MakeController(c.nominal, c.reference, c.control, c.limits, gains);
  return Simulate(c.plant, *ctrl, c.q0, c.sim, observer);
}

}  // namespace armtune
