// The closed-loop replay of identification (SPEC section 14): the run a log
// states (robot_log.h: its controller, gains and commanded positions) made
// again in simulation on the identified arm and on the problem's own model,
// and compared with the q the log recorded.
#pragma once

#include <string>

#include "ident/identify.h"
#include "ident/robot_log.h"
#include "problem/problem_file.h"
#include "report/identify_report.h"

namespace armtune {

// `log` must state a run (log.states_run()). Each model starts at rest at
// the log's first q and tracks the spline through the commanded positions
// (a SPEC section 9 csv reference, its time from the log's first sample) for
// the log's duration, under the problem's simulation settings, controller
// options, drives and limits; q is compared at every log sample, the
// simulated q linearly interpolated between its grid points. InputError,
// naming the log's line, for gains that do not read as the controller's.
// `which` names the log in the result: "validation" or "log".
ident::Replay ReplayLog(const ProblemSpec& spec, const IdentifiedModel& identified, const ident::RobotLog& log,
                        std::string which);

}  // namespace armtune
