// Stand-ins for the optimizer adapters a build leaves out
// (-DARMTUNE_WITH_NLOPT=OFF or -DARMTUNE_WITH_CERES=OFF): asking for one is
// an input error that says how to get it, never a link failure.
#include <fmt/format.h>

#include "common/error.h"
#include "tune/optimizer.h"

namespace armtune {

#ifndef ARMTUNE_HAVE_NLOPT
RestartOutcome RunNlopt(const BoxProblem&, const std::string& algorithm, long, std::uint64_t, const std::atomic<bool>*,
                        nlohmann::json*) {
  throw InputError(fmt::format("optimizer nlopt:{} (also behind \"default\"): this armtune was built without NLopt "
                               "(rebuild with -DARMTUNE_WITH_NLOPT=ON)", algorithm));
}
std::vector<std::string> NloptAlgorithms() { return NloptAlgorithmNames(); }
#endif

#ifndef ARMTUNE_HAVE_CERES
RestartOutcome RunCeres(const BoxProblem&, long, const std::atomic<bool>*, nlohmann::json*) {
  throw InputError("optimizer ceres: this armtune was built without Ceres (rebuild with -DARMTUNE_WITH_CERES=ON)");
}
#endif

}  // namespace armtune
