#include "control/pid_smc_controller.h"

#include <cmath>

#include "common/error.h"
#include "control/pid_controller.h"

namespace armtune {

PidSmcController::PidSmcController(const TwoLinkArm& nominal, const Vec2& target,
                                   const TorqueLimits& limits, const PidSmcGains& gains)
    : Controller(nominal, target, limits), g_(gains) {
  if (std::string err = g_.Validate(); !err.empty()) throw InputError("pid-smc gains: " + err);
}

Vec2 PidSmcController::Command(const Vec2& e, const Vec2& dq, const Vec2& z) const {
  Vec2 f;
  for (int i = 0; i < 2; ++i) {
    const double s = g_.pid.kp[i] * e[i] - g_.pid.kd[i] * dq[i] + g_.pid.ki[i] * z[i];
    const double sw = std::pow(std::abs(s), g_.sigma[i]);
    f[i] = s + g_.k_sal[i] * std::copysign(sw, s) * (s != 0.0);
  }
  return f;
}

void PidSmcController::CommandBatch(PointBatch& b) const {
  // |s|^sigma as exp(sigma log|s|) with Eigen's vectorized log/exp: the
  // scalar std::pow is the single largest cost of the metric pass.
  alignas(64) double s[2][kBatch];
  PidSurfaceBatch(g_.pid, b, s);
  using Arr = Eigen::Array<double, Eigen::Dynamic, 1, 0, kBatch, 1>;
  for (int j = 0; j < 2; ++j) {
    Eigen::Map<const Eigen::ArrayXd> sj(s[j], b.n);
    const Arr sw = (g_.sigma[j] * sj.abs().log()).exp();  // log 0 = -inf -> 0
    const double ks = g_.k_sal[j];
    for (int k = 0; k < b.n; ++k) {
      const double sk = s[j][k];
      const double sgn = static_cast<double>((sk > 0) - (sk < 0));
      b.f[j][k] = sk + ks * sgn * sw[k];
    }
  }
}

}  // namespace armtune
