#include "control/pid_controller.h"

#include "common/control_laws.h"

#include <fmt/format.h>

#include "common/batch_kernels.h"
#include "common/error.h"

namespace armtune {

namespace {
void CheckPid(const PidGains& g, int n) {
  if (std::string err = g.Validate(); !err.empty()) throw InputError("pid gains: " + err);
  if (std::string err = g.CheckJoints(n); !err.empty()) throw InputError("pid gains: " + err);
}
}  // namespace

PidController::PidController(const Arm& nominal, const Reference& reference, const ControlOptions& options,
                             const TorqueLimits& limits, const PidGains& gains)
    : Controller(nominal, reference, options, limits), g_(gains) {
  CheckPid(g_, joints());
}

template <class V>
V PidController::CommandT(const V& e, const V& v, const V& x) const {
  V f(e.size());
  for (int i = 0; i < static_cast<int>(e.size()); ++i) f[i] = laws::PidSurface(g_.kp[i], g_.kd[i], g_.ki[i], e[i], v[i], x[i]);
  return f;
}
template Vec2 PidController::CommandT(const Vec2&, const Vec2&, const Vec2&) const;
template JVec PidController::CommandT(const JVec&, const JVec&, const JVec&) const;

void PidController::CommandBatch(PointBatch& b, const double* const v[]) const {
  for (int j = 0; j < b.nj; ++j)
    kernels::PidSurface(b.e[j], v[j], b.x[j], b.n, g_.kp[j], g_.kd[j], g_.ki[j], b.f[j]);
}

}  // namespace armtune
