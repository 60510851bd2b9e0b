#include "control/pid_controller.h"

#include "common/batch_kernels.h"
#include "common/error.h"

namespace armtune {

PidController::PidController(const TwoLinkArm& nominal, const Reference& reference,
                             const ControlOptions& options, const TorqueLimits& limits,
                             const PidGains& gains)
    : Controller(nominal, reference, options, limits), g_(gains) {
  if (std::string err = g_.Validate(); !err.empty()) throw InputError("pid gains: " + err);
}

Vec2 PidController::Command(const Vec2& e, const Vec2& v, const Vec2& x) const {
  return (g_.kp.array() * e.array() - g_.kd.array() * v.array() + g_.ki.array() * x.array())
      .matrix();
}

void PidController::CommandBatch(PointBatch& b, const double* const v[2]) const {
  for (int j = 0; j < 2; ++j)
    kernels::PidSurface(b.e[j], v[j], b.x[j], b.n, g_.kp[j], g_.kd[j], g_.ki[j], b.f[j]);
}

}  // namespace armtune
