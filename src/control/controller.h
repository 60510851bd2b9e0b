// Controller: a joint-space control law plus the computed-torque step of the
// paper (eq. 25), tau = sat(B^(q) f), where B^ is the controller's own
// (nominal) model of the arm and sat clips each joint to +-torque_limit.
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
  Controller(const TwoLinkArm& nominal, const Vec2& target, const TorqueLimits& limits);
  virtual ~Controller() = default;

  virtual ControllerKind kind() const = 0;
  virtual ControllerGains gains() const = 0;

  static constexpr int num_states() { return 2; }

  // Acceleration-level command f [rad/s^2] from the error e = qf - q [rad],
  // the joint rates dq [rad/s] and the error integrals x [rad s].
  virtual Vec2 Command(const Vec2& e, const Vec2& dq, const Vec2& x) const = 0;
  // The same for b.n points: reads b.e, b.dq, b.x; writes b.f.
  virtual void CommandBatch(PointBatch& b) const = 0;

  // Joint torque [N m] for the state (q, dq, x); also returns e in *e.
  Vec2 Torque(const Vec2& q, const Vec2& dq, const Vec2& x, Vec2* e) const {
    return Torque(q, FastCos(q[1]), dq, x, e);
  }
  // The same with cos(q2) already at hand (the simulator's hot path).
  Vec2 Torque(const Vec2& q, double cos_q2, const Vec2& dq, const Vec2& x, Vec2* e) const;
  // The same for b.n points: reads b.q, b.dq, b.x; writes b.e, b.f, b.tau.
  void TorqueBatch(PointBatch& b) const;

  const Vec2& target() const { return target_; }
  const TwoLinkArm& nominal() const { return nominal_; }

 private:
  TwoLinkArm nominal_;
  Vec2 target_;
  TorqueLimits limits_;
};

}  // namespace armtune
