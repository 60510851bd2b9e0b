#include "cost/metric_key.h"

#include <limits>

namespace armtune {

std::span<const EnumName<MetricKey>> EnumNames(MetricKey) {
  static constexpr EnumName<MetricKey> kNames[] = {
      {MetricKey::kIse, "ise"},
      {MetricKey::kIae, "iae"},
      {MetricKey::kItae, "itae"},
      {MetricKey::kSettlingTime, "settling_time"},
      {MetricKey::kOvershoot, "overshoot_pct"},
      {MetricKey::kPeakTorque, "peak_torque"},
      {MetricKey::kChatteringTv, "chattering_tv"},
      {MetricKey::kControlEnergy, "control_energy"},
      {MetricKey::kMaxError, "max_error"},
      {MetricKey::kRmsError, "rms_error"},
  };
  return kNames;
}

std::string_view ToString(MetricKey key) { return EnumToString(key); }
bool ParseMetricKey(std::string_view text, MetricKey* out) { return EnumFromString(text, out); }

std::vector<MetricKey> AllMetricKeys() {
  std::vector<MetricKey> v;
  for (const auto& e : EnumNames(MetricKey{})) v.push_back(e.value);
  return v;
}

std::string_view UnitOf(MetricKey key) {
  switch (key) {
    case MetricKey::kIse: return "rad^2 s";
    case MetricKey::kIae: return "rad s";
    case MetricKey::kItae: return "rad s^2";
    case MetricKey::kSettlingTime: return "s";
    case MetricKey::kOvershoot: return "%";
    case MetricKey::kPeakTorque: return "N m";
    case MetricKey::kChatteringTv: return "N m";
    case MetricKey::kControlEnergy: return "N^2 m^2 s";
    case MetricKey::kMaxError: return "rad";
    case MetricKey::kRmsError: return "rad";
  }
  return "";
}

bool NeedsFinalValue(MetricKey key) { return key == MetricKey::kSettlingTime || key == MetricKey::kOvershoot; }

double MetricValue(const Metrics& m, MetricKey key) {
  if (!m.has_final_value && NeedsFinalValue(key)) return std::numeric_limits<double>::infinity();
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
    case MetricKey::kMaxError: return m.max_error;
    case MetricKey::kRmsError: return m.rms_error;
  }
  return 0;
}

}  // namespace armtune
