// Controller: a joint-space control law plus the computed-torque step of the
// paper (eq. 25), tau = sat(B^(q) f), where B^ is the controller's own
// (nominal) model of the arm and sat clips each joint to +-torque_limit.
//
// With a reference q_d(t) (SPEC section 9) the law reads e = q_d - q and the
// rate error de = dq_d - dq; the laws below receive v = dq - dq_d = -de, so
// for a step (dq_d = 0) they see dq itself and every number is the paper's.
// Then f += ddq_d (feedforward) and tau = B^ f (+ G^, or + C^ + G^).
//
// State is explicit (as in Drake): every law here has num_states() = 2, the
// integrals x_i of the joint errors, owned by the simulator. In continuous
// mode they are ODE states with dx/dt = e; in sampled mode they step once per
// sample. The controller itself is immutable and thread-safe.
#pragma once

#include <limits>
#include <memory>

#include "common/vec.h"
#include "control/gains.h"
#include "control/reference.h"
#include "common/point_batch.h"
#include "model/two_link_arm.h"

namespace armtune {

struct TorqueLimits {
  // Symmetric saturation per joint [N m], > 0; infinity = no limit.
  Vec2 max_abs{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  bool active() const { return std::isfinite(max_abs[0]) || std::isfinite(max_abs[1]); }
};

class Controller {
 public:
  // A step to `target` with the default options (the paper's experiments).
  Controller(const TwoLinkArm& nominal, const Vec2& target, const TorqueLimits& limits);
  Controller(const TwoLinkArm& nominal, const Reference& reference, const ControlOptions& options,
             const TorqueLimits& limits);
  virtual ~Controller() = default;

  virtual ControllerKind kind() const = 0;
  virtual ControllerGains gains() const = 0;

  static constexpr int num_states() { return 2; }

  // Acceleration-level command f [rad/s^2] (before feedforward) from the
  // error e = q_d - q [rad], the rate v = dq - dq_d [rad/s] (dq for a step)
  // and the error integrals x [rad s].
  virtual Vec2 Command(const Vec2& e, const Vec2& v, const Vec2& x) const = 0;
  // The same for b.n points: reads b.e, v[j] (b.dq or b.v) and b.x; writes b.f.
  virtual void CommandBatch(PointBatch& b, const double* const v[2]) const = 0;

  // Step reference and no model compensation: the paper's law, for which
  // PaperTorque may stand in for Torque.
  bool paper_step() const { return plain_step_; }
  // The paper's law tau = sat(B^(cos q2) f(qf - q, dq, x)) (valid when paper_step()).
  Vec2 PaperTorque(const Vec2& q, double cos_q2, const Vec2& dq, const Vec2& x, Vec2* e) const {
    *e = ref_.final_value() - q;
    const Vec2 f = Command(*e, dq, x);
    return Saturate(nominal_.MassMatrixFromCos(cos_q2) * f);
  }
  // Joint torque [N m] at time t for the state (q, dq, x); also returns e in *e.
  Vec2 Torque(double t, const Vec2& q, const Vec2& dq, const Vec2& x, Vec2* e) const;
  // The same with the trigonometry of q at hand (the simulator's hot path).
  Vec2 Torque(double t, const Vec2& q, const ArmTrig& trig, const Vec2& dq, const Vec2& x, Vec2* e) const;
  // The same for b.n points at times b.t: reads b.q, b.dq, b.x; writes b.e,
  // b.f, b.tau, and for a tracking reference b.qd, b.dqd, b.ddqd and b.v too
  // (a step's constant q_d is the batch owner's to fill, once).
  void TorqueBatch(PointBatch& b) const;

  // The final value of the reference (qf for a step).
  const Vec2& target() const { return ref_.final_value(); }
  const Reference& reference() const { return ref_; }
  const ControlOptions& options() const { return opt_; }
  const TwoLinkArm& nominal() const { return nominal_; }

 private:
  Vec2 Finish(Vec2 f, const Vec2& ddqd, const ArmTrig& trig, const Vec2& dq) const;
  // sat(tau): each joint clipped to +-torque_limit (no-op without limits).
  Vec2 Saturate(const Vec2& tau) const {
    return limits_.active() ? Vec2(tau.cwiseMax(-limits_.max_abs).cwiseMin(limits_.max_abs)) : tau;
  }
  // Torque off the paper's path (a reference other than a step, or model compensation).
  [[gnu::noinline]] Vec2 TrackingTorque(double t, const Vec2& q, const ArmTrig& trig, const Vec2& dq, const Vec2& x,
                                        Vec2* e) const;

  TwoLinkArm nominal_;
  Reference ref_;
  ControlOptions opt_;
  TorqueLimits limits_;
  bool plain_step_;  // step reference, no model compensation: the paper's law
};

}  // namespace armtune
