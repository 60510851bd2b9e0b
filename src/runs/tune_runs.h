// The runs a command makes around its search, for its report to render:
// the nominal runs of two gain sets (the response figure, a robust report's
// nominal metrics, a Pareto knee point), the robust check of `tune --robust`,
// compare's rows of the problem's own gains, and `armtune verify`, which
// re-runs all of these from a report alone. report/ formats results; this
// layer simulates.
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compare/compare.h"
#include "problem/problem_file.h"
#include "report/paired_runs.h"
#include "report/tune_report.h"
#include "tune/objective.h"

namespace armtune {

// `paper` and `other` on the problem's nominal run, with trajectories.
PairedRuns SimulatePair(const ProblemSpec& spec, const ControllerGains& paper, const ControllerGains& other);

// The problem's own gains of each controller it has, as compare's rows.
std::vector<GainSet> PaperGainSets(const ProblemSpec& spec);

// SPEC section 8: the paper's and the tuned gains on every training plant of
// `objective` and on [tuning.robust] validate_draws plants of the validation
// stream (compare's mismatch scenario with the robust seed).
RobustCheck CheckRobust(const ProblemSpec& spec, const Objective& objective, const ControllerGains& tuned,
                        int threads, const std::atomic<bool>* stop = nullptr);

// Re-simulates the paper's and the tuned gains of a report from its embedded
// problem and checks the problem hash and every metric (relative 1e-9), and
// for a robust report its training and validation. Returns the list of
// failures (empty = verified). Throws InputError if the report cannot be
// read as a tuning report.
std::vector<std::string> VerifyTuneReport(const nlohmann::json& report, const std::string& where);

}  // namespace armtune
