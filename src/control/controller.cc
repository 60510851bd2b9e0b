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
std::string CheckNonNegative(const char* name, const JVec& v) {
  for (int i = 0; i < v.size(); ++i)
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
  for (int i = 0; i < sigma.size(); ++i)
    if (!std::isfinite(sigma[i]) || sigma[i] <= 0 || sigma[i] > 1)
      return fmt::format("sigma[{}] = {} must lie in (0, 1]", i + 1, sigma[i]);
  return {};
}

namespace {
std::string LengthError(const char* key, const JVec& v, int n) {
  if (v.size() == n) return {};
  return fmt::format("{} has {} entr{}; the arm has N = {} joint{}, so it needs {}", key, v.size(),
                     v.size() == 1 ? "y" : "ies", n, n == 1 ? "" : "s", n);
}
}  // namespace

std::string PidGains::CheckJoints(int n) const {
  for (auto [name, v] : {std::pair{"kp", &kp}, std::pair{"kd", &kd}, std::pair{"ki", &ki}})
    if (std::string err = LengthError(name, *v, n); !err.empty()) return err;
  return {};
}

std::string PidSmcGains::CheckJoints(int n) const {
  if (std::string err = pid.CheckJoints(n); !err.empty()) return err;
  if (std::string err = LengthError("k_sal", k_sal, n); !err.empty()) return err;
  return LengthError("sigma", sigma, n);
}

void PidSmcGains::Broadcast(int n) {
  if (k_sal.size() == 1) k_sal = JVec::Constant(n, k_sal[0]);
  if (sigma.size() == 1) sigma = JVec::Constant(n, sigma[0]);
}

std::string FitJoints(ControllerGains* g, int n) {
  if (auto* smc = std::get_if<PidSmcGains>(g)) {
    smc->Broadcast(n);
    return smc->CheckJoints(n);
  }
  return std::get<PidGains>(*g).CheckJoints(n);
}

int JointsOf(const ControllerGains& g) {
  return std::visit([](const auto& x) { return x.joints(); }, g);
}

Controller::Controller(const TwoLinkArm& nominal, const Vec2& target, const TorqueLimits& limits)
    : Controller(nominal, Reference::Step(target), ControlOptions{}, limits) {}

Controller::Controller(const TwoLinkArm& nominal, const Reference& reference, const ControlOptions& options,
                       const TorqueLimits& limits)
    : nominal_(nominal),
      n_(2),
      ref_(reference),
      opt_(options),
      limits_(limits),
      plain_step_(reference.is_step() && options.compensation == Compensation::kNone) {
  CheckSetup();
  target2_ = ref_.final_value();
  limit2_ = limits_.active() ? Vec2(limits_.max_abs) : Vec2::Constant(std::numeric_limits<double>::infinity());
}

Controller::Controller(std::shared_ptr<const ChainArm> nominal, const Reference& reference,
                       const ControlOptions& options, const TorqueLimits& limits)
    : nominal_(ArmParams{}),
      chain_(std::move(nominal)),
      n_(chain_->joints()),
      ref_(reference),
      opt_(options),
      limits_(limits),
      target2_(Vec2::Zero()),
      limit2_(Vec2::Zero()),
      plain_step_(reference.is_step() && options.compensation == Compensation::kNone) {
  CheckSetup();
}

void Controller::CheckSetup() const {
  if (ref_.joints() != n_)
    throw InputError(fmt::format("the reference has {} joints; the arm has N = {}", ref_.joints(), n_));
  if (limits_.max_abs.size() != 0 && limits_.max_abs.size() != n_)
    throw InputError(fmt::format("torque_limit has {} entries; the arm has N = {} joints, so it needs {}",
                                 limits_.max_abs.size(), n_, n_));
  for (int i = 0; i < limits_.max_abs.size(); ++i)
    if (!(limits_.max_abs[i] > 0))
      throw InputError(fmt::format("torque_limit[{}] = {} must be > 0 N m", i + 1, limits_.max_abs[i]));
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
    const Vec2& qf = target2_;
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
    double* const qd[] = {b.qd[0], b.qd[1]};
    double* const dqd[] = {b.dqd[0], b.dqd[1]};
    double* const ddqd[] = {b.ddqd[0], b.ddqd[1]};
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
  SaturateBatch(b);
}

void Controller::SaturateBatch(PointBatch& b) const {
  if (!limits_.active()) return;
  for (int j = 0; j < n_; ++j)
    for (int k = 0; k < b.n; ++k) b.tau[j][k] = std::clamp(b.tau[j][k], -limits_.max_abs[j], limits_.max_abs[j]);
}

JVec Controller::FinishN(JVec f, const JVec& ddqd, ChainDynamics& nominal, const JVec& q, const JVec& dq) const {
  if (opt_.feedforward) f += ddqd;
  JVec tau;
  nominal.MassTimes(q, f, &tau);  // B^(q) f by Newton-Euler, without forming B^
  if (opt_.compensation != Compensation::kNone) {
    JVec bias;
    if (opt_.compensation == Compensation::kFull)
      nominal.Bias(q, dq, &bias);  // C^ + G^
    else
      nominal.Gravity(q, &bias);
    tau += bias;
  }
  return tau;
}

JVec Controller::TorqueN(ChainDynamics& nominal, double t, const JVec& q, const JVec& dq, const JVec& x,
                         JVec* e) const {
  JVec qd, dqd, ddqd;
  ref_.Eval(t, &qd, &dqd, &ddqd);
  *e = qd - q;
  return Saturate(FinishN(Command(*e, JVec(dq - dqd), x), ddqd, nominal, q, dq));
}

void Controller::TorqueBatchN(PointBatch& b, ChainDynamics& nominal) const {
  const int n = b.n;
  double* qd[kMaxJoints];
  double* dqd[kMaxJoints];
  double* ddqd[kMaxJoints];
  const double* v[kMaxJoints];
  for (int j = 0; j < n_; ++j) qd[j] = b.qd[j], dqd[j] = b.dqd[j], ddqd[j] = b.ddqd[j], v[j] = b.v[j];
  if (!ref_.is_step()) ref_.EvalBatch(b.t, n, qd, dqd, ddqd);  // a step's q_d was filled by the batch's owner
  for (int j = 0; j < n_; ++j)
    for (int k = 0; k < n; ++k) {
      b.e[j][k] = b.qd[j][k] - b.q[j][k];
      b.v[j][k] = b.dq[j][k] - b.dqd[j][k];
    }
  CommandBatch(b, v);
  JVec q(n_), dq(n_), f(n_), dd(n_);
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n_; ++j) q[j] = b.q[j][k], dq[j] = b.dq[j][k], f[j] = b.f[j][k], dd[j] = b.ddqd[j][k];
    const JVec tau = FinishN(f, dd, nominal, q, dq);
    for (int j = 0; j < n_; ++j) b.tau[j][k] = tau[j];
  }
  SaturateBatch(b);
}

}  // namespace armtune
