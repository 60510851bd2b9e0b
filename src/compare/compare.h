// compare: gain sets side by side under the conditions a real arm meets.
//
// Scenarios (names for --scenarios and [compare] scenarios):
//   nominal        the problem as written
//   sampled        sampled-data control with zero-order hold, one scenario
//                  per rate in sample_rates_hz (default 1000 and 200 Hz)
//   paper-printed  the plant uses eq. 16 as printed
//   torque-limit   symmetric actuator saturation: torque_limit [N m] per joint,
//                  default torque_limit_ratio (0.8) x the smallest peak torque
//                  of the paper's gains, per joint (so every gain set saturates)
//   mismatch       Monte Carlo over the plant as [uncertainty] describes it
//                  (model/arm.h, Arm::Perturbed: masses and lengths each x U(1 - tol,
//                  1 + tol), a payload U(0, payload_max) at the end of the last
//                  link; a URDF arm: body masses and inertias, the payload at the tip); the
//                  controller keeps the nominal model B^. Every gain set meets
//                  the same draws: plants 0..draws-1 of the validation stream.
//   noise          sampled at noise_rate_hz (1000) with Gaussian noise on the
//                  measured q and dq (noise_q 1e-3 rad, noise_dq 1e-2 rad/s)
// Monte Carlo results are summarized per metric as median, 95th percentile
// (linear interpolation between order statistics) and worst (maximum: every
// metric is lower-is-better), over the draws that completed, plus the share
// of draws that settled. Tasks run on threads; results are stored by index,
// so the thread count does not change them.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compare/compare_spec.h"
#include "control/gains.h"
#include "cost/metrics.h"
#include "sim/run_case.h"
#include "model/uncertainty.h"
#include "sim/trajectory_recorder.h"

namespace armtune {

struct GainSet {
  std::string label;   // "pid (paper)", "pid-smc (tuned: results/set2/tune-pid-smc/report.json)"
  std::string source;  // "paper" or the report's path
  ControllerKind kind;
  ControllerGains gains;
};

struct RunOutcome {
  bool ok = false;
  std::string reason;  // why not ok
  Metrics metrics;
  template <class Ar>
  friend void Wire(Ar& ar, RunOutcome& o) {
    ar(o.ok, o.reason, o.metrics);
  }
};

struct MetricSummary {
  double median = 0, p95 = 0, worst = 0;  // +inf where a settling time is missing
};

struct McSummary {
  int draws = 0, completed = 0, settled = 0;
  bool has_final = true;  // false: a sine reference, nothing to settle to (settled share n/a)
  std::vector<MetricSummary> metric;  // in AllMetricKeys() order
};

struct ScenarioResult {
  std::string name;
  std::string description;
  bool monte_carlo = false;
  nlohmann::json settings;
  std::vector<RunOutcome> runs;                  // deterministic: one per gain set
  std::vector<std::vector<RunOutcome>> samples;  // Monte Carlo: [gain set][draw]
  std::vector<McSummary> summary;                // Monte Carlo: one per gain set
};

struct CompareResult {
  std::vector<GainSet> rows;
  std::vector<ScenarioResult> scenarios;
  std::vector<TrajectoryRecorder> nominal_trajectories;  // one per row (if recorded)
  bool interrupted = false;  // `stop` was set: the results are incomplete
};

// Runs every scenario of `scenarios` on every row,
// each scenario a variation of `base` with the settings of `spec`. The rows
// whose source is "paper" set the default torque limit. Throws InputError
// for an unknown scenario name. When *stop becomes true, the tasks not yet
// started are skipped and the result is marked interrupted.
CompareResult RunCompare(const RunCase& base, const CompareSpec& spec, const UncertaintySpec& uncertainty,
                         const std::vector<GainSet>& rows,
                         const std::vector<CompareScenario>& scenarios, int threads, bool record_nominal,
                         const std::atomic<bool>* stop = nullptr);

// Linear-interpolation percentile of v (0 <= p <= 100); v is sorted in place.
double Percentile(std::vector<double>& v, double p);

// Median, 95th percentile and worst of every metric over the runs that
// completed, and how many completed and settled.
McSummary SummarizeDraws(const std::vector<RunOutcome>& draws);

}  // namespace armtune
