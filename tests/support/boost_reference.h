// An independent second integrator for tests and benchmarks: Boost.Odeint's
// dense-output runge_kutta_dopri5 (its own step control and interpolant),
// sampled on the metric grid with integrate_times, controller and torque
// evaluated point by point in plain scalar code. Shares only the model, the
// control law and the metric definitions with armtune's simulator.
#pragma once

#include <vector>

#include "control/controller.h"
#include "cost/metrics.h"
#include "model/two_link_arm.h"

namespace armtune::testing {

struct BoostRun {
  Metrics metrics;
  std::vector<GridSample> samples;
  long rhs_evals = 0;
};

// Continuous mode with Boost's dopri5 at (rtol, atol) over [0, duration].
BoostRun SimulateWithBoost(const TwoLinkArm& plant, const Controller& ctrl, const Vec2& q0,
                           double duration, double metric_step, double rtol, double atol);

// The same with Boost's fixed-step classic RK4 at step dt (metric_step must
// be a whole multiple of dt).
BoostRun SimulateWithRk4(const TwoLinkArm& plant, const Controller& ctrl, const Vec2& q0,
                         double duration, double metric_step, double dt);

}  // namespace armtune::testing
