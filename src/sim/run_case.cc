#include "sim/run_case.h"

#include "common/lanes.h"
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

namespace {
// Whether a controller built for a would be the same for b: conservative
// (a tracking reference, or a chain arm not shared, counts as different).
bool SameButPlant(const RunCase& a, const RunCase& b) {
  auto same_vec = [](const JVec& x, const JVec& y) { return x.size() == y.size() && x == y; };
  const TwoLinkArm *na = a.nominal.two_link(), *nb = b.nominal.two_link();
  const bool same_nominal = na && nb ? na->params() == nb->params() : a.nominal.SameObject(b.nominal);
  return same_nominal && a.sim == b.sim && same_vec(a.q0, b.q0) && same_vec(a.limits.max_abs, b.limits.max_abs) &&
         a.control == b.control && a.reference.is_step() && b.reference.is_step() &&
         same_vec(a.reference.final_value(), b.reference.final_value());
}

// SimulateCases, optionally cut after the first run that does not complete.
std::vector<SimResult> RunCases(std::span<const RunCase> cases, const ControllerGains& gains, bool until_failure) {
  std::vector<SimResult> out;
  out.reserve(cases.size());
  size_t begin = 0;
  while (begin < cases.size()) {
    // The run of cases that share cases[begin]'s controller, in groups of
    // kLanes so that a failure stops the work soon.
    size_t end = begin + 1;
    while (end < cases.size() && end - begin < static_cast<size_t>(kLanes) && SameButPlant(cases[begin], cases[end]))
      ++end;
    const RunCase& c = cases[begin];
    std::vector<SimResult> part;
    if (end - begin == 1) {
      part.push_back(SimulateCase(c, gains));
    } else {
      const auto ctrl = MakeController(c.nominal, c.reference, c.control, c.limits, gains);
      std::vector<const Arm*> plants;
      for (size_t k = begin; k < end; ++k) plants.push_back(&cases[k].plant);
      part = SimulateEach(plants, *ctrl, c.q0, c.sim);
    }
    for (SimResult& r : part) {
      out.push_back(std::move(r));
      if (until_failure && !out.back().status.ok()) return out;
    }
    begin = end;
  }
  return out;
}
}  // namespace

std::vector<SimResult> SimulateCases(std::span<const RunCase> cases, const ControllerGains& gains) {
  return RunCases(cases, gains, false);
}
std::vector<SimResult> SimulateCasesUntilFailure(std::span<const RunCase> cases, const ControllerGains& gains) {
  return RunCases(cases, gains, true);
}

}  // namespace armtune
