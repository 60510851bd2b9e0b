// MakeController: the one place that turns typed gains into a control law.
#pragma once

#include <memory>
#include <vector>

#include "control/controller.h"

namespace armtune {

// Throws InputError if the gains are invalid.
std::unique_ptr<Controller> MakeController(const TwoLinkArm& nominal, const Vec2& target,
                                           const TorqueLimits& limits,
                                           const ControllerGains& gains);
// The same for any reference and options.
std::unique_ptr<Controller> MakeController(const TwoLinkArm& nominal, const Reference& reference,
                                           const ControlOptions& options, const TorqueLimits& limits,
                                           const ControllerGains& gains);

// The same with a URDF chain as the nominal model.
std::unique_ptr<Controller> MakeController(std::shared_ptr<const ChainArm> nominal, const Reference& reference,
                                           const ControlOptions& options, const TorqueLimits& limits,
                                           const ControllerGains& gains);

// Every controller kind, for contract tests run over all of them.
std::vector<ControllerKind> AllControllerKinds();

}  // namespace armtune
