// Test helpers over problem files.
#pragma once

#include "problem/problem_file.h"
#include "tune/objective.h"

namespace armtune::testing {

// The tuning objective of a problem file's controller, as `armtune tune` builds it.
inline Objective ObjectiveOf(const ProblemSpec& spec, ControllerKind kind) {
  return Objective(spec.Case(), spec.PaperGains(kind), spec.tuning);
}

}  // namespace armtune::testing
