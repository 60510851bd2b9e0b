// What `armtune pareto` writes.
//
// Output folder (default results/<problem>/pareto-<controller>[-<objectives>]/):
//   front.csv        THE front (the non-dominated union of every method's):
//                    gains, objective_<key> per objective, every metric, rank,
//                    feasible, on_front, method
//   front-<algorithm>.csv, front-eps.csv   each method's own front (same columns)
//   population.csv   the final population (same columns)
//   front.json       the front with full metrics, settings, seed, hypervolume and its history,
//                    reference point, the epsilon-front, knee, dominance, library versions
//   pareto.md        the same for people
//   hypervolume.csv  per generation
//   front.gp/.png, hypervolume.gp/.png, response.gp/.png (knee vs the problem's gains),
//   trajectory-paper.csv, trajectory-knee.csv
//   timing.json      wall time and threads (kept apart: not reproducible)
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "pareto/pareto.h"
#include "problem/problem_file.h"
#include "report/paired_runs.h"
#include "report/report_folder.h"

namespace armtune {

nlohmann::json ParetoJson(const ProblemSpec& spec, ControllerKind kind, const ParetoResult& r);
// front.json's whole object: ParetoJson plus the libraries that computed it.
nlohmann::json ParetoFrontJson(const ProblemSpec& spec, ControllerKind kind, const ParetoResult& r,
                               const nlohmann::json& libraries);

// Writes the files above into `out`; returns pareto.md's text. `knee`: the
// problem's gains and the knee point on the nominal run (null: no knee).
std::string WriteParetoReport(ReportFolder& out, const ProblemSpec& spec, ControllerKind kind, const ParetoResult& r,
                              const PairedRuns* knee, const nlohmann::json& libraries, const nlohmann::json& timing);

}  // namespace armtune
