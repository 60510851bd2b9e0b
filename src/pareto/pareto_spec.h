// The [pareto] section of a problem file (keys in docs/usage.md "pareto").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/name_value.h"
#include "cost/metric_key.h"
#include "tune/tuning_spec.h"

namespace armtune {

// The search: an evolutionary algorithm of pagmo (then, for 2 objectives,
// the epsilon-constraint cross-check), or the epsilon-constraint sweep alone.
enum class ParetoAlgorithm { kNsga2, kMoead, kNspso, kEpsConstraint };
std::span<const EnumName<ParetoAlgorithm>> EnumNames(ParetoAlgorithm);
std::string_view ToString(ParetoAlgorithm a);

struct ParetoSpec {
  std::vector<MetricKey> objectives{MetricKey::kIse, MetricKey::kPeakTorque};  // 2 to 4, distinct
  ParetoAlgorithm algorithm = ParetoAlgorithm::kNsga2;  // nsga2 | moead | nspso | eps-constraint
  int pop = 64;                          // population (nsga2: a multiple of 4, >= 8)
  int gens = 250;                        // generations
  std::uint64_t seed = 1;
  int threads = 0;                       // 0 = all cores
  // Upper limits folded into a penalty. Default: chattering TV no more than 3x
  // the paper's (a front of gains that chatter more is of no use); {} = none.
  std::vector<MetricLimit> constraints{{MetricKey::kChatteringTv, 3.0, true}};
  double ref_factor = 2.0;               // hypervolume reference point = ref_factor x the paper's objectives
  int eps_points = 40;                   // points of the epsilon-constraint cross-check (2 objectives)
  long eps_evals = 150;                  // evaluations per epsilon-constraint point (a local polish
                                         // from the evolutionary front; 1000 suits --algorithm eps-constraint)
  bool cross_check = true;               // run the epsilon-constraint check after an evolutionary front
  std::vector<MetricLimit> best_under;   // decision support: "lowest first objective with these limits"

  template <class Archive>
  void Serialize(Archive* a) {
    std::map<MetricKey, Limit> cons = ToLimitTable(constraints), best = ToLimitTable(best_under);
    a->Visit(Field("objectives", &objectives));
    a->Visit(Field("algorithm", &algorithm));
    a->Visit(Field("pop", &pop));
    a->Visit(Field("gens", &gens));
    a->Visit(Field("seed", &seed));
    a->Visit(Field("threads", &threads));
    a->Visit(Field("constraints", &cons));
    a->Visit(Field("ref_factor", &ref_factor));
    a->Visit(Field("eps_points", &eps_points));
    a->Visit(Field("eps_evals", &eps_evals));
    a->Visit(Field("cross_check", &cross_check));
    a->Visit(Field("best_under", &best));
    if constexpr (Archive::kReading) {
      constraints = FromLimitTable(cons);
      best_under = FromLimitTable(best);
    }
  }
  bool operator==(const ParetoSpec&) const = default;
  // "" or a sentence that begins with the offending key.
  std::string Validate() const;
};

}  // namespace armtune
