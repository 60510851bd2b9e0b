#include "control/pid_smc_controller.h"

#include <cmath>

#include "common/batch_kernels.h"
#include "common/error.h"
#include "common/fast_math.h"

namespace armtune {

PidSmcController::PidSmcController(const TwoLinkArm& nominal, const Reference& reference,
                                   const ControlOptions& options, const TorqueLimits& limits,
                                   const PidSmcGains& gains)
    : Controller(nominal, reference, options, limits), g_(gains) {
  if (std::string err = g_.Validate(); !err.empty()) throw InputError("pid-smc gains: " + err);
}

Vec2 PidSmcController::Command(const Vec2& e, const Vec2& v, const Vec2& x) const {
  Vec2 f;
  for (int i = 0; i < 2; ++i) {
    const double s = g_.pid.kp[i] * e[i] - g_.pid.kd[i] * v[i] + g_.pid.ki[i] * x[i];
    f[i] = s + g_.k_sal[i] * std::copysign(FastPowNonNeg(std::abs(s), g_.sigma[i]), s);
  }
  return f;
}

void PidSmcController::CommandBatch(PointBatch& b, const double* const v[2]) const {
  // The same arithmetic as Command, in a vectorized kernel.
  for (int j = 0; j < 2; ++j)
    kernels::PidSmcCommand(b.e[j], v[j], b.x[j], b.n, g_.pid.kp[j], g_.pid.kd[j], g_.pid.ki[j],
                           g_.k_sal[j], g_.sigma[j], b.f[j]);
}

}  // namespace armtune
