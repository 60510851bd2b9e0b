// What `armtune identify` writes (SPEC section 14).
//
// Output folder (default results/<problem>/identify/):
//   report.json            the base parameters (value, standard error, relative
//                          standard deviation, the problem's value), their
//                          covariance, the condition number, the noise and the
//                          torque residual RMS per joint on the fit and the
//                          validation data, for the fit and the problem's model
//   report.md              the same as tables
//   torque.csv, torque.gp, torque.png
//                          measured against predicted torque per joint
//   problem.resolved.toml  the problem as run, defaults filled in
//   identified.urdf        the problem's URDF with the physically consistent
//                          parameters: each body's <inertial>, each joint's
//                          <dynamics damping friction> (a build with Ceres)
//   identified.toml        the problem on identified.urdf, the drives' armature,
//                          damping and friction in [robot], no [nominal]
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "ident/identify.h"
#include "problem/problem_file.h"
#include "report/report_folder.h"

namespace armtune {

nlohmann::json IdentifyJson(const ProblemSpec& spec, const ident::Identification& id, const nlohmann::json& versions);
std::string IdentifyMarkdown(const ProblemSpec& spec, const ident::Identification& id);
// The console's summary: fit and validation RMS per joint beside the problem's model's.
std::string IdentifySummary(const ProblemSpec& spec, const ident::Identification& id);
// The identified arm as a problem (a build with Ceres, a URDF arm): what
// identified.toml says (its csv or log reference still relative to the
// problem's folder) and the text identified.urdf holds; nullopt otherwise.
struct IdentifiedModel {
  ProblemConfig config;
  std::string urdf;
};
std::optional<IdentifiedModel> IdentifiedProblem(const ProblemSpec& spec, const ident::Identification& id);
void WriteIdentifyReport(ReportFolder& out, const ProblemSpec& spec, const ident::Identification& id,
                         const nlohmann::json& versions);

}  // namespace armtune
