#include "support/boost_reference.h"

#include <array>
#include <cmath>

#include <boost/numeric/odeint.hpp>

namespace armtune::testing {
namespace {
using State = std::array<double, 6>;

struct System {
  const TwoLinkArm& plant;
  const Controller& ctrl;
  long* evals;
  void operator()(const State& y, State& dy, double t) const {
    ++*evals;
    const Vec2 q(y[2], y[3]), dq(y[4], y[5]), z(y[0], y[1]);
    Vec2 e;
    const Vec2 tau = ctrl.Torque(t, q, dq, z, &e);
    const Vec2 ddq = plant.ForwardDynamics(q, dq, tau);
    dy = {e[0], e[1], y[4], y[5], ddq[0], ddq[1]};
  }
};

BoostRun Finish(std::vector<State>& states, const Controller& ctrl, const Vec2& q0, double h, long evals) {
  BoostRun run;
  run.rhs_evals = evals;
  for (size_t k = 0; k < states.size(); ++k) {
    const State& y = states[k];
    Vec2 e;
    const Vec2 tau = ctrl.Torque(static_cast<double>(k) * h, Vec2(y[2], y[3]), Vec2(y[4], y[5]), Vec2(y[0], y[1]), &e);
    run.samples.push_back({Vec2(y[2], y[3]), tau});
  }
  MetricGrid grid;
  grid.q0 = q0;
  grid.qf = ctrl.target();
  grid.h = h;
  run.metrics = ComputeMetrics(run.samples, grid);
  return run;
}

std::vector<double> Times(double duration, double h) {
  std::vector<double> t;
  const long n = static_cast<long>(std::floor(duration / h + 1e-9)) + 1;
  for (long k = 0; k < n; ++k) t.push_back(static_cast<double>(k) * h);
  return t;
}
}  // namespace

BoostRun SimulateWithBoost(const TwoLinkArm& plant, const Controller& ctrl, const Vec2& q0,
                           double duration, double metric_step, double rtol, double atol) {
  namespace ode = boost::numeric::odeint;
  long evals = 0;
  System sys{plant, ctrl, &evals};
  State y{0, 0, q0[0], q0[1], 0, 0};
  std::vector<State> states;
  const std::vector<double> times = Times(duration, metric_step);
  auto stepper = ode::make_dense_output(atol, rtol, ode::runge_kutta_dopri5<State>());
  ode::integrate_times(stepper, std::ref(sys), y, times.begin(), times.end(), 1e-4,
                       [&](const State& s, double) { states.push_back(s); });
  return Finish(states, ctrl, q0, metric_step, evals);
}

BoostRun SimulateWithRk4(const TwoLinkArm& plant, const Controller& ctrl, const Vec2& q0,
                         double duration, double metric_step, double dt) {
  namespace ode = boost::numeric::odeint;
  long evals = 0;
  System sys{plant, ctrl, &evals};
  State y{0, 0, q0[0], q0[1], 0, 0};
  std::vector<State> states;
  const long per = std::lround(metric_step / dt);
  const long n = static_cast<long>(std::floor(duration / metric_step + 1e-9));
  ode::runge_kutta4<State> rk4;
  states.push_back(y);
  for (long k = 0; k < n; ++k) {
    for (long s = 0; s < per; ++s)
      rk4.do_step(std::ref(sys), y, static_cast<double>(k * per + s) * dt, dt);
    states.push_back(y);
  }
  return Finish(states, ctrl, q0, metric_step, evals);
}

}  // namespace armtune::testing
