// The [pareto] section of a problem file (keys in README.md "Pareto fronts").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tune/tuning_spec.h"

namespace armtune {

struct ParetoSpec {
  std::vector<MetricKey> objectives{MetricKey::kIse, MetricKey::kPeakTorque};  // 2 to 4
  std::string algorithm = "nsga2";       // nsga2 | moead | nspso | eps-constraint
  int pop = 64;                          // population (nsga2: a multiple of 4, >= 8)
  int gens = 100;                        // generations
  std::uint64_t seed = 1;
  int threads = 0;                       // 0 = all cores
  std::vector<MetricLimit> constraints;  // upper limits folded into a penalty (default: none)
  double ref_factor = 2.0;               // hypervolume reference point = ref_factor x the paper's objectives
  int eps_points = 40;                   // points of the epsilon-constraint cross-check (2 objectives)
  long eps_evals = 1000;                 // evaluations per epsilon-constraint point
  bool cross_check = true;               // run the epsilon-constraint check after an evolutionary front
  std::vector<MetricLimit> best_under;   // decision support: "lowest first objective with these limits"
};

}  // namespace armtune
