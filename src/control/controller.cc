#include "control/controller.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "common/batch_kernels.h"
#include "common/error.h"

namespace armtune {

std::string_view ToString(ControllerKind kind) { return EnumToString(kind); }
bool ParseControllerKind(std::string_view text, ControllerKind* out) { return EnumFromString(text, out); }

std::span<const EnumName<ControllerKind>> EnumNames(ControllerKind) {
  static constexpr EnumName<ControllerKind> kNames[] = {{ControllerKind::kPid, "pid"}, {ControllerKind::kPidSmc, "pid-smc"}};
  return kNames;
}

namespace {
std::string CheckNonNegative(const char* name, const Vec2& v) {
  for (int i = 0; i < 2; ++i)
    if (!std::isfinite(v[i]) || v[i] < 0)
      return fmt::format("{}[{}] = {} must be finite and >= 0", name, i + 1, v[i]);
  return {};
}
}  // namespace

std::string PidGains::Validate() const {
  for (auto [name, v] : {std::pair{"kp", &kp}, std::pair{"kd", &kd}, std::pair{"ki", &ki}})
    if (std::string err = CheckNonNegative(name, *v); !err.empty()) return err;
  return {};
}

std::string PidSmcGains::Validate() const {
  if (std::string err = pid.Validate(); !err.empty()) return err;
  if (std::string err = CheckNonNegative("k_sal", k_sal); !err.empty()) return err;
  for (int i = 0; i < 2; ++i)
    if (!std::isfinite(sigma[i]) || sigma[i] <= 0 || sigma[i] > 1)
      return fmt::format("sigma[{}] = {} must lie in (0, 1]", i + 1, sigma[i]);
  return {};
}

Controller::Controller(const TwoLinkArm& nominal, const Vec2& target, const TorqueLimits& limits)
    : Controller(nominal, Reference::Step(target), ControlOptions{}, limits) {}

Controller::Controller(const TwoLinkArm& nominal, const Reference& reference, const ControlOptions& options,
                       const TorqueLimits& limits)
    : nominal_(nominal),
      ref_(reference),
      opt_(options),
      limits_(limits),
      plain_step_(reference.is_step() && options.compensation == Compensation::kNone) {
  for (int i = 0; i < 2; ++i)
    if (!(limits.max_abs[i] > 0))
      throw InputError(fmt::format("torque_limit[{}] = {} must be > 0 N m", i + 1, limits.max_abs[i]));
}

Vec2 Controller::Finish(Vec2 f, const Vec2& ddqd, const ArmTrig& trig, const Vec2& dq) const {
  if (opt_.feedforward) f += ddqd;
  Vec2 tau = nominal_.MassMatrixFromCos(trig.c2) * f;
  if (opt_.compensation != Compensation::kNone) tau += nominal_.GravityTerm(trig);
  if (opt_.compensation == Compensation::kFull) tau += nominal_.CoriolisTerm(trig, dq);
  return tau;
}

Vec2 Controller::Torque(double t, const Vec2& q, const Vec2& dq, const Vec2& x, Vec2* e) const {
  if (plain_step_) return PaperTorque(q, FastCos(q[1]), dq, x, e);  // the paper's law needs cos q2 only
  return Torque(t, q, ArmTrig::Of(q), dq, x, e);
}

Vec2 Controller::Torque(double t, const Vec2& q, const ArmTrig& trig, const Vec2& dq, const Vec2& x,
                        Vec2* e) const {
  if (!plain_step_) return TrackingTorque(t, q, trig, dq, x, e);
  return PaperTorque(q, trig.c2, dq, x, e);
}

Vec2 Controller::TrackingTorque(double t, const Vec2& q, const ArmTrig& trig, const Vec2& dq, const Vec2& x,
                                Vec2* e) const {
  Vec2 qd = Vec2::Zero(), dqd = Vec2::Zero(), ddqd = Vec2::Zero();
  ref_.Eval(t, &qd, &dqd, &ddqd);
  *e = qd - q;
  return Saturate(Finish(Command(*e, dq - dqd, x), ddqd, trig, dq));
}

void Controller::TorqueBatch(PointBatch& b) const {
  const int n = b.n;
  if (plain_step_) {
    // q_d = qf, constant: the batch's owner filled b.qd once.
    const Vec2& qf = ref_.final_value();
    for (int k = 0; k < n; ++k) {
      b.e[0][k] = qf[0] - b.q[0][k];
      b.e[1][k] = qf[1] - b.q[1][k];
    }
    const double* const v[2] = {b.dq[0], b.dq[1]};
    CommandBatch(b, v);
    // B^ depends on q only through cos q2; B11 = a + 2c cos, B12 = b22 + c cos.
    const Mat2 b0 = nominal_.MassMatrixFromCos(0.0);
    const Mat2 b1 = nominal_.MassMatrixFromCos(1.0) - b0;
    const double coef[5] = {b0(0, 0), b0(0, 1), b0(1, 1), b1(0, 0), b1(0, 1)};
    kernels::ComputedTorque(b.q[1], b.f[0], b.f[1], n, coef, b.tau[0], b.tau[1]);
  } else {
    double* const qd[2] = {b.qd[0], b.qd[1]};
    double* const dqd[2] = {b.dqd[0], b.dqd[1]};
    double* const ddqd[2] = {b.ddqd[0], b.ddqd[1]};
    ref_.EvalBatch(b.t, n, qd, dqd, ddqd);
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < n; ++k) {
        b.e[j][k] = b.qd[j][k] - b.q[j][k];
        b.v[j][k] = b.dq[j][k] - b.dqd[j][k];
      }
    const double* const v[2] = {b.v[0], b.v[1]};
    CommandBatch(b, v);
    // Off the paper's path: one point at a time, the same arithmetic as Torque.
    for (int k = 0; k < n; ++k) {
      const Vec2 q(b.q[0][k], b.q[1][k]), dq(b.dq[0][k], b.dq[1][k]);
      const Vec2 tau = Finish(Vec2(b.f[0][k], b.f[1][k]), Vec2(b.ddqd[0][k], b.ddqd[1][k]), ArmTrig::Of(q), dq);
      b.tau[0][k] = tau[0];
      b.tau[1][k] = tau[1];
    }
  }
  if (limits_.active()) {
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < n; ++k)
        b.tau[j][k] = std::clamp(b.tau[j][k], -limits_.max_abs[j], limits_.max_abs[j]);
  }
}

}  // namespace armtune
