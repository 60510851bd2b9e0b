// The runs a command makes around its search, for its report to render:
// the nominal runs of two gain sets (the response figure, a robust report's
// nominal metrics, a Pareto knee point), the robust check of `tune --robust`,
// compare's rows of the problem's own gains, and `armtune verify`, which
// re-runs all of these from a report alone. report/ formats results; this
// layer simulates.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compare/compare.h"
#include "problem/problem_file.h"
#include "report/paired_runs.h"
#include "report/tune_report.h"
#include "tune/objective.h"
#include "tune/optimizer.h"

namespace armtune {

// `paper` and `other` on the problem's nominal run, with trajectories.
PairedRuns SimulatePair(const ProblemSpec& spec, const ControllerGains& paper, const ControllerGains& other);

// The problem's own gains of each controller it has, as compare's rows.
std::vector<GainSet> PaperGainSets(const ProblemSpec& spec);

// A tuning report's tuned gains, checked to belong to this problem (its
// identity hash); InputError naming `path` otherwise.
GainSet TunedGainSet(const ProblemSpec& spec, const std::string& path);
// compare's rows: the problem's own gains, then each report's tuned gains.
std::vector<GainSet> CompareRows(const ProblemSpec& spec, const std::vector<std::string>& reports);

// SPEC section 8: the paper's and the tuned gains on every training plant of
// `objective` and on [tuning.robust] validate_draws plants of the validation
// stream (compare's mismatch scenario with the robust seed).
RobustCheck CheckRobust(const ProblemSpec& spec, const Objective& objective, const ControllerGains& tuned,
                        int threads, const std::atomic<bool>* stop = nullptr);

// What `armtune tune` (and the Python module's tune) is asked: the
// problem's [tuning] settings unless overridden. -1 / nullopt = the problem's.
struct TuneRequest {
  ControllerKind kind = ControllerKind::kPidSmc;
  bool robust = false;
  std::optional<OptimizerName> optimizer;  // parsed at the edge (ParseOptimizerName)
  long max_evals = -1;
  long long seed = -1;
  int threads = -1;
  const std::atomic<bool>* stop = nullptr;  // Ctrl-C: the best so far, marked interrupted
  std::ostream* log = nullptr;              // the command's notes (stderr), or none
};

// Everything a tune produces, for the report to render.
struct TuneRun {
  std::unique_ptr<Objective> objective;
  TuneOptions options;
  TuneResult result;
  std::vector<Sensitivity> sensitivity;
  long sensitivity_evaluations = 0;
  std::string sensitivity_skipped;
  std::optional<RobustCheck> robust;
  PairedRuns nominal;
  double seconds = 0;
  // The report's input (the run must outlive it).
  TuneReportInput ReportInput(const ProblemSpec& spec, const nlohmann::json& libraries) const;
  nlohmann::json Timing() const;
};

// The search, the sensitivity study (nominal tuning without --max-evals),
// the robust validation (robust) and the nominal runs of both gain sets.
// Throws InputError for bad settings (before any work).
// `progress`, when given, makes the progress display once the budget is known.
TuneRun RunTune(const ProblemSpec& spec, const TuneRequest& request,
                const std::function<TuneProgress*(const TuneOptions&)>& progress = {});

// Re-simulates the paper's and the tuned gains of a report from its embedded
// problem and checks the problem hash and every metric (relative 1e-9), and
// for a robust report its training and validation. Returns the list of
// failures (empty = verified). Throws InputError if the report cannot be
// read as a tuning report.
std::vector<std::string> VerifyTuneReport(const nlohmann::json& report, const std::string& where);

}  // namespace armtune
