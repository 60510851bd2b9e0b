// Problem files (problems/*.toml, SPEC section 6), loaded strictly into a
// typed ProblemSpec: an unknown or misspelled key, a wrong type or length,
// or a value outside its domain is an InputError whose message starts with
// "<file>:<line>: " and names the key and what was expected. Nothing is
// silently defaulted except the keys SPEC gives defaults for.
//
// Keys (units SI, angles rad; see README.md "Problem files" for the table):
//   name                       string, required
//   [robot]      m, l          [2] > 0, required;  g >= 0 (9.81);
//                model         "lagrange" (default) | "paper-printed"
//   [task]       q0, qf        [2] angles: number or "pi/2"-style string, required
//                duration      > 0 s, required
//   [gains.pid]  kp, kd, ki    [2] >= 0
//   [gains.pid-smc] kp, kd, ki [2] >= 0;  k_sal >= 0, sigma in (0, 1]: scalar or [2]
//   [simulation] mode "continuous" | "sampled"; rtol (1e-8); atol (1e-10);
//                sample_time (0.001 s); metric_step (0.001 s);
//                max_step (0 = 0.1 duration); max_rhs_evals (1e6)
//   [nominal]    m, l          the controller's model of the arm (default: [robot])
//   [actuators]  torque_limit  [2] > 0 N m, saturates tau (default: none)
//   [tuning] ...               see tune/tuning_spec.h
//   [compare] ...              see compare/compare_spec.h
// The gains of the controller in use are required when it is used
// (RequireGains), not at load time.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "compare/compare_spec.h"
#include "pareto/pareto_spec.h"
#include "control/controller.h"
#include "control/gains.h"
#include "model/arm_params.h"
#include "sim/simulator.h"
#include "tune/tuning_spec.h"

namespace armtune {

struct ProblemSpec {
  std::string name;          // human-readable title
  std::string source;        // the file it came from, as given (messages, reports)
  std::string stem;          // file name without .toml: names the results folder
  std::string text;          // the file's exact bytes (hashed and embedded in reports)
  ArmParams robot;           // the simulated plant
  std::optional<ArmParams> nominal;  // the controller's model (robot if unset)
  TorqueLimits limits;
  Vec2 q0{0, 0};             // initial joint angles [rad] (the arm starts at rest)
  Vec2 qf{0, 0};             // target joint angles [rad]
  double duration_s = 0;     // horizon [s]
  std::optional<PidGains> pid;
  std::optional<PidSmcGains> pid_smc;
  SimConfig sim;             // duration_s mirrors the task's duration
  TuningSpec tuning;         // [tuning]: what `armtune tune` optimizes
  CompareSpec compare;       // [compare]: the scenarios of `armtune compare`
  ParetoSpec pareto;         // [pareto]: what `armtune pareto` explores

  ArmParams NominalOrRobot() const { return nominal ? *nominal : robot; }
  // The reference gains of `kind`; throws InputError naming the missing
  // table if the problem does not define them.
  ControllerGains RequireGains(ControllerKind kind) const;
};

// Reads and parses a file. Throws InputError (unreadable file, syntax, keys).
ProblemSpec LoadProblemFile(const std::filesystem::path& path);
// Parses TOML text; `source` names it in messages.
ProblemSpec ParseProblem(std::string_view text, std::string_view source);

// The problem with every default filled in, as TOML that ParseProblem reads
// back to the same spec (written beside each report).
std::string DumpResolvedProblem(const ProblemSpec& spec);

}  // namespace armtune
