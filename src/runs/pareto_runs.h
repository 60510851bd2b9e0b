// The runs a Pareto front's report needs beyond the search (a build with
// pagmo only: the header names pareto/pareto.h's result).
#pragma once

#include <optional>

#include "pareto/pareto.h"
#include "problem/problem_file.h"
#include "report/paired_runs.h"
#include "runs/tune_runs.h"

namespace armtune {

// The front's knee beside the reference gains on the nominal run
// (SimulatePair), as pareto.md and its response figure show them; nothing
// when the front has no knee.
inline std::optional<PairedRuns> ParetoKneeRun(const ProblemSpec& spec, ControllerKind kind, const ParetoResult& r) {
  if (r.knee < 0) return std::nullopt;
  return SimulatePair(spec, spec.PaperGains(kind), r.front[static_cast<size_t>(r.knee)].gains);
}

}  // namespace armtune
