// What `simulate`, `compare` and `pareto` are asked (tune's request is in
// runs/tune_runs.h), in one typed form that the command line and the Python
// module both fill and hand to the same functions, so that the rules of a
// request (which metrics an objective may name, which scenarios exist, how an
// override replaces a problem key) are written once.
#pragma once

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "compare/compare.h"
#include "ident/identify.h"
#include "ident/robot_bag.h"
#include "pareto/pareto_spec.h"
#include "problem/problem_file.h"
#include "report/export.h"
#include "report/simulate_report.h"
#include "runs/tune_runs.h"

namespace armtune {

// results/<problem stem>/<command>, relative to the working directory: where
// a command writes by default.
std::filesystem::path DefaultOutDir(const ProblemSpec& spec, std::string_view command);
// The default folder name of `tune`: tune-<controller>[-robust].
std::string TuneFolder(ControllerKind kind, bool robust);
// "pareto-<controller>", plus "-<objective>..." unless the objectives are the
// default ise, peak_torque.
std::string ParetoFolder(ControllerKind kind, const std::vector<MetricKey>& objectives);

// What `simulate` is asked: the problem's plant model and settings unless
// overridden (unset / 0 = the problem's).
struct SimulateRequest {
  ControllerKind kind = ControllerKind::kPidSmc;
  std::optional<DynamicsModel> model;
  std::optional<SimMode> mode;
  std::optional<AntiWindup> antiwindup;
  double rtol = 0, atol = 0, sample_time_s = 0;
  std::optional<ControllerGains> gains;  // unset = the problem's reference gains
  std::string gains_label;               // what the legend calls `gains` (the file's name)
};
// The runs behind simulate's report: the asked controller, and the other one
// with the problem's reference gains when it has them (the figure overlays
// both, as the paper's do), PID first.
struct SimulateOutcome {
  RunCase run_case;  // the plant and settings as run
  std::vector<SimulateRun> runs;
  size_t main = 0;  // the asked controller's run
};
SimulateOutcome RunSimulate(const ProblemSpec& spec, const SimulateRequest& request);
// One run of `gains` on the problem as it is (serve's redraw): the run that
// RunSimulate makes of the same gains, to the bit.
SimulateRun SimulateGains(const ProblemSpec& spec, ControllerKind kind, const ControllerGains& gains, std::string label);
// --gains FILE: a JSON gains object (the keys of a [gains.*] table) or a
// tuning report (its tuned gains); *label gets the legend's text.
ControllerGains ReadGainsFile(const std::string& path, ControllerKind kind, int joints, std::string* label);

// `verify REPORT`: the report re-simulated and every number checked.
struct VerifyOutcome {
  std::vector<std::string> fails;  // empty: verified
  bool interrupted = false;        // an interrupted run's report (best so far)
  bool urdf = false;               // a URDF arm's (reference gains, not the paper's)
  bool robust = false;             // with robust training and validation
  bool identification = false;     // an identification report (the logs identified again)
};
// An identification report is identified again from its embedded problem
// and its logs (found as the report names them, or beside the report, their
// sha256 checked). InputError "verify PATH: not a tuning report (...)" for
// JSON that is neither.
VerifyOutcome RunVerify(const std::string& report_path);

// `export REPORT --format F`: the report's gains as F's text. A report whose
// embedded problem does not match its hash (changed after armtune wrote it)
// is refused.
std::string RunExport(const std::string& report_path, ExportFormat format);

// Writes an export's `text` to `path` through a temporary file of its own
// and a rename, so that a failed write leaves what was there. An existing
// file is replaced only if armtune export wrote it (its first line says
// so); nothing else is overwritten. Errors name `where` ("export --out").
void WriteExportFile(const std::string& path, const std::string& text, std::string_view where);

// `names` as scenarios; an unknown one is an InputError "<where> NAME:
// unknown scenario (expected ...)".
std::vector<CompareScenario> ParseScenarios(const std::vector<std::string>& names, std::string_view where);

struct CompareRequest {
  std::vector<std::string> tuned;  // tuning reports whose gains join the rows
  std::vector<GainSet> given;      // gain sets as they are (the web page's), after the report rows
  // No `tuned`: the reports the problem's own tunes wrote, where they exist
  // (results/<problem>/tune-{pid,pid-smc}[-robust]/report.json), as the
  // command line does.
  bool discover_reports = false;
  std::optional<std::vector<CompareScenario>> scenarios;  // unset = the problem's [compare] scenarios
  int threads = 0;  // 0 = [compare] threads, else all cores
  bool keep_samples = true;  // the Monte Carlo samples, for the report's figure
  const std::atomic<bool>* stop = nullptr;
};

// The rows, scenarios and threads a request resolves to, and the run.
struct CompareRun {
  std::vector<GainSet> rows;
  std::vector<CompareScenario> scenarios;
  int threads = 1;
};
CompareRun ResolveCompare(const ProblemSpec& spec, const CompareRequest& request);
CompareResult RunCompare(const ProblemSpec& spec, const CompareRun& run, const CompareRequest& request);

// `names` as 2 to 4 different objectives, each allowed on this problem's
// reference (no settling time or overshoot on a sine); InputError naming
// `where` otherwise.
std::vector<MetricKey> ParseObjectives(const ProblemSpec& spec, const std::vector<std::string>& names, std::string_view where);

struct ParetoRequest {
  std::optional<std::vector<MetricKey>> objectives;  // unset = [pareto] objectives
  std::optional<ParetoAlgorithm> algorithm;
  int pop = 0, gens = 0;  // 0 = [pareto]'s
  long long seed = -1;    // -1 = [pareto]'s
  bool cross_check = true;  // false = no epsilon-constraint cross-check
};
// The problem's [pareto] with the request's overrides, checked by one set of
// rules (ParetoSpec::Validate, and an epsilon-constraint sweep needs exactly
// 2 objectives). InputError "pareto: ..." otherwise.
ParetoSpec ResolvePareto(const ProblemSpec& spec, const ParetoRequest& request);

// `identify --log LOG [--validate LOG2]` (SPEC section 14) on the problem's
// arm, which must be a chain arm (the built-in one through its URDF twin,
// problems/set2-urdf.toml); threads 0 = [identify] threads, else all cores.
struct IdentifyRequest {
  std::string log, validate;  // validate empty: the log's held-out end; CSV or a bag
  std::string topic = ident::kDefaultLogTopic;  // a bag's sensor_msgs/JointState topic
  int threads = 0;
};
ident::Identification RunIdentify(const ProblemSpec& spec, const IdentifyRequest& request);

// `excite` (SPEC section 14): the problem's [excitation] on its arm (a
// chain arm, as for identify). InputError in a build without NLopt.
// threads: 0 = every core; the result does not depend on it.
ident::Excitation RunExcite(const ProblemSpec& spec, int threads);

}  // namespace armtune
