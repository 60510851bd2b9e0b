// The [compare] section of a problem file: which scenarios `armtune compare`
// runs and their settings (see compare/compare.h for what each one means).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/vec.h"

namespace armtune {

struct CompareSpec {
  std::vector<std::string> scenarios{"nominal", "sampled", "paper-printed", "torque-limit", "mismatch", "noise"};
  std::vector<double> sample_rates_hz{1000.0, 200.0};
  std::optional<Vec2> torque_limit;  // [N m]; unset = torque_limit_ratio x the paper gains' smallest peak
  double torque_limit_ratio = 0.8;
  int draws = 200;
  double mass_tolerance = 0.2;       // relative, in [0, 1)
  double length_tolerance = 0.2;     // relative, in [0, 1)
  std::optional<double> payload_max; // [kg]; unset = 0.2 m2
  std::uint64_t seed = 1;
  double noise_q = 1e-3;             // [rad]
  double noise_dq = 1e-2;            // [rad/s]
  double noise_rate_hz = 1000.0;
  int threads = 0;                   // 0 = all cores
};

inline const std::vector<std::string>& CompareScenarioNames() {
  static const std::vector<std::string> names{"nominal", "sampled", "paper-printed", "torque-limit", "mismatch", "noise"};
  return names;
}

}  // namespace armtune
