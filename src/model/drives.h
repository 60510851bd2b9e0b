// JointDrives: what a joint's drive adds to the rigid-body equations (SPEC
// section 11):
//
//   (B(q) + diag(J)) ddq + C(q, dq) + G(q) + b ⊙ dq + fc ⊙ tanh(dq / v_f) = tau
//
// J the armature (the rotor's inertia reflected through the gearbox, motor
// inertia x gear ratio^2), b viscous damping, fc Coulomb friction smoothed
// by tanh with the velocity scale v_f. Each arm model holds one: the
// built-in arm from [robot], a URDF arm from its joints' <dynamics damping
// friction> and then [robot]. The mass matrix of the model includes J (so
// the controller's B^ does too); the friction torque is the plant's (and,
// with compensation = "full", the controller's) to subtract.
//
// All zero by default; an arm without drives evaluates nothing of them.
#pragma once

#include <cmath>
#include <string>

#include "common/fast_math.h"
#include "common/vec.h"

namespace armtune {

// b dq + fc tanh(dq / v_f) for T = double or Lane4 (one drive per lane).
template <class T>
ARMTUNE_LANE_INLINE T DriveFriction(T b, T fc, T v_f, T dq) {
  return b * dq + fc * FastTanh(dq / v_f);
}

struct JointDrives {
  JVec armature;  // J [kg m^2] per joint, >= 0; empty = none
  JVec damping;   // b [N m s/rad], >= 0; empty = none
  JVec friction;  // fc [N m], >= 0; empty = none
  double friction_velocity = 0.01;  // v_f [rad/s], > 0

  bool has_armature() const { return armature.size() > 0 && (armature.array() != 0.0).any(); }
  bool has_friction() const {
    return (damping.size() > 0 && (damping.array() != 0.0).any()) || (friction.size() > 0 && (friction.array() != 0.0).any());
  }
  double armature_at(int i) const { return armature.size() > i ? armature[i] : 0.0; }
  double damping_at(int i) const { return damping.size() > i ? damping[i] : 0.0; }
  double friction_at(int i) const { return friction.size() > i ? friction[i] : 0.0; }
  // The friction torque of joint i at rate dq: b dq + fc tanh(dq / v_f).
  double FrictionTorque(int i, double dq) const {
    return DriveFriction(damping_at(i), friction_at(i), friction_velocity, dq);
  }
  // The same values (an empty array equals zeros).
  bool SameArmature(const JointDrives& o) const {
    for (int i = 0; i < kMaxJoints; ++i)
      if (armature_at(i) != o.armature_at(i)) return false;
    return true;
  }
  bool Same(const JointDrives& o) const {
    for (int i = 0; i < kMaxJoints; ++i)
      if (damping_at(i) != o.damping_at(i) || friction_at(i) != o.friction_at(i)) return false;
    return SameArmature(o) && friction_velocity == o.friction_velocity;
  }
  template <class V>
  V FrictionTorque(const V& dq) const {
    V out(dq.size());
    for (int i = 0; i < static_cast<int>(dq.size()); ++i) out[i] = FrictionTorque(i, dq[i]);
    return out;
  }
};

}  // namespace armtune
