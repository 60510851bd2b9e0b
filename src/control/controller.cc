#include "control/controller.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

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

Controller::Controller(const Arm& nominal, const Reference& reference, const ControlOptions& options,
                       const TorqueLimits& limits)
    : nominal_(nominal),
      n_(nominal_.joints()),
      ref_(reference),
      opt_(options),
      limits_(limits),
      target2_(Vec2::Zero()),
      limit2_(Vec2::Zero()),
      paper_torque_(reference.is_step() && options.compensation == Compensation::kNone &&
                    options.control_law() == ControlLaw::kPaper),
      plain_step_(paper_torque_ && options.anti_windup() == AntiWindup::kNone && !options.integral_limit),
      joint_law_(options.control_law() == ControlLaw::kJoint),
      shapes_integral_(options.anti_windup() != AntiWindup::kNone || options.integral_limit.has_value()) {
  CheckSetup();
  if (n_ == 2) {
    target2_ = ref_.final_value();
    limit2_ = limits_.active() ? Vec2(limits_.max_abs) : Vec2::Constant(std::numeric_limits<double>::infinity());
  }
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
  if (std::string err = opt_.Validate(); !err.empty()) throw InputError("[controller] " + err);
  if (opt_.integral_limit && opt_.integral_limit->size() != n_)
    throw InputError(fmt::format("[controller] integral_limit has {} entries; the arm has N = {} joints, so it needs {}",
                                 opt_.integral_limit->size(), n_, n_));
}

template <class Nominal>
typename Nominal::V Controller::Finish(typename Nominal::V f, const typename Nominal::V& ddqd, const Nominal& nominal,
                                       const typename Nominal::V& dq) const {
  using V = typename Nominal::V;
  if (joint_law_) {
    // tau = f + compensation (+ B^ ddq_d): f is a torque already.
    const bool ff = opt_.feedforward && !ref_.is_step();
    if (opt_.compensation == Compensation::kNone && !ff) return f;
    return V(f + nominal.Apply(ff ? ddqd : V(V::Zero(f.size())), opt_.compensation, dq));
  }
  if (opt_.feedforward) f += ddqd;
  return nominal.Apply(f, opt_.compensation, dq);
}

template <class Nominal>
typename Nominal::V Controller::Torque(const Nominal& nominal, double t, const typename Nominal::V& q,
                                       const typename Nominal::V& dq, const typename Nominal::V& x,
                                       typename Nominal::V* e, typename Nominal::V* dx) const {
  using V = typename Nominal::V;
  if constexpr (std::is_same_v<Nominal, TwoLinkNominal>)
    if (paper_torque_) {
      if (dx) return PaperTorqueAndRate(nominal, q, nominal.trig.c2, dq, x, e, dx);
      return PaperTorque(nominal.arm, q, nominal.trig.c2, dq, x, e);
    }
  V qd, dqd, ddqd;
  ref_.Eval(t, &qd, &dqd, &ddqd);
  *e = qd - q;
  if (!dx) return Saturate(Finish(Command(*e, V(dq - dqd), x), ddqd, nominal, dq));
  const V cmd = Finish(Command(*e, V(dq - dqd), x), ddqd, nominal, dq);
  const V tau = Saturate(cmd);
  *dx = shapes_integral_ ? IntegralRate(nominal, *e, x, cmd, tau) : *e;
  return tau;
}

Vec2 Controller::PaperTorqueAndRate(const TwoLinkNominal& nominal, const Vec2& q, double cos_q2, const Vec2& dq,
                                    const Vec2& x, Vec2* e, Vec2* dx) const {
  *e = target2_ - q;
  const Vec2 cmd = nominal.arm.MassMatrixFromCos(cos_q2) * Command(*e, dq, x);
  const Vec2 tau = Saturate(cmd);
  *dx = shapes_integral_ ? IntegralRate(nominal, *e, x, cmd, tau) : *e;
  return tau;
}

// SPEC section 11: what the error integrals do while the drive saturates
// (delta = tau_applied - tau_cmd), and the integral limit.
template <class Nominal>
typename Nominal::V Controller::IntegralRate(const Nominal& nominal, const typename Nominal::V& e,
                                             const typename Nominal::V& x, const typename Nominal::V& cmd,
                                             const typename Nominal::V& tau) const {
  using V = typename Nominal::V;
  V dx = e;
  const int n = static_cast<int>(e.size());
  switch (opt_.anti_windup()) {
    case AntiWindup::kNone: break;
    case AntiWindup::kClamp:
      // Conditional integration: hold x_i while joint i saturates and its
      // error pushes the command further out.
      for (int i = 0; i < n; ++i)
        if (tau[i] != cmd[i] && e[i] * cmd[i] > 0) dx[i] = 0;
      break;
    case AntiWindup::kBackCalculation: {
      V delta = tau - cmd;
      if ((delta.array() != 0.0).any()) {
        // The torque's shortfall in the law's units: delta itself for the
        // joint law, B^-1 delta for the paper's (tau = B^ f).
        if (!joint_law_) delta = nominal.SolveMass(delta);
        const double tt = *opt_.tracking_time_constant_s;
        for (int i = 0; i < n; ++i)
          if (IntegralGain(i) > 0) dx[i] += delta[i] / (IntegralGain(i) * tt);
      }
      break;
    }
  }
  if (opt_.integral_limit)
    for (int i = 0; i < n; ++i) {
      const double ki = IntegralGain(i);
      if (ki > 0 && std::abs(ki * x[i]) >= (*opt_.integral_limit)[i] && dx[i] * x[i] > 0) dx[i] = 0;
    }
  return dx;
}

template <class V>
void Controller::StepIntegral(V* x, const V& dx, double ts) const {
  *x += ts * dx;
  if (!opt_.integral_limit) return;
  for (int i = 0; i < static_cast<int>(x->size()); ++i) {
    const double ki = IntegralGain(i);
    if (ki > 0) {
      const double bound = (*opt_.integral_limit)[i] / ki;
      (*x)[i] = std::clamp((*x)[i], -bound, bound);
    }
  }
}
template void Controller::StepIntegral(Vec2*, const Vec2&, double) const;
template void Controller::StepIntegral(JVec*, const JVec&, double) const;

Vec2 Controller::Torque(double t, const Vec2& q, const Vec2& dq, const Vec2& x, Vec2* e) const {
  const TwoLinkArm& arm = *nominal_.two_link();
  if (plain_step_) return PaperTorque(arm, q, FastCos(q[1]), dq, x, e);  // the paper's law needs cos q2 only
  TwoLinkNominal nominal{arm};
  nominal.At(q);
  return Torque(nominal, t, q, dq, x, e);
}

template <class Nominal>
void Controller::TorqueBatch(PointBatch& b, Nominal& nominal) const {
  const int n = b.n;
  if constexpr (std::is_same_v<Nominal, TwoLinkNominal>) {
    if (paper_torque_) {
      // q_d = qf, constant: the batch's owner filled b.qd once.
      const Vec2& qf = target2_;
      for (int k = 0; k < n; ++k) {
        b.e[0][k] = qf[0] - b.q[0][k];
        b.e[1][k] = qf[1] - b.q[1][k];
      }
      const double* const v[2] = {b.dq[0], b.dq[1]};
      CommandBatch(b, v);
      // B^ depends on q only through cos q2; B11 = a + 2c cos, B12 = b22 + c cos.
      const Mat2 b0 = nominal.arm.MassMatrixFromCos(0.0);
      const Mat2 b1 = nominal.arm.MassMatrixFromCos(1.0) - b0;
      const double coef[5] = {b0(0, 0), b0(0, 1), b0(1, 1), b1(0, 0), b1(0, 1)};
      kernels::ComputedTorque(b.q[1], b.f[0], b.f[1], n, coef, b.tau[0], b.tau[1]);
      SaturateBatch(b);
      return;
    }
  }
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
  alignas(64) double fsum[kMaxJoints][kBatch];
  const double* f[kMaxJoints];
  if (joint_law_) {
    // tau = f + compensation (+ B^ ddq_d), as in Finish.
    const bool ff = opt_.feedforward && !ref_.is_step();
    if (opt_.compensation == Compensation::kNone && !ff) {
      for (int j = 0; j < n_; ++j)
        for (int k = 0; k < n; ++k) b.tau[j][k] = b.f[j][k];
    } else {
      for (int j = 0; j < n_; ++j) {
        if (ff) {
          f[j] = b.ddqd[j];
        } else {
          for (int k = 0; k < n; ++k) fsum[j][k] = 0.0;
          f[j] = fsum[j];
        }
      }
      nominal.ApplyBatch(b, f, opt_.compensation);
      for (int j = 0; j < n_; ++j)
        for (int k = 0; k < n; ++k) b.tau[j][k] += b.f[j][k];
    }
    SaturateBatch(b);
    return;
  }
  // Off the paper's path: the model torque at all points (the nominal
  // policy's batch pass), from f, or f + ddq_d with feedforward.
  for (int j = 0; j < n_; ++j) {
    f[j] = b.f[j];
    if (opt_.feedforward) {
      for (int k = 0; k < n; ++k) fsum[j][k] = b.f[j][k] + b.ddqd[j][k];
      f[j] = fsum[j];
    }
  }
  nominal.ApplyBatch(b, f, opt_.compensation);
  SaturateBatch(b);
}

template Vec2 Controller::Torque(const TwoLinkNominal&, double, const Vec2&, const Vec2&, const Vec2&, Vec2*,
                                 Vec2*) const;
template JVec Controller::Torque(const ChainNominal&, double, const JVec&, const JVec&, const JVec&, JVec*, JVec*) const;
template void Controller::TorqueBatch(PointBatch&, TwoLinkNominal&) const;
template void Controller::TorqueBatch(PointBatch&, ChainNominal&) const;

void Controller::SaturateBatch(PointBatch& b) const {
  if (!limits_.active()) return;
  for (int j = 0; j < n_; ++j)
    for (int k = 0; k < b.n; ++k) b.tau[j][k] = std::clamp(b.tau[j][k], -limits_.max_abs[j], limits_.max_abs[j]);
}

}  // namespace armtune
