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
    : nominal_(nominal), target_(target), limits_(limits) {
  for (int i = 0; i < 2; ++i)
    if (!(limits.max_abs[i] > 0))
      throw InputError(fmt::format("torque_limit[{}] = {} must be > 0 N m", i + 1, limits.max_abs[i]));
}

Vec2 Controller::Torque(const Vec2& q, double cos_q2, const Vec2& dq, const Vec2& x, Vec2* e) const {
  *e = target_ - q;
  const Vec2 f = Command(*e, dq, x);
  Vec2 tau = nominal_.MassMatrixFromCos(cos_q2) * f;
  if (limits_.active()) tau = tau.cwiseMax(-limits_.max_abs).cwiseMin(limits_.max_abs);
  return tau;
}

void Controller::TorqueBatch(PointBatch& b) const {
  const int n = b.n;
  for (int k = 0; k < n; ++k) {
    b.e[0][k] = target_[0] - b.q[0][k];
    b.e[1][k] = target_[1] - b.q[1][k];
  }
  CommandBatch(b);
  // B^ depends on q only through cos q2; B11 = a + 2c cos, B12 = b22 + c cos.
  const Mat2 b0 = nominal_.MassMatrixFromCos(0.0);
  const Mat2 b1 = nominal_.MassMatrixFromCos(1.0) - b0;
  const double coef[5] = {b0(0, 0), b0(0, 1), b0(1, 1), b1(0, 0), b1(0, 1)};
  kernels::ComputedTorque(b.q[1], b.f[0], b.f[1], n, coef, b.tau[0], b.tau[1]);
  if (limits_.active()) {
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < n; ++k)
        b.tau[j][k] = std::clamp(b.tau[j][k], -limits_.max_abs[j], limits_.max_abs[j]);
  }
}

}  // namespace armtune
