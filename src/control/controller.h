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

  // Joint torque [N m] at time t for the state (q, dq, x); also returns e in *e.
  Vec2 Torque(double t, const Vec2& q, const Vec2& dq, const Vec2& x, Vec2* e) const;
  // The same with the trigonometry of q at hand (the simulator's hot path).
  Vec2 Torque(double t, const Vec2& q, const ArmTrig& trig, const Vec2& dq, const Vec2& x, Vec2* e) const;
  // The same for b.n points at times b.t: reads b.q, b.dq, b.x; writes b.qd,
  // b.dqd, b.ddqd, b.e, b.v, b.f, b.tau.
  void TorqueBatch(PointBatch& b) const;

  // The final value of the reference (qf for a step).
  const Vec2& target() const { return ref_.final_value(); }
  const Reference& reference() const { return ref_; }
  const ControlOptions& options() const { return opt_; }
  const TwoLinkArm& nominal() const { return nominal_; }

 private:
  Vec2 Finish(Vec2 f, const Vec2& ddqd, const ArmTrig& trig, const Vec2& dq) const;

  TwoLinkArm nominal_;
  Reference ref_;
  ControlOptions opt_;
  TorqueLimits limits_;
  bool plain_step_;  // step reference, no model compensation: the paper's law
};

}  // namespace armtune
