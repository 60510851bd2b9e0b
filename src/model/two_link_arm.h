// TwoLinkArm: the equations of motion of the planar RR arm, and nothing else.
//
//   B(q) ddq + C(q, dq) + G(q) = tau                      (SPEC section 1)
//
// All functions are pure and allocation-free; the object is immutable once
// built from validated ArmParams. Angles in rad, rates in rad/s, torques in N*m.
#pragma once

#include <type_traits>

#include "common/fast_math.h"
#include "common/lanes.h"
#include "common/vec.h"
#include "model/arm_params.h"

namespace armtune {

// The constant groups of the equations, precomputed once per arm; K is
// double for one arm, Lane4 for four (one per lane).
template <class K>
struct TwoLinkConstants {
  K b11_const;  // (m1+m2) l1^2 + m2 l2^2 + J1
  K b22;        // m2 l2^2
  K b22_diag;   // m2 l2^2 + J2
  K m2l1l2;     // m2 l1 l2
  K g1;         // (m1+m2) g l1
  K g2;         // m2 g l2
};

// The closed-form terms, written once for T = double and T = Lane4 (K is
// double or T): the scalar members of TwoLinkArm call them, and the lane
// simulator calls them on four arms at once with the same operations.
namespace two_link {
// sin and cos of q1 and q2, and sin(q1 + q2) by the addition theorem.
template <class T>
ARMTUNE_LANE_INLINE void Trig(T q1, T q2, T* s1, T* c1, T* s2, T* c2, T* s12) {
  fast_math_detail::SinCos(q1, s1, c1);
  fast_math_detail::SinCos(q2, s2, c2);
  *s12 = *s1 * *c2 + *c1 * *s2;
}
// B(q) from cos q2: b00, b01 = b10, b11.
template <class K, class T>
ARMTUNE_LANE_INLINE void Mass(const TwoLinkConstants<K>& k, T c2, T* b00, T* b01, T* b11) {
  *b00 = k.b11_const + 2.0 * k.m2l1l2 * c2;
  *b01 = k.b22 + k.m2l1l2 * c2;
  if constexpr (std::is_same_v<K, T>) *b11 = k.b22_diag;
  else *b11 = LaneOps<T>::Splat(k.b22_diag);
}
// r = tau - C(q, dq) - G(q).
template <class K, class T>
ARMTUNE_LANE_INLINE void RigidResidual(const TwoLinkConstants<K>& k, bool lagrange, T s1, T s2, T s12, T dq0, T dq1,
                                       T tau0, T tau1, T* r0, T* r1) {
  const T h = k.m2l1l2 * s2;
  const T cor0 = -h * (2.0 * dq0 * dq1 + dq1 * dq1);
  const T cor1 = lagrange ? h * dq0 * dq0 : -h * dq0 * dq1;
  *r0 = (tau0 - cor0) - (-k.g1 * s1 - k.g2 * s12);
  *r1 = (tau1 - cor1) - (-k.g2 * s12);
}
// ddq = B(q)^-1 r by the closed-form 2x2 solve.
template <class K, class T>
ARMTUNE_LANE_INLINE void Solve(const TwoLinkConstants<K>& k, T c2, T r0, T r1, T* ddq0, T* ddq1) {
  T b00, b01, b11;
  Mass(k, c2, &b00, &b01, &b11);
  const T det = b00 * b11 - b01 * b01;
  *ddq0 = (b11 * r0 - b01 * r1) / det;
  *ddq1 = (b00 * r1 - b01 * r0) / det;
}
}  // namespace two_link

// The sines and cosines the equations need, computed once per state (two
// sincos evaluations; sin(q1+q2) by the addition theorem).
struct ArmTrig {
  double s1, c1, s2, c2, s12;
  static ArmTrig Of(const Vec2& q);
};

class TwoLinkArm {
 public:
  // Throws InputError if params.Validate() reports a problem.
  explicit TwoLinkArm(const ArmParams& params);

  const ArmParams& params() const { return p_; }
  // Armature, damping, friction (SPEC section 11); B includes the armature.
  const JointDrives& drives() const { return drives_; }
  bool has_friction() const { return has_friction_; }
  const TwoLinkConstants<double>& constants() const { return k_; }
  bool lagrange() const { return p_.model == DynamicsModel::kLagrange; }

  // Mass (inertia) matrix B(q) [kg m^2], symmetric positive definite:
  //   B11 = (m1+m2) l1^2 + m2 l2^2 + 2 m2 l1 l2 cos q2
  //   B12 = B21 = m2 l2^2 + m2 l1 l2 cos q2,   B22 = m2 l2^2
  // plus the armature J on the diagonal (SPEC section 11).
  Mat2 MassMatrix(const Vec2& q) const { return MassMatrixFromCos(FastCos(q[1])); }
  // The same from cos(q2) alone (B depends on q only through it).
  Mat2 MassMatrixFromCos(double cos_q2) const;

  // Coriolis/centrifugal vector C(q, dq) [N m], per the selected model:
  //   C1 = -m2 l1 l2 sin q2 (2 dq1 dq2 + dq2^2)
  //   C2 = +m2 l1 l2 sin q2 dq1^2       (lagrange)
  //   C2 = -m2 l1 l2 sin q2 dq1 dq2     (paper-printed)
  Vec2 CoriolisTerm(const Vec2& q, const Vec2& dq) const { return CoriolisTerm(ArmTrig::Of(q), dq); }
  Vec2 CoriolisTerm(const ArmTrig& trig, const Vec2& dq) const;

  // Gravity vector G(q) = dPE/dq [N m]:
  //   G1 = -(m1+m2) g l1 sin q1 - m2 g l2 sin(q1+q2),  G2 = -m2 g l2 sin(q1+q2)
  Vec2 GravityTerm(const Vec2& q) const { return GravityTerm(ArmTrig::Of(q)); }
  Vec2 GravityTerm(const ArmTrig& trig) const;

  // Joint accelerations ddq [rad/s^2] solving B ddq = tau - C - G - F(dq),
  // F the drives' friction torque (none unless [robot] sets it) (closed-form
  // 2x2 solve; B is always invertible for positive masses and lengths).
  Vec2 ForwardDynamics(const Vec2& q, const Vec2& dq, const Vec2& tau) const {
    return ForwardDynamics(ArmTrig::Of(q), dq, tau);
  }
  // The same from precomputed trigonometry (the simulator's hot path).
  Vec2 ForwardDynamics(const ArmTrig& trig, const Vec2& dq, const Vec2& tau) const;
  // The same with the friction term fixed at compile time (kFriction must
  // be has_friction()): the simulator's plant policy picks one per run, so
  // an arm without drives runs exactly the rigid equations' instructions.
  template <bool kFriction>
  Vec2 ForwardDynamicsOf(const ArmTrig& trig, const Vec2& dq, const Vec2& tau) const;

  // Inverse dynamics tau = B ddq + C + G + F(dq) [N m].
  Vec2 InverseDynamics(const Vec2& q, const Vec2& dq, const Vec2& ddq) const;

  // Kinetic energy 0.5 dq^T B dq [J] (the rotors' too), potential energy g (m1 y1 + m2 y2) [J].
  double KineticEnergy(const Vec2& q, const Vec2& dq) const;
  double PotentialEnergy(const Vec2& q) const;
  double TotalEnergy(const Vec2& q, const Vec2& dq) const {
    return KineticEnergy(q, dq) + PotentialEnergy(q);
  }

 private:
  ArmParams p_;
  JointDrives drives_;
  bool has_friction_ = false;
  TwoLinkConstants<double> k_;  // constant groups of the equations, precomputed once
};

}  // namespace armtune
