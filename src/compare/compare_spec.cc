#include "compare/compare_spec.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "common/parallel.h"

namespace armtune {

std::span<const EnumName<CompareScenario>> EnumNames(CompareScenario) {
  static constexpr EnumName<CompareScenario> kNames[] = {
      {CompareScenario::kNominal, "nominal"},          {CompareScenario::kSampled, "sampled"},
      {CompareScenario::kPaperPrinted, "paper-printed"}, {CompareScenario::kTorqueLimit, "torque-limit"},
      {CompareScenario::kMismatch, "mismatch"},         {CompareScenario::kNoise, "noise"}};
  return kNames;
}
std::string_view ToString(CompareScenario s) { return EnumToString(s); }

std::vector<CompareScenario> AllCompareScenarios() {
  std::vector<CompareScenario> v;
  for (const auto& e : EnumNames(CompareScenario{})) v.push_back(e.value);
  return v;
}

std::string CompareSpec::Validate() const {
  if (scenarios.empty()) return "scenarios = [] must name at least one scenario";
  if (sample_rates_hz.empty()) return "sample_rates_hz = [] must hold at least one rate";
  for (double hz : sample_rates_hz)
    if (!(hz > 0) || !std::isfinite(hz) || hz > 1e6) return fmt::format("sample_rates_hz: {} must lie in (0, 1e6] Hz", hz);
  if (torque_limit)
    for (int i = 0; i < torque_limit->size(); ++i)
      if (!((*torque_limit)[i] > 0)) return fmt::format("torque_limit[{}] = {} must be > 0 N m", i + 1, (*torque_limit)[i]);
  if (!(torque_limit_ratio > 0)) return fmt::format("torque_limit_ratio = {} must be > 0", torque_limit_ratio);
  if (draws < 1 || draws > 1'000'000) return fmt::format("draws = {} must lie in [1, 1e6]", draws);
  if (!(noise_q_rad >= 0)) return fmt::format("noise_q = {} must be >= 0 rad", noise_q_rad);
  if (!(noise_dq_rad_s >= 0)) return fmt::format("noise_dq = {} must be >= 0 rad/s", noise_dq_rad_s);
  if (!(noise_rate_hz > 0) || noise_rate_hz > 1e6) return fmt::format("noise_rate_hz = {} must lie in (0, 1e6] Hz", noise_rate_hz);
  if (threads < 0 || threads > kMaxThreads)
    return fmt::format("threads = {} must lie in [0, {}] (0 = all cores)", threads, kMaxThreads);
  return {};
}

}  // namespace armtune
