// What to tune and how: the [tuning] section of a problem file.
//
// The cost is a weighted sum of metrics, each normalized by the reference
// (paper) gains' value of the same metric, so weights are dimensionless:
//   cost(x) = sum_m w_m metric_m(x) / metric_m(reference)
// Constraints are upper limits g_j(x) = metric_j(x) / limit_j - 1 <= 0, with
// limit_j absolute or a ratio to the reference gains' value. A run that
// diverges, exceeds its RHS budget or does not settle is infeasible.
//
// [tuning] keys (README.md "Tuning" has the table):
//   cost         = { ise = 1.0, ... }              default { ise = 1.0 }
//   constraints  = { peak_torque = "1.0x", ... }   "<r>x" = r times the reference value,
//                                                  a number = absolute limit;
//                  default peak_torque, chattering_tv, overshoot_pct <= 1.0x
//   optimizer    = "default"                       see TuneOptions (src/tune/optimizer.h)
//   max_evals    = 0                               0 = the optimizer's default budget
//   seed         = 1
//   threads      = 0                               0 = all cores
//   restarts     = 0                               0 = the optimizer's default
//   log_scale    = true                            search log10 of Kp, Kd, Ki, K_sal
//   per_joint_smc = false                          separate K_sal and sigma per joint
//   bound_factor = 10                              default bounds [ref/f, ref*f]
//   max_rhs_evals = 200000                         per-candidate RHS budget (stiff gains stop early)
//   [tuning.bounds] Kp1 = [lo, hi], ...            explicit bounds per decision variable
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cost/metrics.h"

namespace armtune {

enum class MetricKey { kIse, kIae, kItae, kSettlingTime, kOvershoot, kPeakTorque, kChatteringTv, kControlEnergy };

// The SPEC section 4 key ("ise", "settling_time", "overshoot_pct", ...).
std::string_view ToString(MetricKey key);
bool ParseMetricKey(std::string_view text, MetricKey* out);
std::vector<MetricKey> AllMetricKeys();
// The scalar value of a metric (settling time: +inf when not settled).
double MetricValue(const Metrics& m, MetricKey key);

struct CostTerm {
  MetricKey metric;
  double weight;  // >= 0
};

struct MetricLimit {
  MetricKey metric;
  double value;   // > 0: the limit, or the ratio when relative
  bool relative;  // true: value x the reference gains' metric
};

struct TuningSpec {
  std::vector<CostTerm> cost{{MetricKey::kIse, 1.0}};
  // In MetricKey order (the loader sorts a file's entries the same way).
  std::vector<MetricLimit> constraints{{MetricKey::kOvershoot, 1.0, true},
                                       {MetricKey::kPeakTorque, 1.0, true},
                                       {MetricKey::kChatteringTv, 1.0, true}};
  std::string optimizer = "default";
  long max_evals = 0;
  std::uint64_t seed = 1;
  int threads = 0;
  int restarts = 0;
  bool log_scale = true;
  bool per_joint_smc = false;
  double bound_factor = 10.0;
  long max_rhs_evals = 200'000;
  std::map<std::string, std::pair<double, double>> bounds;  // by decision-variable name
};

}  // namespace armtune
