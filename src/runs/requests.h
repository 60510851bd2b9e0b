// What `compare` and `pareto` are asked, in one typed form that the command
// line and the Python module both fill and hand to the same functions, so
// that the rules of a request (which metrics an objective may name, which
// scenarios exist, how an override replaces a problem key) are written once.
#pragma once

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "compare/compare.h"
#include "pareto/pareto_spec.h"
#include "problem/problem_file.h"
#include "runs/tune_runs.h"

namespace armtune {

// results/<problem stem>/<command>, relative to the working directory: where
// a command writes by default.
std::filesystem::path DefaultOutDir(const ProblemSpec& spec, std::string_view command);
// The default folder name of `tune`: tune-<controller>[-robust].
std::string TuneFolder(ControllerKind kind, bool robust);

// `names` as scenarios; an unknown one is an InputError "<where> NAME:
// unknown scenario (expected ...)".
std::vector<CompareScenario> ParseScenarios(const std::vector<std::string>& names, std::string_view where);

struct CompareRequest {
  std::vector<std::string> tuned;  // tuning reports whose gains join the rows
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

}  // namespace armtune
