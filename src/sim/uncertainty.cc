#include "sim/uncertainty.h"

#include <fmt/format.h>

#include "common/random.h"

namespace armtune {

std::string UncertaintySpec::Validate() const {
  if (!(mass_tolerance >= 0 && mass_tolerance < 1))
    return fmt::format("mass_tolerance = {} must lie in [0, 1)", mass_tolerance);
  if (!(length_tolerance >= 0 && length_tolerance < 1))
    return fmt::format("length_tolerance = {} must lie in [0, 1)", length_tolerance);
  if (payload_max_kg && !(*payload_max_kg >= 0 && *payload_max_kg <= 1e6))
    return fmt::format("payload_max = {} must lie in [0, 1e6] kg", *payload_max_kg);
  return {};
}

ArmParams DrawPlant(const ArmParams& nominal, const UncertaintySpec& u, std::uint64_t seed, long k, PlantStream stream) {
  const auto salt = static_cast<std::uint64_t>(stream);
  auto sym = [&](int channel) { return 2.0 * Uniform01(seed, k, channel, salt) - 1.0; };
  ArmParams p = nominal;
  for (int i = 0; i < 2; ++i) {
    p.m[i] *= 1.0 + u.mass_tolerance * sym(i);
    p.l[i] *= 1.0 + u.length_tolerance * sym(2 + i);
  }
  p.m[1] += u.PayloadMax(nominal) * Uniform01(seed, k, 4, salt);
  return p;
}

std::shared_ptr<const ChainArm> DrawPlant(const ChainArm& nominal, const UncertaintySpec& u, std::uint64_t seed,
                                          long k, PlantStream stream) {
  const auto salt = static_cast<std::uint64_t>(stream);
  const int n = nominal.joints();
  std::vector<double> scale(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) scale[static_cast<size_t>(i)] = 1.0 + u.mass_tolerance * (2.0 * Uniform01(seed, k, i, salt) - 1.0);
  const double payload = u.PayloadMax(nominal) * Uniform01(seed, k, 2 * kMaxJoints, salt);
  return std::make_shared<const ChainArm>(nominal.Perturbed(scale, payload));
}

}  // namespace armtune
