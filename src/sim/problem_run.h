// SimulateProblem: one run of a problem file's arm with the given gains:
// plant = [robot], controller model = [nominal] (or [robot]), actuator limits,
// start q0, target qf, [simulation] settings (or `config` if given).
#pragma once

#include "control/gains.h"
#include "io/problem_file.h"
#include "sim/simulator.h"

namespace armtune {

SimResult SimulateProblem(const ProblemSpec& spec, const ControllerGains& gains, GridObserver* observer = nullptr,
                          const SimConfig* config = nullptr);

}  // namespace armtune
