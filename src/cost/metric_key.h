// Names of the SPEC section 4 metrics, for configuration (cost terms,
// limits, Pareto objectives) and reports.
#pragma once

#include <limits>
#include <optional>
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

// The one list of where each metric lives in Metrics, the Serialize idea for
// results: f(key, &Metrics::scalar) or f(key, &Metrics::scalar,
// &Metrics::per_joint), in report order. Aggregation, JSON, tables and
// MetricValue are written once over it; a new metric is a line here (plus
// its name and unit in metric_key.cc and its computation in metrics.cc).
// The scalar is a double, or std::optional<double> (settling time); the
// per-joint member a JVec, or an array of std::optional<double>.
template <class F>
void VisitMetricMembers(F&& f) {
  f(MetricKey::kIse, &Metrics::ise, &Metrics::ise_per_joint);
  f(MetricKey::kIae, &Metrics::iae);
  f(MetricKey::kItae, &Metrics::itae);
  f(MetricKey::kSettlingTime, &Metrics::settling_time, &Metrics::settling_time_per_joint);
  f(MetricKey::kOvershoot, &Metrics::overshoot_pct, &Metrics::overshoot_pct_per_joint);
  f(MetricKey::kPeakTorque, &Metrics::peak_torque, &Metrics::peak_torque_per_joint);
  f(MetricKey::kChatteringTv, &Metrics::chattering_tv);
  f(MetricKey::kControlEnergy, &Metrics::control_energy);
  f(MetricKey::kMaxError, &Metrics::max_error);
  f(MetricKey::kRmsError, &Metrics::rms_error);
}

// Joint i of a per-joint member.
inline double JointValue(const JVec& v, int i) { return v[i]; }
inline const std::optional<double>& JointValue(const std::array<std::optional<double>, kMaxJoints>& a, int i) {
  return a[static_cast<size_t>(i)];
}

// A metric value as a double: +inf for an unset optional (not settled).
inline double MetricNumber(double v) { return v; }
inline double MetricNumber(const std::optional<double>& v) {
  return v ? *v : std::numeric_limits<double>::infinity();
}

}  // namespace armtune
