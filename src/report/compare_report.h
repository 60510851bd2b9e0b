// What `armtune compare` writes.
//
// Output folder (default results/<problem>/compare/):
//   compare.json, compare.md   the tables (every SPEC section 4 metric, change vs the paper's gains)
//   compare.csv                long format: scenario, gain set, statistic, metric, value
//   trajectory-<k>.csv, response.gp/.png   the nominal responses of every row
//   montecarlo.csv, montecarlo.gp/.png     box plots of the mismatch draws
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compare/compare.h"
#include "problem/problem_file.h"
#include "report/report_folder.h"

namespace armtune {


// {"median": {metric: v}, "p95": {...}, "worst": {...}} of a Monte Carlo
// summary (null where a value is not finite, e.g. an unsettled settling time).
nlohmann::json SummaryStatsJson(const McSummary& m);
// The share of draws that settle; null for a reference without a final value.
nlohmann::json SettledShareJson(const McSummary& m);
// The same as table text: "97.5%", or "n/a".
std::string SettledShareText(const McSummary& m);

nlohmann::json CompareJson(const ProblemSpec& spec, const CompareResult& r);
std::string CompareMarkdown(const ProblemSpec& spec, const CompareResult& r);
std::string CompareCsv(const CompareResult& r);

// Writes the files above into `out`.
void WriteCompareReport(ReportFolder& out, const ProblemSpec& spec, const CompareResult& r);

}  // namespace armtune
