#include "model/uncertainty.h"

#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "common/fast_math.h"
#include "common/random.h"

namespace armtune {

std::string UncertaintySpec::Validate() const {
  if (!(mass_tolerance >= 0 && mass_tolerance < 1))
    return fmt::format("mass_tolerance = {} must lie in [0, 1)", mass_tolerance);
  if (!(length_tolerance >= 0 && length_tolerance < 1))
    return fmt::format("length_tolerance = {} must lie in [0, 1)", length_tolerance);
  if (friction_tolerance && !(*friction_tolerance >= 0 && *friction_tolerance < 1))
    return fmt::format("friction_tolerance = {} must lie in [0, 1)", *friction_tolerance);
  if (payload_max_kg && !(*payload_max_kg >= 0 && *payload_max_kg <= 1e6))
    return fmt::format("payload_max = {} must lie in [0, 1e6] kg", *payload_max_kg);
  if (confidence && !(*confidence > 0 && *confidence <= 10))
    return fmt::format("confidence = {} must lie in (0, 10] (standard deviations)", *confidence);
  if (identified && identified->empty()) return "identified must name an identification report (report.json)";
  return {};
}

Eigen::VectorXd IdentifiedCoordinates(const IdentifiedDraws& d, double confidence, std::uint64_t seed, PlantStream stream,
                                      long k) {
  const long p = d.theta.size();
  const std::uint64_t salt = static_cast<std::uint64_t>(stream) ^ 0x6964656e746966ULL;
  std::vector<double> z(static_cast<size_t>(p));
  for (long i = 0; i < p; ++i) {  // Box-Muller, a pair of uniforms of its own per coordinate
    const double u1 = Uniform01(seed, k * p + i, 0, salt), u2 = Uniform01(seed, k * p + i, 1, salt);
    z[static_cast<size_t>(i)] = std::sqrt(-2.0 * FastLog(u1)) * FastCos(2.0 * 3.14159265358979323846 * u2);
  }
  Eigen::VectorXd theta(p);
  for (long i = 0; i < p; ++i) {
    double s = 0;
    for (long j = 0; j <= i; ++j) s += d.factor(i, j) * z[static_cast<size_t>(j)];
    theta[i] = d.theta[i] + confidence * s;
  }
  return theta;
}

}  // namespace armtune
