// Performance metrics of one closed-loop run (SPEC section 4).
//
// All metrics are taken on the uniform grid t_k = k h, k = 0..n-1 (h =
// metric_step, 1 ms by default); every integral is the trapezoid sum
//   int f dt ~= h (sum_k f_k - (f_0 + f_{n-1}) / 2).
// Joint errors e_i = qf_i - q_i [rad], torques tau_i [N m].
//
//   ise             sum_i int e_i^2 dt                      [rad^2 s]  (+ per joint)
//   iae             sum_i int |e_i| dt                      [rad s]
//   itae            sum_i int t |e_i| dt                    [rad s^2]
//   settling_time   per joint: smallest grid t_s with |e_i(t)| <= 0.02 |qf_i - q0_i|
//                   for every grid t >= t_s; unset if the last sample is outside
//                   the band; overall = max over joints, unset if any joint is.  [s]
//                   (A joint with qf_i = q0_i has a zero band: it counts as
//                   settled only from the time its error is exactly zero.)
//   overshoot_pct   per joint: 100 max(0, max_t (q_i - qf_i) sign(qf_i - q0_i)) / |qf_i - q0_i|
//                   (0 for a joint with qf_i = q0_i); overall = max over joints. [%]
//   peak_torque     max over grid and joints of |tau_i|      [N m]  (+ per joint)
//   chattering_tv   sum_i sum_k |tau_i(t_{k+1}) - tau_i(t_k)|, total variation [N m]
//   control_energy  int tau^T tau dt                          [N^2 m^2 s]
//   max_error       max over grid and joints of |e_i|         [rad]
//   rms_error       sqrt(ise / T), T the horizon               [rad]
//
// With a reference trajectory (SPEC section 9) e_i = q_d,i(t) - q_i(t), and
// settling time and overshoot still measure the joint against its final
// value (|qf_i - q_i(t)| within the band); a reference without one (sine)
// leaves both unset (null in JSON).
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "common/vec.h"
#include "common/point_batch.h"
#include "control/reference.h"

namespace armtune {

struct Metrics {
  int joints = 2;  // N: the per-joint entries in use
  double ise = 0;
  JVec ise_per_joint = JVec::Zero(2);
  double iae = 0;
  double itae = 0;
  std::optional<double> settling_time;
  std::array<std::optional<double>, kMaxJoints> settling_time_per_joint;  // the first `joints`
  double overshoot_pct = 0;
  JVec overshoot_pct_per_joint = JVec::Zero(2);
  double peak_torque = 0;
  JVec peak_torque_per_joint = JVec::Zero(2);
  double chattering_tv = 0;
  double control_energy = 0;
  double max_error = 0;
  double rms_error = 0;
  bool has_final_value = true;  // false: settling time and overshoot are undefined (sine reference)

  // Between the ranks of an MPI job (common/wire.h): every member.
  template <class Ar>
  friend void Wire(Ar& ar, Metrics& m) {
    ar(m.joints, m.ise, m.ise_per_joint, m.iae, m.itae, m.settling_time, m.settling_time_per_joint, m.overshoot_pct,
       m.overshoot_pct_per_joint, m.peak_torque, m.peak_torque_per_joint, m.chattering_tv, m.control_energy,
       m.max_error, m.rms_error, m.has_final_value);
  }
};

// The fixed facts a metric pass needs: the move and the grid.
struct MetricGrid {
  JVec q0 = JVec::Zero(2);  // initial joint angles [rad]
  JVec qf = JVec::Zero(2);  // target joint angles [rad]
  double h = 1e-3;          // grid step [s], > 0
  long n_points = 0;        // grid points k = 0..n_points-1
  double settle_fraction = 0.02;  // settling band as a fraction of |qf - q0|
  double duration = 0;      // horizon T for rms_error [s]; 0 = (n_points - 1) h
  bool tracking = false;    // e is q_d - q, not qf - q: settle on qf - q
  bool has_final = true;    // the reference has a final value qf

  // The grid for a horizon T: n = floor(T/h + 1e-9) + 1 points.
  static MetricGrid For(const JVec& q0, const JVec& qf, double duration, double h);
  // The same for a reference: its final value, and whether it is a step.
  static MetricGrid For(const JVec& q0, const Reference& reference, double duration, double h);
  int joints() const { return static_cast<int>(q0.size()); }
};

// Streams grid points in order (index 0 first) and folds them into Metrics,
// so a simulation never stores its trajectory to be measured. Reads q, e and
// tau of each batch (a point's time is its grid index times h, not b.t). No
// allocation.
class MetricAccumulator {
 public:
  explicit MetricAccumulator(const MetricGrid& grid);
  void Add(const PointBatch& b);
  // Metrics of the points added so far (the grid must be complete for the
  // settling rule to mean what SPEC says).
  Metrics Finish() const;

 private:
  using PerJoint = std::array<double, kMaxJoints>;
  MetricGrid grid_;
  int nj_;
  PerJoint band_{}, dir_{}, span_{};
  long count_ = 0;
  // Plain sums over all points of e^2, |e|, t|e| per joint and tau^T tau;
  // the first and last terms are kept for the trapezoid end correction.
  PerJoint s_e2_{}, s_ae_{}, s_tae_{};
  double s_tau2_ = 0;
  PerJoint first_e2_{}, first_ae_{}, first_tae_{}, last_e2_{}, last_ae_{}, last_tae_{};
  double first_tau2_ = 0, last_tau2_ = 0;
  std::array<long, kMaxJoints> last_outside_;  // last grid index outside the settling band (-1: none)
  PerJoint max_over_{};      // max of (q - qf) sign(qf - q0)
  PerJoint peak_{};
  PerJoint max_ae_{};
  PerJoint tv_{};
  PerJoint prev_tau_{};
};

// One grid sample, for computing metrics of a signal that did not come from
// a simulation (tests, imported data).
struct GridSample {
  JVec q = JVec::Zero(2);
  JVec tau = JVec::Zero(2);
};

// Metrics of samples[k] at t = k grid.h (grid.n_points is taken from samples).
Metrics ComputeMetrics(const std::vector<GridSample>& samples, MetricGrid grid);

}  // namespace armtune
