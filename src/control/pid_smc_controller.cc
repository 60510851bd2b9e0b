#include "control/pid_smc_controller.h"

#include <cmath>

#include "common/batch_kernels.h"
#include "common/error.h"
#include "common/fast_math.h"
#include "common/control_laws.h"

namespace armtune {

namespace {
void CheckSmc(const PidSmcGains& g, int n) {
  if (std::string err = g.Validate(); !err.empty()) throw InputError("pid-smc gains: " + err);
  if (std::string err = g.CheckJoints(n); !err.empty()) throw InputError("pid-smc gains: " + err);
}
}  // namespace

PidSmcController::PidSmcController(const Arm& nominal, const Reference& reference, const ControlOptions& options,
                                   const TorqueLimits& limits, const PidSmcGains& gains)
    : Controller(nominal, reference, options, limits), g_(gains) {
  CheckSmc(g_, joints());
}

template <class V>
V PidSmcController::CommandT(const V& e, const V& v, const V& x) const {
  V f(e.size());
  for (int i = 0; i < static_cast<int>(e.size()); ++i) {
    const double s = laws::PidSurface(g_.pid.kp[i], g_.pid.kd[i], g_.pid.ki[i], e[i], v[i], x[i]);
    f[i] = laws::SmcCommand(s, g_.k_sal[i], g_.sigma[i]);
  }
  return f;
}
template Vec2 PidSmcController::CommandT(const Vec2&, const Vec2&, const Vec2&) const;
template JVec PidSmcController::CommandT(const JVec&, const JVec&, const JVec&) const;

void PidSmcController::CommandBatch(PointBatch& b, const double* const v[]) const {
  // The same arithmetic as Command, in a vectorized kernel.
  for (int j = 0; j < b.nj; ++j)
    kernels::PidSmcCommand(b.e[j], v[j], b.x[j], b.n, g_.pid.kp[j], g_.pid.kd[j], g_.pid.ki[j],
                           g_.k_sal[j], g_.sigma[j], b.f[j]);
}

}  // namespace armtune
