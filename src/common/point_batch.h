// PointBatch: a structure-of-arrays block of up to kBatch time points.
//
// The metric pass evaluates the dense output, the control law and the torque
// on the 1 ms grid in blocks like this, so that the inner loops run over
// contiguous arrays (vectorized log/exp for |s|^sigma, Horner for the
// interpolant) and nothing is allocated per point.
#pragma once

#include "common/vec.h"

namespace armtune {

inline constexpr int kBatch = 64;

struct PointBatch {
  int n = 0;                         // points in use, 0..kBatch
  int nj = 2;                        // joints in use, 1..kMaxJoints
  alignas(64) double t[kBatch];      // time [s]
  alignas(64) double x[kMaxJoints][kBatch];   // integral of the error [rad s]
  alignas(64) double q[kMaxJoints][kBatch];   // joint angle [rad]
  alignas(64) double dq[kMaxJoints][kBatch];  // joint rate [rad/s]
  alignas(64) double qd[kMaxJoints][kBatch];  // reference q_d [rad]
  // For a step reference q_d, dq_d, ddq_d are constant (qf, 0, 0) and are
  // written once by the batch's owner, not per point on the paper's hot path.
  alignas(64) double dqd[kMaxJoints][kBatch]; // reference rate dq_d [rad/s]
  alignas(64) double ddqd[kMaxJoints][kBatch];// reference acceleration ddq_d [rad/s^2]
  alignas(64) double e[kMaxJoints][kBatch];   // error q_d - q [rad]
  alignas(64) double v[kMaxJoints][kBatch];   // rate dq - dq_d the law sees (tracking only) [rad/s]
  alignas(64) double f[kMaxJoints][kBatch];   // acceleration-level command [rad/s^2]
  alignas(64) double tau[kMaxJoints][kBatch]; // joint torque [N m]
};

}  // namespace armtune
