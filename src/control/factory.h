// MakeController: the one place that turns typed gains into a control law.
#pragma once

#include <memory>
#include <vector>

#include "control/controller.h"

namespace armtune {

// The law of `gains` with `nominal` as its model of the arm. Throws
// InputError if the gains, the reference or the limits do not fit the arm.
std::unique_ptr<Controller> MakeController(const Arm& nominal, const Reference& reference,
                                           const ControlOptions& options, const TorqueLimits& limits,
                                           const ControllerGains& gains);

// Every controller kind, for contract tests run over all of them.
std::vector<ControllerKind> AllControllerKinds();

}  // namespace armtune
