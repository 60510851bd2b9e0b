// Controller: a joint-space control law plus the computed-torque step of the
// paper (eq. 25), tau = sat(B^(q) f), where B^ is the controller's own
// (nominal) model of the arm and sat clips each joint to +-torque_limit.
//
// With a reference q_d(t) (SPEC section 9) the law reads e = q_d - q and the
// rate error de = dq_d - dq; the laws below receive v = dq - dq_d = -de, so
// for a step (dq_d = 0) they see dq itself and every number is the paper's.
// Then f += ddq_d (feedforward) and tau = B^ f (+ G^, or + C^ + G^).
//
// The nominal model is the built-in two-link arm (TwoLinkArm, the fast path
// with Vec2 arithmetic) or a URDF chain (ChainArm, any N, JVec arithmetic;
// the caller lends the ChainDynamics workspace that evaluates it).
//
// State is explicit (as in Drake): every law here has one state per joint,
// the integrals x_i of the joint errors, owned by the simulator. In continuous
// mode they are ODE states with dx/dt = e; in sampled mode they step once per
// sample. The controller itself is immutable and thread-safe.
#pragma once

#include <limits>
#include <memory>

#include "common/vec.h"
#include "control/gains.h"
#include "control/reference.h"
#include "common/point_batch.h"
#include "model/chain_arm.h"
#include "model/two_link_arm.h"

namespace armtune {

struct TorqueLimits {
  // Symmetric saturation per joint [N m], > 0; empty or infinity = no limit.
  JVec max_abs;
  bool active() const { return max_abs.size() > 0 && max_abs.array().isFinite().any(); }
};

class Controller {
 public:
  // A step to `target` with the default options (the paper's experiments).
  Controller(const TwoLinkArm& nominal, const Vec2& target, const TorqueLimits& limits);
  Controller(const TwoLinkArm& nominal, const Reference& reference, const ControlOptions& options,
             const TorqueLimits& limits);
  // A URDF chain as the nominal model.
  Controller(std::shared_ptr<const ChainArm> nominal, const Reference& reference, const ControlOptions& options,
             const TorqueLimits& limits);
  virtual ~Controller() = default;

  virtual ControllerKind kind() const = 0;
  virtual ControllerGains gains() const = 0;

  // Joints N; the law has N states (the error integrals).
  int joints() const { return n_; }
  // Whether the nominal model is a URDF chain (then only the *N functions apply).
  bool chain() const { return chain_ != nullptr; }

  // Acceleration-level command f [rad/s^2] (before feedforward) from the
  // error e = q_d - q [rad], the rate v = dq - dq_d [rad/s] (dq for a step)
  // and the error integrals x [rad s]. Vec2: the built-in arm; JVec: any N.
  virtual Vec2 Command(const Vec2& e, const Vec2& v, const Vec2& x) const = 0;
  virtual JVec Command(const JVec& e, const JVec& v, const JVec& x) const = 0;
  // The same for b.n points and b.nj joints: reads b.e, v[j] (b.dq or b.v)
  // and b.x; writes b.f.
  virtual void CommandBatch(PointBatch& b, const double* const v[]) const = 0;

  // Step reference and no model compensation: the paper's law, for which
  // PaperTorque may stand in for Torque.
  bool paper_step() const { return plain_step_; }
  // The paper's law tau = sat(B^(cos q2) f(qf - q, dq, x)) (valid when paper_step()).
  Vec2 PaperTorque(const Vec2& q, double cos_q2, const Vec2& dq, const Vec2& x, Vec2* e) const {
    *e = target2_ - q;
    const Vec2 f = Command(*e, dq, x);
    return Saturate(Vec2(nominal_.MassMatrixFromCos(cos_q2) * f));
  }
  // Joint torque [N m] at time t for the state (q, dq, x); also returns e in *e.
  Vec2 Torque(double t, const Vec2& q, const Vec2& dq, const Vec2& x, Vec2* e) const;
  // The same with the trigonometry of q at hand (the simulator's hot path).
  Vec2 Torque(double t, const Vec2& q, const ArmTrig& trig, const Vec2& dq, const Vec2& x, Vec2* e) const;
  // The same for b.n points at times b.t: reads b.q, b.dq, b.x; writes b.e,
  // b.f, b.tau, and for a tracking reference b.qd, b.dqd, b.ddqd and b.v too
  // (a step's constant q_d is the batch owner's to fill, once).
  void TorqueBatch(PointBatch& b) const;

  // Any N with a chain as the nominal model: `nominal` evaluates it (the
  // caller's workspace, built from nominal_chain()). The same law as Torque.
  JVec TorqueN(ChainDynamics& nominal, double t, const JVec& q, const JVec& dq, const JVec& x, JVec* e) const;
  void TorqueBatchN(PointBatch& b, ChainDynamics& nominal) const;

  // The final value of the reference (qf for a step).
  const JVec& target() const { return ref_.final_value(); }
  const Reference& reference() const { return ref_; }
  const ControlOptions& options() const { return opt_; }
  const TwoLinkArm& nominal() const { return nominal_; }
  const std::shared_ptr<const ChainArm>& nominal_chain() const { return chain_; }

 private:
  Vec2 Finish(Vec2 f, const Vec2& ddqd, const ArmTrig& trig, const Vec2& dq) const;
  JVec FinishN(JVec f, const JVec& ddqd, ChainDynamics& nominal, const JVec& q, const JVec& dq) const;
  void SaturateBatch(PointBatch& b) const;
  void CheckSetup() const;
  // sat(tau): each joint clipped to +-torque_limit (no-op without limits).
  Vec2 Saturate(const Vec2& tau) const {
    return limits_.active() ? Vec2(tau.cwiseMax(-limit2_).cwiseMin(limit2_)) : tau;
  }
  JVec Saturate(const JVec& tau) const {
    return limits_.active() ? JVec(tau.cwiseMax(-limits_.max_abs).cwiseMin(limits_.max_abs)) : tau;
  }
  // Torque off the paper's path (a reference other than a step, or model compensation).
  [[gnu::noinline]] Vec2 TrackingTorque(double t, const Vec2& q, const ArmTrig& trig, const Vec2& dq, const Vec2& x,
                                        Vec2* e) const;

  TwoLinkArm nominal_;  // the built-in model (unused with a chain)
  std::shared_ptr<const ChainArm> chain_;
  int n_;
  Reference ref_;
  ControlOptions opt_;
  TorqueLimits limits_;
  Vec2 target2_, limit2_;  // the built-in arm's target and limits, fixed-size
  bool plain_step_;  // step reference, no model compensation: the paper's law
};

}  // namespace armtune
