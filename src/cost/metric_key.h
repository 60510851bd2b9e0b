// Names of the SPEC section 4 metrics, for configuration (cost terms,
// limits, Pareto objectives) and reports.
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include "common/name_value.h"
#include "cost/metrics.h"

namespace armtune {

enum class MetricKey {
  kIse, kIae, kItae, kSettlingTime, kOvershoot, kPeakTorque, kChatteringTv, kControlEnergy,
  kMaxError, kRmsError  // SPEC section 9
};

// The SPEC section 4 key ("ise", "settling_time", "overshoot_pct", ...).
std::string_view ToString(MetricKey key);
bool ParseMetricKey(std::string_view text, MetricKey* out);
std::span<const EnumName<MetricKey>> EnumNames(MetricKey);
std::vector<MetricKey> AllMetricKeys();
// The SI unit of a metric's value, for table headers ("rad^2 s", "N m", "%").
std::string_view UnitOf(MetricKey key);
// Whether a metric means something for a reference without a final value
// (sine): settling time and overshoot do not.
bool NeedsFinalValue(MetricKey key);
// The scalar value of a metric (settling time: +inf when not settled;
// settling time and overshoot: +inf when the reference has no final value).
double MetricValue(const Metrics& m, MetricKey key);

}  // namespace armtune
