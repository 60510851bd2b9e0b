// Controller: a joint-space control law plus the computed-torque step of the
// paper (eq. 25), tau = sat(B^(q) f), where B^ is the controller's own
// (nominal) model of the arm and sat clips each joint to +-torque_limit; or,
// with law = "joint" (SPEC section 11), independent joint control
// tau = sat(f + compensation), f in torque units. Anti-windup and an
// integral limit shape the integrals' rate while the drive saturates.
//
// With a reference q_d(t) (SPEC section 9) the law reads e = q_d - q and the
// rate error de = dq_d - dq; the laws below receive v = dq - dq_d = -de, so
// for a step (dq_d = 0) they see dq itself and every number is the paper's.
// Then f += ddq_d (feedforward) and tau = B^ f (+ G^, or + C^ + G^).
//
// The nominal model is an Arm (model/arm.h). The law is written once, as a
// template over the policy that evaluates that model at one state:
// TwoLinkNominal (the built-in arm, Vec2 arithmetic, closed form) or
// ChainNominal (a URDF chain, JVec, through the ChainDynamics workspace the
// simulator lends). The paper's own law keeps its fast path (PaperTorque
// and the batch kernel), which needs cos q2 only.
//
// State is explicit (as in Drake): every law here has one state per joint,
// the integrals x_i of the joint errors, owned by the simulator. In continuous
// mode they are ODE states with dx/dt = e; in sampled mode they step once per
// sample. The controller itself is immutable and thread-safe.
#pragma once

#include <limits>
#include <memory>

#include <Eigen/LU>

#include "common/point_batch.h"
#include "common/vec.h"
#include "control/gains.h"
#include "control/control_options.h"
#include "control/reference.h"
#include "model/arm.h"
#include "model/chain_arm.h"
#include "model/two_link_arm.h"

namespace armtune {

struct TorqueLimits {
  // Symmetric saturation per joint [N m], > 0; empty or infinity = no limit.
  JVec max_abs;
  bool active() const { return max_abs.size() > 0 && max_abs.array().isFinite().any(); }
};

// The nominal model at one state (set by At(q)): Apply gives B^(q) f plus
// the model compensation, none, G^(q), or C^(q, dq) + G^(q).
struct TwoLinkNominal {
  using V = Vec2;
  const TwoLinkArm& arm;
  ArmTrig trig{};
  void At(const Vec2& q) { trig = ArmTrig::Of(q); }
  Vec2 Apply(const Vec2& f, Compensation c, const Vec2& dq) const {
    Vec2 tau = arm.MassMatrixFromCos(trig.c2) * f;
    if (c == Compensation::kNone) return tau;
    tau += arm.GravityTerm(trig);
    if (c == Compensation::kFull) {
      tau += arm.CoriolisTerm(trig, dq);
      if (arm.has_friction()) tau += arm.drives().FrictionTorque(dq);
    }
    return tau;
  }
  // B^(q)^-1 v (back-calculation anti-windup of the paper's law).
  Vec2 SolveMass(const Vec2& v) const { return arm.MassMatrixFromCos(trig.c2).inverse() * v; }
  // b.tau = Apply(f, c, dq) at each of b's points, f[j] the command arrays.
  void ApplyBatch(PointBatch& b, const double* const f[], Compensation c) {
    for (int k = 0; k < b.n; ++k) {
      const Vec2 q(b.q[0][k], b.q[1][k]);
      At(q);
      const Vec2 tau = Apply(Vec2(f[0][k], f[1][k]), c, Vec2(b.dq[0][k], b.dq[1][k]));
      b.tau[0][k] = tau[0];
      b.tau[1][k] = tau[1];
    }
  }
};

struct ChainNominal {
  using V = JVec;
  ChainDynamics& dyn;
  JVec q{};
  void At(const JVec& at) { q = at; }
  // One Newton-Euler pass with ddq = f (and dq, gravity as compensated):
  // B^ is never formed.
  JVec Apply(const JVec& f, Compensation c, const JVec& dq) const {
    JVec tau;
    dyn.ModelTorque(q, dq, f,
                    c == Compensation::kNone       ? ChainDynamics::Terms::kMass
                    : c == Compensation::kGravity ? ChainDynamics::Terms::kMassGravity
                                                  : ChainDynamics::Terms::kMassBias,
                    &tau);
    if (c == Compensation::kFull && dyn.friction()) tau += dyn.arm().drives().FrictionTorque(dq);
    return tau;
  }
  // B^(q)^-1 v (back-calculation anti-windup of the paper's law).
  JVec SolveMass(const JVec& v) const {
    JMat b;
    dyn.MassMatrix(q, &b);
    JVec out;
    rigid::SolveSpd(b, v, &out);
    return out;
  }
  // All of b's points in one vectorized Newton-Euler pass.
  void ApplyBatch(PointBatch& b, const double* const f[], Compensation c) {
    const double* qs[kMaxJoints];
    const double* dqs[kMaxJoints];
    double* taus[kMaxJoints];
    for (int j = 0; j < b.nj; ++j) qs[j] = b.q[j], dqs[j] = b.dq[j], taus[j] = b.tau[j];
    dyn.ModelTorqueBatch(qs, dqs, f,
                         c == Compensation::kNone       ? ChainDynamics::Terms::kMass
                         : c == Compensation::kGravity ? ChainDynamics::Terms::kMassGravity
                                                       : ChainDynamics::Terms::kMassBias,
                         taus, b.n);
    if (c == Compensation::kFull && dyn.friction()) {
      const JointDrives& d = dyn.arm().drives();
      for (int j = 0; j < b.nj; ++j)
        for (int k = 0; k < b.n; ++k) b.tau[j][k] += d.FrictionTorque(j, b.dq[j][k]);
    }
  }
};

class Controller {
 public:
  Controller(const Arm& nominal, const Reference& reference, const ControlOptions& options,
             const TorqueLimits& limits);
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;
  virtual ~Controller() = default;

  virtual ControllerKind kind() const = 0;
  virtual ControllerGains gains() const = 0;

  // Joints N; the law has N states (the error integrals).
  int joints() const { return n_; }

  // Acceleration-level command f [rad/s^2] (before feedforward) from the
  // error e = q_d - q [rad], the rate v = dq - dq_d [rad/s] (dq for a step)
  // and the error integrals x [rad s]. Vec2: the built-in arm; JVec: any N.
  virtual Vec2 Command(const Vec2& e, const Vec2& v, const Vec2& x) const = 0;
  virtual JVec Command(const JVec& e, const JVec& v, const JVec& x) const = 0;
  // The same for b.n points and b.nj joints: reads b.e, v[j] (b.dq or b.v)
  // and b.x; writes b.f.
  virtual void CommandBatch(PointBatch& b, const double* const v[]) const = 0;

  // Step reference, no model compensation and the built-in arm as the
  // nominal model: the paper's law, for which PaperTorque may stand in.
  // (Whether the nominal model is the built-in arm is the simulator's
  // dispatch to know, which picks the built-in plant policy.)
  bool paper_step() const { return plain_step_; }
  // The paper's torque law (step reference, no compensation, law = paper),
  // whatever the integrals do: PaperTorque gives the torque, and with
  // anti-windup PaperTorqueAndRate the integrals' rate too.
  bool paper_torque() const { return paper_torque_; }
  // The paper's law tau = sat(B^(cos q2) f(qf - q, dq, x)) with B^ the
  // built-in nominal arm `nominal` (valid when paper_step()).
  Vec2 PaperTorque(const TwoLinkArm& nominal, const Vec2& q, double cos_q2, const Vec2& dq, const Vec2& x,
                   Vec2* e) const {
    *e = target2_ - q;
    const Vec2 f = Command(*e, dq, x);
    return Saturate(Vec2(nominal.MassMatrixFromCos(cos_q2) * f));
  }
  // PaperTorque and the rate of the integrals; `nominal` set At(q) (for B^-1).
  Vec2 PaperTorqueAndRate(const TwoLinkNominal& nominal, const Vec2& q, double cos_q2, const Vec2& dq, const Vec2& x,
                          Vec2* e, Vec2* dx) const;
  // Joint torque [N m] at time t for the state (q, dq, x), `nominal` set At(q);
  // also returns e = q_d - q in *e.
  // With dx, also the rate dx/dt of the error integrals: e, unless
  // shapes_integral() (anti-windup, integral_limit; SPEC section 11).
  template <class Nominal>
  typename Nominal::V Torque(const Nominal& nominal, double t, const typename Nominal::V& q,
                             const typename Nominal::V& dq, const typename Nominal::V& x,
                             typename Nominal::V* e, typename Nominal::V* dx = nullptr) const;
  // Whether the integrals' rate differs from e (anti-windup or an
  // integral_limit is set): the simulator then asks Torque for dx.
  bool shapes_integral() const { return shapes_integral_; }
  // Sampled mode: x_{k+1} = x_k + Ts dx_k, then an integral_limit's bound.
  template <class V>
  void StepIntegral(V* x, const V& dx, double ts) const;
  // The built-in arm's torque, its nominal model evaluated here (tests, references).
  Vec2 Torque(double t, const Vec2& q, const Vec2& dq, const Vec2& x, Vec2* e) const;
  // The same for b.n points at times b.t: reads b.q, b.dq, b.x; writes b.e,
  // b.f, b.tau, and for a tracking reference b.qd, b.dqd, b.ddqd and b.v too
  // (a step's constant q_d is the batch owner's to fill, once). `nominal` is
  // moved At each point's q.
  template <class Nominal>
  void TorqueBatch(PointBatch& b, Nominal& nominal) const;

  // The final value of the reference (qf for a step).
  const JVec& target() const { return ref_.final_value(); }
  const Reference& reference() const { return ref_; }
  const ControlOptions& options() const { return opt_; }
  const TorqueLimits& limits() const { return limits_; }
  // The controller's own model of the arm.
  const Arm& nominal() const { return nominal_; }

 private:
  template <class Nominal>
  typename Nominal::V Finish(typename Nominal::V f, const typename Nominal::V& ddqd, const Nominal& nominal,
                             const typename Nominal::V& dq) const;
  template <class Nominal>
  typename Nominal::V IntegralRate(const Nominal& nominal, const typename Nominal::V& e, const typename Nominal::V& x,
                                   const typename Nominal::V& cmd, const typename Nominal::V& tau) const;
  // Ki of joint i (the integral's gain; the derived law's).
  virtual double IntegralGain(int i) const = 0;
  void SaturateBatch(PointBatch& b) const;
  void CheckSetup() const;
  // sat(tau): each joint clipped to +-torque_limit (no-op without limits).
  template <class V>
  V Saturate(const V& tau) const {
    if (!limits_.active()) return tau;
    if constexpr (V::SizeAtCompileTime == 2) return V(tau.cwiseMax(-limit2_).cwiseMin(limit2_));
    else return V(tau.cwiseMax(-limits_.max_abs).cwiseMin(limits_.max_abs));
  }

  Arm nominal_;
  int n_;
  Reference ref_;
  ControlOptions opt_;
  TorqueLimits limits_;
  Vec2 target2_, limit2_;  // a two-joint arm's target and limits, fixed-size
  bool paper_torque_;  // step reference, no model compensation, the paper's law
  bool plain_step_;    // the same, and x' = e
  bool joint_law_;   // tau = f + compensation (SPEC section 11)
  bool shapes_integral_;
};

}  // namespace armtune
