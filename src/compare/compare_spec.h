// The [compare] section of a problem file: which scenarios `armtune compare`
// runs and their settings (see compare/compare.h for what each one means).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/name_value.h"
#include "common/vec.h"

namespace armtune {

// The scenarios of `armtune compare` (compare/compare.h says what each does).
enum class CompareScenario { kNominal, kSampled, kPaperPrinted, kTorqueLimit, kMismatch, kNoise };
std::span<const EnumName<CompareScenario>> EnumNames(CompareScenario);
std::string_view ToString(CompareScenario s);
// Every scenario, in the order compare runs them by default.
std::vector<CompareScenario> AllCompareScenarios();

struct CompareSpec {
  std::vector<CompareScenario> scenarios = AllCompareScenarios();
  std::vector<double> sample_rates_hz{1000.0, 200.0};  // [Hz], > 0
  std::optional<JVec> torque_limit;  // [N m] per joint; unset = torque_limit_ratio x the paper gains' smallest peak
  double torque_limit_ratio = 0.8;   // > 0
  int draws = 200;                   // mismatch Monte Carlo draws ([uncertainty] says how plants vary), >= 1
  std::uint64_t seed = 1;            // Monte Carlo and noise seed
  double noise_q_rad = 1e-3;         // measurement noise standard deviation on q [rad]
  double noise_dq_rad_s = 1e-2;      // on dq [rad/s]
  double noise_rate_hz = 1000.0;     // sample rate of the noise scenario [Hz]
  int threads = 0;                   // 0 = all cores

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("scenarios", &scenarios));
    a->Visit(Field("sample_rates_hz", &sample_rates_hz));
    a->Visit(Field("torque_limit", &torque_limit));
    a->Visit(Field("torque_limit_ratio", &torque_limit_ratio));
    a->Visit(Field("draws", &draws));
    a->Visit(Field("seed", &seed));
    a->Visit(Field("noise_q", &noise_q_rad));
    a->Visit(Field("noise_dq", &noise_dq_rad_s));
    a->Visit(Field("noise_rate_hz", &noise_rate_hz));
    a->Visit(Field("threads", &threads));
  }
  bool operator==(const CompareSpec&) const = default;
  // "" or a sentence that begins with the offending key.
  std::string Validate() const;
};

}  // namespace armtune
