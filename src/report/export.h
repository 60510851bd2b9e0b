// `armtune export`: a tuning report's gains in a form another tool reads
// (SPEC section 11).
//
//   ros2_control  a parameter file for ros2_controllers' pid_controller, one
//                 control_toolbox PID per joint (p, i, d, i_clamp_*,
//                 u_clamp_*, antiwindup_strategy, tracking_time_constant),
//                 the URDF's joint names and the controller manager's update
//                 rate. Exactly equivalent only for what that PID computes:
//                 the joint law, PID, sampled mode, no model compensation and
//                 no feedforward of a moving reference; anything else is an
//                 InputError that says why.
//   joint_trajectory_controller
//                 the same PID per joint as the effort loop of ros2_controllers'
//                 joint_trajectory_controller (joints, command_interfaces
//                 [effort], state_interfaces [position, velocity], gains with
//                 ff_velocity_scale 0), under the same conditions, and no
//                 acceleration feedforward of a moving reference.
//   yaml          armtune's own YAML of any tuned gains, with what they need
//                 to mean the same (law, mode, sample time, limits).
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "common/name_value.h"
#include "report/tune_report.h"

namespace armtune {

enum class ExportFormat { kRos2Control, kJointTrajectoryController, kYaml };
// "ros2_control", "joint_trajectory_controller", "yaml"
std::span<const EnumName<ExportFormat>> EnumNames(ExportFormat);
// The --format value: InputError "export --format <text>: expected ros2_control or ... or yaml" otherwise.
ExportFormat ParseExportFormat(std::string_view text);

// The file's text; `source` names the report in its header comment and in
// errors.
std::string ExportGains(const ParsedTuneReport& report, ExportFormat format, const std::string& source);

}  // namespace armtune
