// The controllers' per-joint formulas, written once for one joint (double),
// a batch kernel's loop (double, vectorized by the compiler) and four plants
// in lanes (Lane4): every caller computes the same operations in the same
// order, so a lane's torque equals the scalar law's bit for bit.
#pragma once

#include "common/fast_math.h"
#include "common/lanes.h"

namespace armtune::laws {

// The PID surface s = kp e - kd v + ki x (v = dq - dq_d). G: a gain's type
// (double, or T).
template <class T, class G>
ARMTUNE_LANE_INLINE T PidSurface(G kp, G kd, G ki, T e, T v, T x) {
  return kp * e - kd * v + ki * x;
}

// The paper's switching law f = s + k_sal |s|^sigma sign(s) (eqs. 33-35).
template <class T, class G>
ARMTUNE_LANE_INLINE T SmcCommand(T s, G k_sal, G sigma) {
  using O = LaneOps<T>;
  return s + k_sal * O::CopySign(fast_math_detail::PowNonNeg(O::Abs(s), sigma), s);
}

}  // namespace armtune::laws
