#include "cost/metric_key.h"

#include <array>
#include <limits>

namespace armtune {

namespace {
// Name and unit of each metric, once.
struct MetricInfo {
  MetricKey key;
  std::string_view name, unit;
};
constexpr MetricInfo kInfo[] = {
    {MetricKey::kIse, "ise", "rad^2 s"},
    {MetricKey::kIae, "iae", "rad s"},
    {MetricKey::kItae, "itae", "rad s^2"},
    {MetricKey::kSettlingTime, "settling_time", "s"},
    {MetricKey::kOvershoot, "overshoot_pct", "%"},
    {MetricKey::kPeakTorque, "peak_torque", "N m"},
    {MetricKey::kChatteringTv, "chattering_tv", "N m"},
    {MetricKey::kControlEnergy, "control_energy", "N^2 m^2 s"},
    {MetricKey::kMaxError, "max_error", "rad"},
    {MetricKey::kRmsError, "rms_error", "rad"},
};
constexpr auto kNames = [] {
  std::array<EnumName<MetricKey>, std::size(kInfo)> a{};
  for (size_t i = 0; i < a.size(); ++i) a[i] = {kInfo[i].key, kInfo[i].name};
  return a;
}();
}  // namespace

std::span<const EnumName<MetricKey>> EnumNames(MetricKey) { return kNames; }

std::string_view ToString(MetricKey key) { return EnumToString(key); }
bool ParseMetricKey(std::string_view text, MetricKey* out) { return EnumFromString(text, out); }

std::vector<MetricKey> AllMetricKeys() {
  std::vector<MetricKey> v;
  for (const auto& e : EnumNames(MetricKey{})) v.push_back(e.value);
  return v;
}

std::string_view UnitOf(MetricKey key) {
  for (const MetricInfo& m : kInfo)
    if (m.key == key) return m.unit;
  return "";
}

bool NeedsFinalValue(MetricKey key) { return key == MetricKey::kSettlingTime || key == MetricKey::kOvershoot; }

double MetricValue(const Metrics& m, MetricKey key) {
  if (!m.has_final_value && NeedsFinalValue(key)) return std::numeric_limits<double>::infinity();
  double v = 0;
  VisitMetricMembers([&](MetricKey k, auto scalar, auto...) {
    if (k == key) v = MetricNumber(m.*scalar);
  });
  return v;
}

}  // namespace armtune
