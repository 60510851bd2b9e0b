// PointBatch: a structure-of-arrays block of up to kBatch time points.
//
// The metric pass evaluates the dense output, the control law and the torque
// on the 1 ms grid in blocks like this, so that the inner loops run over
// contiguous arrays (vectorized log/exp for |s|^sigma, Horner for the
// interpolant) and nothing is allocated per point.
#pragma once

namespace armtune {

inline constexpr int kBatch = 64;

struct PointBatch {
  int n = 0;                         // points in use, 0..kBatch
  alignas(64) double t[kBatch];      // time [s]
  alignas(64) double x[2][kBatch];   // integral of the error [rad s]
  alignas(64) double q[2][kBatch];   // joint angle [rad]
  alignas(64) double dq[2][kBatch];  // joint rate [rad/s]
  alignas(64) double qd[2][kBatch];  // reference q_d [rad]
  // For a step reference q_d, dq_d, ddq_d are constant (qf, 0, 0) and are
  // written once by the batch's owner, not per point on the paper's hot path.
  alignas(64) double dqd[2][kBatch]; // reference rate dq_d [rad/s]
  alignas(64) double ddqd[2][kBatch];// reference acceleration ddq_d [rad/s^2]
  alignas(64) double e[2][kBatch];   // error q_d - q [rad]
  alignas(64) double v[2][kBatch];   // rate dq - dq_d the law sees (tracking only) [rad/s]
  alignas(64) double f[2][kBatch];   // acceleration-level command [rad/s^2]
  alignas(64) double tau[2][kBatch]; // joint torque [N m]
};

}  // namespace armtune
