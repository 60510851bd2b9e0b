// What `armtune excite` writes (SPEC section 14).
//
// Output folder (default results/<problem>/excite/):
//   trajectory.csv         t, q1..qN, dq1..dqN, ddq1..ddqN: the robot's run, and a
//                          [task] reference = "csv" file (q is read)
//   excitation.json        the Fourier coefficients, the limits applied, the
//                          condition numbers (the trajectory's, a random one's)
//   report.md              the same in words; trajectory.png
//   problem.resolved.toml  the problem as run
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "ident/excitation.h"
#include "problem/problem_file.h"
#include "report/report_folder.h"

namespace armtune {

nlohmann::json ExcitationJson(const ProblemSpec& spec, const ident::Excitation& e);
std::string ExcitationSummary(const ProblemSpec& spec, const ident::Excitation& e);
void WriteExciteReport(ReportFolder& out, const ProblemSpec& spec, const ident::Excitation& e);

}  // namespace armtune
