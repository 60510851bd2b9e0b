#include "control/factory.h"

#include "control/pid_controller.h"
#include "control/pid_smc_controller.h"

namespace armtune {

std::unique_ptr<Controller> MakeController(const TwoLinkArm& nominal, const Vec2& target,
                                           const TorqueLimits& limits,
                                           const ControllerGains& gains) {
  if (const auto* pid = std::get_if<PidGains>(&gains))
    return std::make_unique<PidController>(nominal, target, limits, *pid);
  return std::make_unique<PidSmcController>(nominal, target, limits, std::get<PidSmcGains>(gains));
}

std::vector<ControllerKind> AllControllerKinds() {
  return {ControllerKind::kPid, ControllerKind::kPidSmc};
}

}  // namespace armtune
