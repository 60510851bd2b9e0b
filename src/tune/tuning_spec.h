// What to tune and how: the [tuning] section of a problem file.
//
// The cost is a weighted sum of metrics, each normalized by the paper's
// gains' value of the same metric, so weights are dimensionless:
//   cost(x) = sum_m w_m metric_m(x) / metric_m(paper gains)
// Constraints are upper limits g_j(x) = metric_j(x) / limit_j - 1 <= 0, with
// limit_j absolute or a ratio to the paper gains' value. A run that diverges,
// exceeds its RHS budget or does not settle is infeasible.
//
// [tuning] keys (docs/problem-files.md has the table):
//   cost         = { ise = 1.0, ... }              default { ise = 1.0 }
//   constraints  = { peak_torque = "1.0x", ... }   "<r>x" = r times the paper gains' value,
//                                                  a number = absolute limit;
//                  default peak_torque, chattering_tv, overshoot_pct <= 1.0x
//   optimizer    = "default"                       see TuneOptions (src/tune/optimizer.h)
//   max_evals    = 0                               0 = the optimizer's default budget
//   seed         = 1
//   threads      = 0                               0 = all cores
//   restarts     = 0                               0 = the optimizer's default
//   log_scale    = true                            search log10 of Kp, Kd, Ki, K_sal
//   per_joint_smc = false                          separate K_sal and sigma per joint
//   bound_factor = 10                              default bounds [paper/f, paper*f]
//   max_rhs_evals_per_candidate = 200000           RHS budget of one candidate run (stiff gains stop
//                                                  early); [simulation] max_rhs_evals is that of the
//                                                  paper gains' and every other run
//   [tuning.bounds] Kp1 = [lo, hi], ...            explicit bounds per decision variable
//   [tuning.robust] ...                            robust tuning (`tune --robust`), RobustSpec below
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "common/name_value.h"
#include "cost/metric_key.h"

namespace armtune {

struct CostTerm {
  MetricKey metric;
  double weight;  // >= 0
  bool operator==(const CostTerm&) const = default;
};

struct MetricLimit {
  MetricKey metric;
  double value;   // > 0: the limit, or the ratio when relative
  bool relative;  // true: value x the paper gains' metric
  bool operator==(const MetricLimit&) const = default;
};

// Files write limits as a table { metric = limit, ... }; the code keeps them
// as a list in MetricKey order.
std::map<MetricKey, Limit> ToLimitTable(const std::vector<MetricLimit>& limits);
std::vector<MetricLimit> FromLimitTable(const std::map<MetricKey, Limit>& table);
// "" or a sentence "<key>.<metric> = v must be ..." for a limit that is not > 0.
std::string ValidateLimits(std::string_view key, const std::vector<MetricLimit>& limits);

// How the training set's values of one quantity become one number.
//   mean   the mean
//   worst  the maximum (every metric is lower-is-better)
//   cvar   conditional value at risk: the mean of the ceil((1 - alpha) n) largest
enum class Aggregate { kMean, kWorst, kCvar };
std::span<const EnumName<Aggregate>> EnumNames(Aggregate);
std::string_view ToString(Aggregate a);
// The aggregate of v (n >= 1); v is reordered. One value gives that value, exactly.
double AggregateOf(std::vector<double>& v, Aggregate a, double alpha);

// [tuning.robust] (SPEC section 8): every candidate meets the same training
// plants (plants 0..draws-1 of the training stream of model/uncertainty.h,
// plus the nominal one), each at every rate of sample_rates_hz too.
struct RobustSpec {
  int draws = 32;                      // training plants besides the nominal one, in [0, 10000]
  Aggregate aggregate = Aggregate::kCvar;
  double alpha = 0.9;                  // cvar level, in [0, 1)
  bool include_nominal = true;         // the nominal plant joins the training set
  int validate_draws = 1000;           // unseen plants the result is validated on, in [1, 1e6]
  std::uint64_t seed = 1;              // seed of both plant streams
  std::vector<double> sample_rates_hz; // also train every plant sampled at these rates [Hz] (default: none)

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("draws", &draws));
    a->Visit(Field("aggregate", &aggregate));
    a->Visit(Field("alpha", &alpha));
    a->Visit(Field("include_nominal", &include_nominal));
    a->Visit(Field("validate_draws", &validate_draws));
    a->Visit(Field("seed", &seed));
    a->Visit(Field("sample_rates_hz", &sample_rates_hz));
  }
  bool operator==(const RobustSpec&) const = default;
  std::string Validate() const;
};

struct TuningSpec {
  std::vector<CostTerm> cost{{MetricKey::kIse, 1.0}};
  // In MetricKey order.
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
  long max_rhs_evals_per_candidate = 200'000;
  std::map<std::string, std::pair<double, double>> bounds;  // by decision-variable name, gain units
  RobustSpec robust;  // used by `tune --robust`

  template <class Archive>
  void Serialize(Archive* a) {
    std::map<MetricKey, double> cost_table;
    for (const CostTerm& t : cost) cost_table[t.metric] = t.weight;
    std::map<MetricKey, Limit> limit_table = ToLimitTable(constraints);
    a->Visit(Field("cost", &cost_table));
    a->Visit(Field("constraints", &limit_table));
    a->Visit(Field("optimizer", &optimizer));
    a->Visit(Field("max_evals", &max_evals));
    a->Visit(Field("seed", &seed));
    a->Visit(Field("threads", &threads));
    a->Visit(Field("restarts", &restarts));
    a->Visit(Field("log_scale", &log_scale));
    a->Visit(Field("per_joint_smc", &per_joint_smc));
    a->Visit(Field("bound_factor", &bound_factor));
    a->Visit(Field("max_rhs_evals_per_candidate", &max_rhs_evals_per_candidate));
    a->Visit(Field("bounds", &bounds));
    a->Visit(Field("robust", &robust));
    if constexpr (Archive::kReading) {
      cost.clear();
      for (const auto& [m, w] : cost_table) cost.push_back({m, w});
      constraints = FromLimitTable(limit_table);
    }
  }
  bool operator==(const TuningSpec&) const = default;
  // "" or a sentence that begins with the offending key.
  std::string Validate() const;
};

// Optimizer names a problem file or --optimizer may give: "default",
// "ceres" or "nlopt:<ALGORITHM>" (whether this build has the library behind
// each is checked when tuning starts). The kind is an enum read through its
// EnumNames table; an NLopt algorithm must be one of NloptAlgorithmNames().
enum class OptimizerKind { kDefault, kCeres, kNlopt };
std::span<const EnumName<OptimizerKind>> EnumNames(OptimizerKind);
struct OptimizerName {
  OptimizerKind kind = OptimizerKind::kDefault;
  std::string nlopt_algorithm;  // kNlopt only
  bool operator==(const OptimizerName&) const = default;
};
// The parsed name, or nullopt for a name that is none of the above.
std::optional<OptimizerName> ParseOptimizer(std::string_view name);
bool IsKnownOptimizer(std::string_view name);
// A name given at the edge (--optimizer, the Python module's optimizer=),
// parsed and checked once: InputError "<where> <name>: expected ..." for
// anything IsKnownOptimizer refuses.
OptimizerName ParseOptimizerName(std::string_view name, std::string_view where);
// "default", "ceres" or "nlopt:<ALGORITHM>": the text ParseOptimizer reads.
std::string ToString(const OptimizerName& name);
std::vector<std::string> NloptAlgorithmNames();
std::string KnownOptimizersText();

}  // namespace armtune
