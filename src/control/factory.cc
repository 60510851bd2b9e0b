#include "control/factory.h"

#include "control/pid_controller.h"
#include "control/pid_smc_controller.h"

namespace armtune {

std::unique_ptr<Controller> MakeController(const Arm& nominal, const Reference& reference,
                                           const ControlOptions& options, const TorqueLimits& limits,
                                           const ControllerGains& gains) {
  if (const auto* pid = std::get_if<PidGains>(&gains))
    return std::make_unique<PidController>(nominal, reference, options, limits, *pid);
  return std::make_unique<PidSmcController>(nominal, reference, options, limits, std::get<PidSmcGains>(gains));
}

std::vector<ControllerKind> AllControllerKinds() {
  return {ControllerKind::kPid, ControllerKind::kPidSmc};
}

}  // namespace armtune
