// armtune_bench: speed targets live here, not in unit tests.
//
//   BM_EvaluateSet2PidSmc    one cost evaluation as the tuner makes it: build the
//                            controller from gains, simulate set 2 with PID-SMC
//                            (continuous, rtol 1e-8, atol 1e-10, 10 s) and fold
//                            the 10 001-point 1 ms grid into metrics.
//                            Targets: <= 0.7 ms median required, <= 0.3 ms goal.
//   BM_EvaluateSet2PidSmcBoost  the same evaluation with Boost.Odeint's dense
//                            dopri5 and scalar per-point evaluation: the
//                            measured reason armtune has its own integrator.
//   BM_EvaluateSet2PidSmcSampled  the same in sampled mode (1 kHz ZOH).
#include <benchmark/benchmark.h>

#include "control/factory.h"
#include "io/problem_file.h"
#include "sim/simulator.h"
#include "support/boost_reference.h"

namespace {
using namespace armtune;

const ProblemSpec& Set2() {
  static const ProblemSpec spec = LoadProblemFile(ARMTUNE_SOURCE_DIR "/problems/set2.toml");
  return spec;
}

void BM_EvaluateSet2PidSmc(benchmark::State& state) {
  const ProblemSpec& spec = Set2();
  const TwoLinkArm plant(spec.robot);
  const ControllerGains gains = spec.RequireGains(ControllerKind::kPidSmc);
  long evals = 0;
  for (auto _ : state) {
    const auto ctrl = MakeController(plant, spec.qf, spec.limits, gains);
    const SimResult r = Simulate(plant, *ctrl, spec.q0, spec.sim);
    benchmark::DoNotOptimize(r.metrics.ise);
    evals = r.rhs_evals;
  }
  state.counters["rhs_evals"] = static_cast<double>(evals);
}
BENCHMARK(BM_EvaluateSet2PidSmc)->Unit(benchmark::kMillisecond);

void BM_EvaluateSet2PidSmcBoost(benchmark::State& state) {
  const ProblemSpec& spec = Set2();
  const TwoLinkArm plant(spec.robot);
  const auto ctrl = MakeController(plant, spec.qf, spec.limits, spec.RequireGains(ControllerKind::kPidSmc));
  long evals = 0;
  for (auto _ : state) {
    const auto r = testing::SimulateWithBoost(plant, *ctrl, spec.q0, spec.duration_s,
                                              spec.sim.metric_step_s, spec.sim.rtol, spec.sim.atol);
    benchmark::DoNotOptimize(r.metrics.ise);
    evals = r.rhs_evals;
  }
  state.counters["rhs_evals"] = static_cast<double>(evals);
}
BENCHMARK(BM_EvaluateSet2PidSmcBoost)->Unit(benchmark::kMillisecond);

void BM_EvaluateSet2PidSmcSampled(benchmark::State& state) {
  const ProblemSpec& spec = Set2();
  const TwoLinkArm plant(spec.robot);
  SimConfig cfg = spec.sim;
  cfg.mode = SimMode::kSampled;
  const auto ctrl = MakeController(plant, spec.qf, spec.limits, spec.RequireGains(ControllerKind::kPidSmc));
  long evals = 0;
  for (auto _ : state) {
    const SimResult r = Simulate(plant, *ctrl, spec.q0, cfg);
    benchmark::DoNotOptimize(r.metrics.ise);
    evals = r.rhs_evals;
  }
  state.counters["rhs_evals"] = static_cast<double>(evals);
}
BENCHMARK(BM_EvaluateSet2PidSmcSampled)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
