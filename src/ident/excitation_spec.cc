#include "ident/excitation.h"

#include <cmath>

#include <fmt/format.h>

namespace armtune::ident {

// Compiled in every build (the problem file parses [excitation] without
// NLopt too); the search itself is in excitation.cc.
std::string ExcitationSpec::Validate() const {
  if (harmonics < 2 || harmonics > 20)
    return fmt::format("harmonics = {}: must be 2..20 (the first harmonic brings the others to rest at the ends)", harmonics);
  if (!(base_frequency > 0) || !(base_frequency <= 100)) return fmt::format("base_frequency = {}: must be in (0, 100] Hz", base_frequency);
  if (!(duration >= 0) || !std::isfinite(duration)) return fmt::format("duration = {}: must be >= 0 s (0: one period)", duration);
  if (duration > 0) {
    const double periods = duration * base_frequency;
    if (std::abs(periods - std::round(periods)) > 1e-9 * std::max(1.0, periods) || std::round(periods) < 1)
      return fmt::format("duration = {}: must be a whole number of periods of base_frequency = {} Hz (the trajectory "
                         "ends at rest only then)",
                         duration, base_frequency);
  }
  if (!(max_velocity > 0) || !std::isfinite(max_velocity)) return fmt::format("max_velocity = {}: must be > 0 rad/s", max_velocity);
  if (!(max_acceleration > 0) || !std::isfinite(max_acceleration))
    return fmt::format("max_acceleration = {}: must be > 0 rad/s^2", max_acceleration);
  if (!(rate_hz >= 10) || !(rate_hz <= 1e5)) return fmt::format("rate_hz = {}: must be in [10, 1e5] Hz", rate_hz);
  if (Duration() * rate_hz > 1e6) return fmt::format("duration x rate_hz = {:g} samples: at most 1e6", Duration() * rate_hz);
  if (max_evals < 1 || max_evals > 1000000) return fmt::format("max_evals = {}: must be 1..1000000", max_evals);
  return "";
}

}  // namespace armtune::ident
