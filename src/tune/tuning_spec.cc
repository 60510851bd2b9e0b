#include "tune/tuning_spec.h"

#include <limits>

namespace armtune {

namespace {
constexpr std::pair<MetricKey, std::string_view> kNames[] = {
    {MetricKey::kIse, "ise"},
    {MetricKey::kIae, "iae"},
    {MetricKey::kItae, "itae"},
    {MetricKey::kSettlingTime, "settling_time"},
    {MetricKey::kOvershoot, "overshoot_pct"},
    {MetricKey::kPeakTorque, "peak_torque"},
    {MetricKey::kChatteringTv, "chattering_tv"},
    {MetricKey::kControlEnergy, "control_energy"},
};
}  // namespace

std::string_view ToString(MetricKey key) {
  for (const auto& [k, n] : kNames)
    if (k == key) return n;
  return "?";
}

bool ParseMetricKey(std::string_view text, MetricKey* out) {
  for (const auto& [k, n] : kNames)
    if (n == text) {
      *out = k;
      return true;
    }
  return false;
}

std::vector<MetricKey> AllMetricKeys() {
  std::vector<MetricKey> v;
  for (const auto& [k, n] : kNames) v.push_back(k);
  return v;
}

double MetricValue(const Metrics& m, MetricKey key) {
  switch (key) {
    case MetricKey::kIse: return m.ise;
    case MetricKey::kIae: return m.iae;
    case MetricKey::kItae: return m.itae;
    case MetricKey::kSettlingTime:
      return m.settling_time ? *m.settling_time : std::numeric_limits<double>::infinity();
    case MetricKey::kOvershoot: return m.overshoot_pct;
    case MetricKey::kPeakTorque: return m.peak_torque;
    case MetricKey::kChatteringTv: return m.chattering_tv;
    case MetricKey::kControlEnergy: return m.control_energy;
  }
  return 0;
}

}  // namespace armtune
