// Problem files (problems/*.toml, SPEC section 6): the one header that
// includes every section's spec. Each section is a typed struct that lists
// its keys once, in its Serialize (common/name_value.h); reading is strict
// (io/toml_archive.h: unknown keys first, with did-you-mean; types; then each
// struct's Validate), and the resolved dump writes every key from the same
// lists, so it reads back to an equal problem by construction.
//
// Sections (units SI, angles rad; docs/problem-files.md has the table):
//   name                          string, required
//   [robot]        ArmParams      m, l (required), g, model; or urdf, base, tip (SPEC section 10)
//   [task]         TaskSpec       q0, qf (angles), duration, all required; reference,
//                                 move_time, amplitude, frequency, file (SPEC section 9)
//   [controller]   ControlOptions feedforward, compensation
//   [gains.pid]    PidGains       the paper's gains of each controller; required
//   [gains.pid-smc] PidSmcGains   only when that controller is used (PaperGains)
//   [simulation]   SimConfig      mode, rtol, atol, sample_time, metric_step,
//                                 max_step, max_rhs_evals
//   [nominal]      NominalArm     m, l, or urdf: the controller's model (default: [robot])
//   [actuators]    ActuatorSpec   torque_limit (default: none)
//   [uncertainty]  UncertaintySpec how the real arm may differ (compare's mismatch, robust tuning)
//   [tuning]       TuningSpec     tune/tuning_spec.h
//   [compare]      CompareSpec    compare/compare_spec.h
//   [pareto]       ParetoSpec     pareto/pareto_spec.h
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/name_value.h"
#include "common/vec.h"
#include "compare/compare_spec.h"
#include "ident/excitation.h"
#include "ident/identify.h"
#include "control/gains.h"
#include "control/control_options.h"
#include "control/reference.h"
#include "model/arm_params.h"
#include "pareto/pareto_spec.h"
#include "sim/run_case.h"
#include "sim/simulator.h"
#include "model/uncertainty.h"
#include "tune/tuning_spec.h"

namespace armtune {

// [task]: the move the arm makes, from rest, and the reference it tracks
// (SPEC section 9).
struct TaskSpec {
  JVec q0 = JVec::Zero(2);  // start angles [rad], one per joint
  JVec qf = JVec::Zero(2);  // target angles [rad]; csv, log: may be omitted (the last row)
  double duration_s = 0;  // horizon T [s], in (0, 1e5]
  ReferenceKind reference = ReferenceKind::kStep;
  std::optional<double> move_time_s;    // quintic: duration of the move [s], > 0
  std::optional<JVec> amplitude;        // sine: [rad] per joint
  std::optional<JVec> frequency_hz;     // sine: [Hz] per joint, > 0
  std::optional<std::string> file;      // csv: t, q1 .. qN rows, relative to the problem file
  std::optional<std::string> log;       // log: a robot log (CSV or bag, SPEC section 16), relative to the problem file
  std::optional<std::string> log_topic; // log: a bag's sensor_msgs/JointState topic (default /joint_states)

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("reference", &reference));
    a->Visit(Field("q0", &q0).Required().Angle());
    if (reference == ReferenceKind::kCsv || reference == ReferenceKind::kLog)
      a->Visit(Field("qf", &qf).Angle());
    else
      a->Visit(Field("qf", &qf).Required().Angle());
    a->Visit(Field("duration", &duration_s).Required());
    a->Visit(Field("move_time", &move_time_s));
    a->Visit(Field("amplitude", &amplitude).Angle());
    a->Visit(Field("frequency", &frequency_hz));
    a->Visit(Field("file", &file));
    a->Visit(Field("log", &log));
    a->Visit(Field("log_topic", &log_topic));
  }
  bool operator==(const TaskSpec&) const = default;
  std::string Validate() const;
};

// [gains]: the paper's gains, per controller.
struct GainsSpec {
  std::optional<PidGains> pid;
  std::optional<PidSmcGains> pid_smc;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("pid", &pid));
    a->Visit(Field("pid-smc", &pid_smc));
  }
  bool operator==(const GainsSpec&) const = default;
};

// [nominal]: the controller's model of the arm; g and model are the plant's.
// A URDF arm's nominal model is another URDF file (same base and tip).
struct NominalArm {
  std::optional<Vec2> m;  // [kg], > 0; unset = [robot] m
  std::optional<Vec2> l;  // [m], > 0; unset = [robot] l
  std::optional<std::string> urdf;  // unset = [robot] urdf (then only the drives differ)
  // The controller's own drive values (SPEC section 11), the [robot] keys
  // of the same names; each unset one is the plant's.
  ArmParams drives;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("urdf", &urdf));
    a->Visit(Field("m", &m));
    a->Visit(Field("l", &l));
    drives.VisitDrives(a);
  }
  bool operator==(const NominalArm&) const = default;
  std::string Validate() const;
};

// [actuators]
struct ActuatorSpec {
  std::optional<JVec> torque_limit_Nm;  // symmetric saturation per joint, > 0

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("torque_limit", &torque_limit_Nm));
  }
  bool operator==(const ActuatorSpec&) const = default;
  std::string Validate() const;
};

// Everything a problem file says.
struct ProblemConfig {
  std::string name;  // human-readable title
  ArmParams robot;   // the simulated plant
  TaskSpec task;
  GainsSpec gains;   // the paper's gains
  SimConfig sim;     // sim.duration_s mirrors task.duration_s
  ControlOptions controller;  // [controller] feedforward, compensation
  std::optional<NominalArm> nominal;
  ActuatorSpec actuators;
  UncertaintySpec uncertainty;  // how the real arm may differ from [robot]
  TuningSpec tuning;    // what `armtune tune` optimizes
  CompareSpec compare;  // the scenarios of `armtune compare`
  ParetoSpec pareto;    // what `armtune pareto` explores
  ident::IdentifySpec identify;  // how `armtune identify` reads a log
  ident::ExcitationSpec excitation;  // what `armtune excite` writes
  // Whether a writing archive visits [identify] and [excitation] (reading
  // always does): the other commands' resolved problems leave them out, so
  // their reports have the bytes they had before the sections existed.
  bool write_identification = true;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("name", &name).Required());
    a->Visit(Field("robot", &robot).Required());
    a->Visit(Field("task", &task).Required());
    if constexpr (Archive::kReading) sim.duration_s = task.duration_s;  // before [simulation] is validated
    a->Visit(Field("gains", &gains));
    a->Visit(Field("simulation", &sim));
    a->Visit(Field("controller", &controller));
    a->Visit(Field("nominal", &nominal));
    a->Visit(Field("actuators", &actuators));
    a->Visit(Field("uncertainty", &uncertainty));
    // A reference without a final value has no overshoot: the default limits drop it.
    if constexpr (Archive::kReading)
      if (task.reference == ReferenceKind::kSine) std::erase_if(tuning.constraints, [](const MetricLimit& l) { return NeedsFinalValue(l.metric); });
    a->Visit(Field("tuning", &tuning));
    a->Visit(Field("compare", &compare));
    a->Visit(Field("pareto", &pareto));
    if (Archive::kReading || write_identification) {
      a->Visit(Field("identify", &identify));
      a->Visit(Field("excitation", &excitation));
    }
  }
  bool operator==(const ProblemConfig&) const = default;
  // Rules across sections (a section's own rules are in its Validate).
  std::string Validate() const;
};

// A problem file as loaded: its configuration and where it came from.
struct ProblemSpec : ProblemConfig {
  std::string source;  // the file it came from, as given (messages, reports)
  std::string stem;    // file name without .toml: names the results folder
  std::string text;    // the file's exact bytes (hashed and embedded in reports)
  // reference = "csv": the spline through the file's rows, and the file's sha256.
  std::shared_ptr<const CubicSplinePath> csv_path;
  std::string csv_sha256;
  std::string csv_text;  // the file's bytes (embedded in tune reports, so that verify needs no file)
  // [robot] urdf (and [nominal] urdf): the chain, and the file's bytes
  // (hashed into the identity and embedded in tune reports).
  std::shared_ptr<const ChainArm> arm, nominal_arm;
  std::string urdf_text, nominal_urdf_text;

  // The simulated arm ([robot]) and the controller's model of it ([nominal],
  // by default the same arm).
  Arm Plant() const;
  Arm Nominal() const;
  // N: 2 for the built-in arm, the chain's joints for a URDF arm.
  int joints() const { return Plant().joints(); }
  // What the problem's own gains are called in tables, legends and
  // messages: "paper" for the built-in arm (the paper's Table I), "reference"
  // for a URDF arm (its problem file's start gains are nobody's paper).
  std::string reference_label() const { return Plant().reference_label(); }
  // The same before "gains" in a sentence: "the paper's gains", "the reference gains".
  std::string reference_possessive() const {
    const std::string l = reference_label();
    return l == "paper" ? "paper's" : l;
  }
  // Joint names for reports: the URDF's, or "joint1", "joint2".
  std::vector<std::string> joint_names() const;

  // The run the problem describes: [robot], [nominal], [actuators], [task], [simulation].
  RunCase Case() const;
  // The paper's gains of `kind`; throws InputError naming the missing table.
  ControllerGains PaperGains(ControllerKind kind) const;
  bool HasGains(ControllerKind kind) const;
  // The problem's identity, which reports carry and `compare` and `verify`
  // check: the sha256 of what the file says (parsed, so comments and layout
  // do not count) without what cannot change a tuned result: name,
  // [compare], [pareto] and [tuning] threads, plus the bytes of a csv
  // reference's file. Adding a key to armtune does not change the identity
  // of an existing file.
  std::string IdentityHash() const;
};

// Reads and parses a file. Throws InputError (unreadable file, syntax, keys).
ProblemSpec LoadProblemFile(const std::filesystem::path& path);
// The paper's parameter set n, problems/setN.toml, from the first folder of:
// the working folder, $ARMTUNE_DATA_DIR, and <root>/share/armtune for each
// of `roots` (where the caller's binary or module lives: <prefix> once
// installed, the build folder in a build tree). `who` ("--set 3") begins the
// InputError that names every folder looked in.
ProblemSpec LoadPaperSet(int n, const std::vector<std::filesystem::path>& roots, std::string_view who);
// Files a problem refers to, as embedded in a report (so that verify reads
// no file): unset ones are read from disk relative to `source`.
struct ProblemAttachments {
  std::optional<std::string> reference_csv, robot_urdf, nominal_urdf;
  // [uncertainty] identified: the distribution's canonical JSON
  // (IdentifiedDraws::text), not the whole identification report.
  std::optional<std::string> identified_draws;
  // A report's embedded problem: every file it refers to must be attached;
  // nothing is read from disk (a missing one is an InputError).
  bool sealed = false;
};
// Parses TOML text; `source` names it in messages, and the files it refers
// to (a csv reference, URDF arms) are read relative to it unless given.
ProblemSpec ParseProblem(std::string_view text, std::string_view source, const ProblemAttachments& files = {});

// The problem with every key written out (defaults filled in), as TOML that
// ParseProblem reads back to an equal ProblemConfig.
// `identification`: with [identify] and [excitation] (the commands that read
// them); the others write them only when the file sets them.
std::string DumpResolvedProblem(const ProblemSpec& spec, bool identification = false);

}  // namespace armtune
