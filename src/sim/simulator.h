// Simulate: one closed-loop run of the arm from rest at q0 towards the
// controller's target, folded into Metrics on the metric grid as it goes.
//
// Modes (SPEC section 3):
//   kContinuous  the control law is evaluated inside the ODE right-hand side;
//                state y = [x q dq] (x = error integrals; 3N states);
//                adaptive Dormand-Prince 5(4) as in ode45 (sim/dopri5.h);
//                grid values come from the integrator's dense output.
//   kSampled     the controller runs at t_k = k Ts with zero-order hold:
//                tau_k = sat(B^(q_k) f_k) is held on [t_k, t_k+1) and
//                x_{k+1} = x_k + Ts e_k; the plant [q dq] is integrated with
//                the same integrator between samples, restarted at each one.
//
// Divergence (non-finite state, step-size underflow, |q| > 1e3 rad or
// |dq| > 1e5 rad/s) and an exhausted RHS budget are outcomes in SimStatus,
// never exceptions: tuning meets them all the time.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/name_value.h"
#include "common/vec.h"
#include "control/controller.h"
#include "common/point_batch.h"
#include "cost/metrics.h"
#include "model/arm.h"

namespace armtune {

enum class SimMode { kContinuous, kSampled };
std::string_view ToString(SimMode mode);
bool ParseSimMode(std::string_view text, SimMode* out);
std::span<const EnumName<SimMode>> EnumNames(SimMode);

struct SimConfig {
  SimMode mode = SimMode::kContinuous;
  double duration_s = 10.0;      // horizon T [s], > 0
  double rtol = 1e-8;            // integrator relative tolerance, in (0, 1)
  double atol = 1e-10;           // integrator absolute tolerance, > 0
  double sample_time_s = 1e-3;   // controller period Ts (sampled mode) [s], in (0, T]
  double metric_step_s = 1e-3;   // metric grid step h [s], in (0, T]
  double max_step_s = 0.0;       // integrator MaxStep [s]; 0 = 0.1 T (ode45's default)
  long max_rhs_evals = 1'000'000;  // RHS budget; past it the run stops as kBudgetExceeded
  // Measurement noise (sampled mode only: the sensors are read at each sample):
  // the controller sees q + n_q and dq + n_dq, zero-mean Gaussian with these
  // standard deviations, drawn from a counter-based generator keyed by
  // (noise_seed, sample index), so a run is reproducible and allocation-free.
  double noise_q_std = 0.0;    // [rad], >= 0
  double noise_dq_std = 0.0;   // [rad/s], >= 0
  std::uint64_t noise_seed = 0;

  // [simulation] keys. The horizon is [task] duration, and the noise fields
  // are set by `compare`'s noise scenario, so neither is a [simulation] key.
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("mode", &mode));
    a->Visit(Field("rtol", &rtol));
    a->Visit(Field("atol", &atol));
    a->Visit(Field("sample_time", &sample_time_s));
    a->Visit(Field("metric_step", &metric_step_s));
    a->Visit(Field("max_step", &max_step_s));
    a->Visit(Field("max_rhs_evals", &max_rhs_evals));
  }
  bool operator==(const SimConfig&) const = default;

  // Empty if valid, else a sentence that begins with the field's key and
  // names its value and the rule.
  std::string Validate() const;
};

enum class SimStatusCode { kCompleted, kDiverged, kBudgetExceeded };

struct SimStatus {
  SimStatusCode code = SimStatusCode::kCompleted;
  double t = 0.0;      // time reached [s]
  std::string reason;  // empty when completed
  bool ok() const { return code == SimStatusCode::kCompleted; }
  template <class Ar>
  friend void Wire(Ar& ar, SimStatus& s) {
    ar(s.code, s.t, s.reason);
  }
};

struct SimResult {
  SimStatus status;
  Metrics metrics;     // meaningful only when status.ok()
  long rhs_evals = 0;  // plant right-hand-side evaluations
  long steps = 0;      // accepted integrator steps
  long rejected = 0;   // rejected integrator steps
  template <class Ar>
  friend void Wire(Ar& ar, SimResult& r) {
    ar(r.status, r.metrics, r.rhs_evals, r.steps, r.rejected);
  }
};

// Receives every grid point, in order, in batches (t, x, q, dq, e, tau set).
class GridObserver {
 public:
  virtual ~GridObserver() = default;
  virtual void OnBatch(const PointBatch& batch) = 0;
};

// Runs `plant` from rest (dq = 0, x = 0) at q0 under `controller`, whose
// nominal model must be an arm of the same kind and N. Throws InputError if
// config is invalid. No heap allocation happens after setup unless the run fails.
SimResult Simulate(const Arm& plant, const Controller& controller, const JVec& q0, const SimConfig& config,
                   GridObserver* observer = nullptr);

// The same controller on several plants from the same q0 with the same
// settings: result k equals Simulate(*plants[k], ...), bit for bit. Built-in
// arms without friction under the paper's step law, in continuous mode, run
// four at a time in SIMD lanes (one arm per lane, each with its own steps);
// any other run goes through Simulate.
std::vector<SimResult> SimulateEach(std::span<const Arm* const> plants, const Controller& controller, const JVec& q0,
                                    const SimConfig& config);

}  // namespace armtune
