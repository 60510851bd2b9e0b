#include "pareto/pareto_spec.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "common/parallel.h"

namespace armtune {

std::span<const EnumName<ParetoAlgorithm>> EnumNames(ParetoAlgorithm) {
  static constexpr EnumName<ParetoAlgorithm> kNames[] = {{ParetoAlgorithm::kNsga2, "nsga2"},
                                                         {ParetoAlgorithm::kMoead, "moead"},
                                                         {ParetoAlgorithm::kNspso, "nspso"},
                                                         {ParetoAlgorithm::kEpsConstraint, "eps-constraint"}};
  return kNames;
}
std::string_view ToString(ParetoAlgorithm a) { return EnumToString(a); }

std::string ParetoSpec::Validate() const {
  if (objectives.size() < 2 || objectives.size() > 4)
    return fmt::format("objectives must name 2 to 4 metrics, not {}", objectives.size());
  for (size_t i = 0; i < objectives.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (objectives[i] == objectives[j])
        return fmt::format("objectives names {} twice", ToString(objectives[i]));
  if (pop < 8 || pop > 100'000) return fmt::format("pop = {} must lie in [8, 100000]", pop);
  if (algorithm == ParetoAlgorithm::kNsga2 && pop % 4 != 0)
    return fmt::format("pop = {} must be a multiple of 4 for NSGA-II", pop);
  if (gens < 1 || gens > 1'000'000) return fmt::format("gens = {} must lie in [1, 1e6]", gens);
  if (threads < 0 || threads > kMaxThreads)
    return fmt::format("threads = {} must lie in [0, {}] (0 = all cores)", threads, kMaxThreads);
  if (std::string e = ValidateLimits("constraints", constraints); !e.empty()) return e;
  if (!std::isfinite(ref_factor) || ref_factor <= 1) return fmt::format("ref_factor = {} must be > 1", ref_factor);
  if (eps_points < 2 || eps_points > 1000) return fmt::format("eps_points = {} must lie in [2, 1000]", eps_points);
  if (eps_evals < 50 || eps_evals > 10'000'000) return fmt::format("eps_evals = {} must lie in [50, 1e7]", eps_evals);
  if (std::string e = ValidateLimits("best_under", best_under); !e.empty()) return e;
  return {};
}

}  // namespace armtune
