// What `armtune tune` writes, rendered from results it is given (the runs
// behind them are made by runs/tune_runs.h; `armtune verify` is there too).
//
// Output folder (default results/<problem>/tune-<controller>/):
//   report.json     the whole result (below); byte-identical between two runs
//                   with the same seed, whatever the thread count
//   report.md       the same for people: tables and figures
//   history.csv     every evaluation: eval, restart, cost, max_violation, feasible, best_feasible
//   timing.json     wall time, evaluations per second, threads (kept apart: not reproducible)
//   trajectory-paper.csv, trajectory-tuned.csv, response.gp/.png       paper vs tuned
//   convergence.gp/.png                                               best feasible cost per evaluation
//   robust.csv, robust.gp/.png (--robust)  every training and validation run, box plots of
//                                          paper vs tuned, training vs validation
//
// report.json keys: armtune_version, command, problem {source, name, sha256,
// text (the file's exact bytes), resolved}, controller, model, mode,
// simulation {...}, tuning {cost, constraints, decision_variables}, optimizer
// {...}, seed, evaluations, stop_reason, interrupted, feasible, gains
// {paper, tuned} (each readable by `simulate --gains`), metrics
// {paper, tuned}, constraints [...], sensitivity [...], libraries {...}.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compare/compare.h"
#include "problem/problem_file.h"
#include "report/paired_runs.h"
#include "report/report_folder.h"
#include "tune/objective.h"
#include "tune/optimizer.h"

namespace armtune {

// What relaxing one constraint by 10% buys (re-tuned from the best point).
struct Sensitivity {
  std::string constraint;   // its name in Objective::ConstraintNames()
  bool binding = false;     // g_j >= -1e-3 at the tuned point
  double relaxed_cost = 0;  // best feasible cost with that limit x 1.1 (NaN if none found)
};

// What robust tuning is judged by (SPEC section 8): the paper's and the
// tuned gains on every training plant, and on validate_draws plants of the
// validation stream that the optimizer never saw (compare's mismatch
// scenario with seed = [tuning.robust] seed, so the two agree exactly).
struct RobustCheck {
  std::vector<RunOutcome> train_paper_runs, train_tuned_runs;  // every training run, in plant-set order
  McSummary train_paper, train_tuned;                          // their summaries
  Evaluation tuned_aggregate;          // the objective's view of the tuned gains
  CompareResult validation;            // rows: paper, tuned; one "mismatch" scenario
};
nlohmann::json RobustJson(const ProblemSpec& spec, const Objective& objective, const RobustCheck& check);

struct TuneReportInput {
  const ProblemSpec* problem;
  const Objective* objective;
  const TuneResult* result;
  const PairedRuns* nominal;  // the paper's (reference) and the tuned gains on the nominal plant
  std::uint64_t seed;
  std::vector<Sensitivity> sensitivity;
  nlohmann::json libraries;
  const RobustCheck* robust = nullptr;  // set for `tune --robust`
  std::string sensitivity_skipped;      // why there is no sensitivity study (empty: none, or robust)
};

nlohmann::json TuneReportJson(const TuneReportInput& in);
std::string TuneReportMarkdown(const TuneReportInput& in, const nlohmann::json& report);

// Writes the files above into `out`; timing goes to timing.json only.
void WriteTuneReport(ReportFolder& out, const TuneReportInput& in, const nlohmann::json& timing);

// What a tuning report says, read and checked for shape (no simulation):
// the embedded problem, the controller and both gain sets. Throws
// InputError for anything that is not a tuning report.
struct ParsedTuneReport {
  ProblemSpec spec;
  ControllerKind kind;
  ControllerGains paper, tuned;
};
ParsedTuneReport ParseTuneReport(const nlohmann::json& report, const std::string& where);
// A report's "problem" object: the problem file's text and the files it
// refers to, parsed sealed (nothing read from disk); InputError "<where>:
// not <what_report> (...)" otherwise. And the object a report embeds.
ProblemSpec ParseEmbeddedProblem(const nlohmann::json& problem, const std::string& where, const std::string& what_report);
nlohmann::json EmbeddedProblemJson(const ProblemSpec& spec);

}  // namespace armtune
