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
//   BM_EvaluateUrdf/<problem>  the same evaluation through SimulateCase on a
//                            URDF arm (the fixed-size recursions of
//                            model/rigid_chain): set2-urdf (goal: within 2x
//                            BM_EvaluateSet2PidSmc), planar3, puma560, panda.
//   BM_EvaluateUrdfKdl/<problem>  the same on KDL's solvers (the path before
//                            the fixed-size recursions; goal for puma560: the
//                            fixed-size path >= 5x faster).
//   BM_ChainInverseDynamics, BM_ChainForwardDynamicsAba/Crba /N:n  one call of
//                            each kernel on a synthetic N-body chain.
//   BM_TuneObjectiveThroughput/threads:N  objective evaluations per second with
//                            N threads (64 candidate gain sets spread over the
//                            tuning bounds, set 2 PID-SMC, as the tuner sees them).
#include <benchmark/benchmark.h>

#include "support/problems.h"

#include "control/factory.h"
#include "ident/identify.h"
#include "ident/regressor.h"
#include "support/synthetic_log.h"
#include "model/rigid_chain.h"
#include "problem/problem_file.h"
#include "sim/run_case.h"
#include "sim/simulator.h"
#include "support/boost_reference.h"
#include "tune/objective.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <Eigen/Geometry>
#include <optional>
#include <random>
#include <thread>

namespace {
using armtune::testing::ObjectiveOf;
using namespace armtune;

const ProblemSpec& Set2() {
  static const ProblemSpec spec = LoadProblemFile(ARMTUNE_SOURCE_DIR "/problems/set2.toml");
  return spec;
}

void BM_EvaluateSet2PidSmc(benchmark::State& state) {
  const ProblemSpec& spec = Set2();
  const Arm plant(spec.robot);
  const ControllerGains gains = spec.PaperGains(ControllerKind::kPidSmc);
  long evals = 0;
  for (auto _ : state) {
    const auto ctrl = MakeController(plant, Reference::Step(spec.task.qf), {}, spec.Case().limits, gains);
    const SimResult r = Simulate(plant, *ctrl, spec.task.q0, spec.sim);
    benchmark::DoNotOptimize(r.metrics.ise);
    evals = r.rhs_evals;
  }
  state.counters["rhs_evals"] = static_cast<double>(evals);
}
BENCHMARK(BM_EvaluateSet2PidSmc)->Unit(benchmark::kMillisecond);

void EvaluateUrdf(benchmark::State& state, const char* problem, bool kdl) {
  const ProblemSpec spec = LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR "/problems/") + problem + ".toml");
  RunCase run = spec.Case();
  if (kdl) {
    const bool shared = run.plant.SameObject(run.nominal);
    run.plant = run.plant.WithKdlSolvers();
    run.nominal = shared ? run.plant : run.nominal.WithKdlSolvers();
  }
  const ControllerGains gains = spec.PaperGains(ControllerKind::kPidSmc);
  long evals = 0;
  for (auto _ : state) {
    const SimResult r = SimulateCase(run, gains);
    benchmark::DoNotOptimize(r.metrics.ise);
    evals = r.rhs_evals;
  }
  state.counters["rhs_evals"] = static_cast<double>(evals);
  state.counters["us_per_rhs"] = benchmark::Counter(static_cast<double>(evals) * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
void BM_EvaluateUrdf(benchmark::State& state, const char* problem) { EvaluateUrdf(state, problem, false); }
void BM_EvaluateUrdfKdl(benchmark::State& state, const char* problem) { EvaluateUrdf(state, problem, true); }
BENCHMARK_CAPTURE(BM_EvaluateUrdf, set2_urdf, "set2-urdf")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EvaluateUrdf, planar3, "planar3")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EvaluateUrdf, puma560, "puma560")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EvaluateUrdf, panda, "panda")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EvaluateUrdf, puma560_drives, "puma560-drives")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EvaluateUrdfKdl, set2_urdf, "set2-urdf")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EvaluateUrdfKdl, planar3, "planar3")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EvaluateUrdfKdl, puma560, "puma560")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EvaluateUrdfKdl, panda, "panda")->Unit(benchmark::kMillisecond);

// The dynamics kernels alone, on a synthetic chain of N bodies (random
// offsets, tilted axes, full inertias): the measurement behind the choice of
// CRBA + Cholesky over the articulated-body algorithm for forward dynamics.
RigidChain SyntheticChain(int n) {
  RigidChain c;
  c.n = n;
  std::mt19937 rng(static_cast<unsigned>(n));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < n; ++i) {
    RigidBody& b = c.body[static_cast<size_t>(i)];
    b.r0 = Eigen::AngleAxisd(u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    b.p0 = Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 0.3);
    b.axis = Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 1).normalized();
    b.m = 2 + u(rng);
    b.h = b.m * Eigen::Vector3d(0.05 * u(rng), 0.05 * u(rng), 0.1);
    b.i_o = Eigen::Vector3d(0.05, 0.06, 0.02).asDiagonal();
    b.i_o += b.m * (b.h / b.m).squaredNorm() * Eigen::Matrix3d::Identity();
  }
  c.Prepare();
  return c;
}

enum class Kernel { kRnea, kAba, kCrba };
void DynamicsKernel(benchmark::State& state, Kernel k) {
  const int n = static_cast<int>(state.range(0));
  const RigidChain c = SyntheticChain(n);
  JVec q = JVec::LinSpaced(n, 0.1, 0.7), dq = JVec::LinSpaced(n, -0.5, 0.5), tau = JVec::LinSpaced(n, 1, 2), out(n);
  for (auto _ : state) {
    q[0] += 1e-9;  // a new state each call
    switch (k) {
      case Kernel::kRnea: rigid::InverseDynamics(c, q, &dq, &tau, true, &out); break;
      case Kernel::kAba: rigid::ForwardDynamicsAba(c, q, dq, tau, &out); break;
      case Kernel::kCrba: rigid::ForwardDynamicsCrba(c, q, dq, tau, &out); break;
    }
    benchmark::DoNotOptimize(out.data());
  }
}
void BM_ChainInverseDynamics(benchmark::State& state) { DynamicsKernel(state, Kernel::kRnea); }
void BM_ChainForwardDynamicsAba(benchmark::State& state) { DynamicsKernel(state, Kernel::kAba); }
void BM_ChainForwardDynamicsCrba(benchmark::State& state) { DynamicsKernel(state, Kernel::kCrba); }
BENCHMARK(BM_ChainInverseDynamics)->Arg(2)->Arg(3)->Arg(6)->Arg(7)->ArgName("N");
BENCHMARK(BM_ChainForwardDynamicsAba)->Arg(2)->Arg(3)->Arg(6)->Arg(7)->ArgName("N");
BENCHMARK(BM_ChainForwardDynamicsCrba)->Arg(2)->Arg(3)->Arg(6)->Arg(7)->ArgName("N");

void BM_EvaluateSet2PidSmcBoost(benchmark::State& state) {
  const ProblemSpec& spec = Set2();
  const TwoLinkArm plant(spec.robot);
  const auto ctrl = MakeController(plant, Reference::Step(spec.task.qf), {}, spec.Case().limits, spec.PaperGains(ControllerKind::kPidSmc));
  long evals = 0;
  for (auto _ : state) {
    const auto r = testing::SimulateWithBoost(plant, *ctrl, spec.task.q0, spec.task.duration_s,
                                              spec.sim.metric_step_s, spec.sim.rtol, spec.sim.atol);
    benchmark::DoNotOptimize(r.metrics.ise);
    evals = r.rhs_evals;
  }
  state.counters["rhs_evals"] = static_cast<double>(evals);
}
BENCHMARK(BM_EvaluateSet2PidSmcBoost)->Unit(benchmark::kMillisecond);

void BM_EvaluateSet2PidSmcSampled(benchmark::State& state) {
  const ProblemSpec& spec = Set2();
  const Arm plant(spec.robot);
  SimConfig cfg = spec.sim;
  cfg.mode = SimMode::kSampled;
  const auto ctrl = MakeController(plant, Reference::Step(spec.task.qf), {}, spec.Case().limits, spec.PaperGains(ControllerKind::kPidSmc));
  long evals = 0;
  for (auto _ : state) {
    const SimResult r = Simulate(plant, *ctrl, spec.task.q0, cfg);
    benchmark::DoNotOptimize(r.metrics.ise);
    evals = r.rhs_evals;
  }
  state.counters["rhs_evals"] = static_cast<double>(evals);
}
BENCHMARK(BM_EvaluateSet2PidSmcSampled)->Unit(benchmark::kMillisecond);

// Tracking (SPEC section 9): the set-2 arm on its 2 s quintic move, PID-SMC
// with feedforward, as problems/set2-quintic.toml ships it (sampled at 1 kHz),
// and continuous PID on the same move (the reference evaluated inside the RHS).
void EvaluateProblem(benchmark::State& state, const char* file, ControllerKind kind, std::optional<SimMode> mode) {
  const ProblemSpec spec = LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR "/problems/") + file);
  RunCase c = spec.Case();
  if (mode) c.sim.mode = *mode;
  const ControllerGains gains = spec.PaperGains(kind);
  long evals = 0;
  for (auto _ : state) {
    const SimResult r = SimulateCase(c, gains);
    benchmark::DoNotOptimize(r.metrics.ise);
    evals = r.rhs_evals;
  }
  state.counters["rhs_evals"] = static_cast<double>(evals);
}
void BM_EvaluateSet2QuinticPidSmc(benchmark::State& state) {
  EvaluateProblem(state, "set2-quintic.toml", ControllerKind::kPidSmc, std::nullopt);
}
BENCHMARK(BM_EvaluateSet2QuinticPidSmc)->Unit(benchmark::kMillisecond);
void BM_EvaluateSet2QuinticPidContinuous(benchmark::State& state) {
  EvaluateProblem(state, "set2-quintic.toml", ControllerKind::kPid, SimMode::kContinuous);
}
BENCHMARK(BM_EvaluateSet2QuinticPidContinuous)->Unit(benchmark::kMillisecond);
// The same PID on the paper's step, for the ratio.
void BM_EvaluateSet2PidContinuous(benchmark::State& state) {
  EvaluateProblem(state, "set2.toml", ControllerKind::kPid, SimMode::kContinuous);
}
BENCHMARK(BM_EvaluateSet2PidContinuous)->Unit(benchmark::kMillisecond);

void BM_TuneObjectiveThroughput(benchmark::State& state) {
  const Objective obj = ObjectiveOf(Set2(), ControllerKind::kPidSmc);
  // 64 fixed candidates: the start point and seeded points near it (within
  // 0.15 decades), the region a search spends most of its evaluations in.
  std::mt19937_64 rng(1);
  std::vector<std::vector<double>> xs;
  for (int k = 0; k < 64; ++k) {
    std::vector<double> x = obj.start();
    for (int i = 0; i < obj.num_params(); ++i)
      if (k > 0) x[i] = std::clamp(x[i] + std::uniform_real_distribution<double>(-0.15, 0.15)(rng),
                                   obj.codec().lower()[i], obj.codec().upper()[i]);
    xs.push_back(x);
  }
  const int threads = static_cast<int>(state.range(0));
  long total = 0;
  for (auto _ : state) {
    std::atomic<int> next{0};
    auto work = [&] {
      for (int k; (k = next.fetch_add(1)) < 64;) benchmark::DoNotOptimize(obj.Evaluate(xs[k].data()).cost);
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    total += 64;
  }
  state.counters["evals_per_s"] = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TuneObjectiveThroughput)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

// One robust candidate as `tune --robust` evaluates it: the problem's gains
// of `kind` on its training plants, the plants four at a time in SIMD lanes.
void RobustCandidate(benchmark::State& state, const ProblemSpec& spec, ControllerKind kind) {
  const Objective obj(TrainingPlantSet(spec.Case(), spec.uncertainty, spec.tuning.robust), spec.PaperGains(kind),
                      spec.tuning);
  const std::vector<double> x = obj.start();
  long rhs = 0;
  for (auto _ : state) {
    const Evaluation ev = obj.Evaluate(x.data());
    benchmark::DoNotOptimize(ev.cost);
    rhs = ev.rhs_evals;
  }
  state.counters["plants"] = static_cast<double>(obj.plant_set().cases.size());
  state.counters["rhs_evals"] = static_cast<double>(rhs);
}
// The same plants as separate single evaluations (SimulateCase each): the
// baseline for the robust objective's own overhead and for the lanes.
void PlantsAsSingleRuns(benchmark::State& state, const ProblemSpec& spec, ControllerKind kind) {
  PlantSet set = TrainingPlantSet(spec.Case(), spec.uncertainty, spec.tuning.robust);
  for (RunCase& c : set.cases) c.sim.max_rhs_evals = spec.tuning.max_rhs_evals_per_candidate;
  const ControllerGains gains = spec.PaperGains(kind);
  for (auto _ : state)
    for (const RunCase& c : set.cases) benchmark::DoNotOptimize(SimulateCase(c, gains).metrics.ise);
}

// Set 2: the paper's PID-SMC gains on the 32 + 1 training plants, cvar
// aggregate. Goal: at most 0.5 x 33 single evaluations
// (BM_EvaluateSet2PidSmc); BM_RobustPlantsAsSingleRunsSet2 is the same work
// one plant at a time, run beside it. The perturbed plants need more
// integrator steps than the nominal one, so 33 x BM_EvaluateSet2PidSmc
// understates that work.
void BM_RobustCandidateSet2(benchmark::State& state) { RobustCandidate(state, Set2(), ControllerKind::kPidSmc); }
BENCHMARK(BM_RobustCandidateSet2)->Unit(benchmark::kMillisecond);
void BM_RobustPlantsAsSingleRunsSet2(benchmark::State& state) {
  PlantsAsSingleRuns(state, Set2(), ControllerKind::kPidSmc);
}
BENCHMARK(BM_RobustPlantsAsSingleRunsSet2)->Unit(benchmark::kMillisecond);

// The PUMA 560 with its drives, sampled at 1 kHz: its robust training set
// (the nominal arm and 8 draws, the committed problem's [tuning.robust])
// under the reference PID gains, the chains' forward dynamics four arms at a
// time in lanes, against the 9 arms one by one.
const ProblemSpec& PumaDrives() {
  static const ProblemSpec spec = LoadProblemFile(ARMTUNE_SOURCE_DIR "/problems/puma560-drives.toml");
  return spec;
}
void BM_RobustCandidatePumaDrives(benchmark::State& state) {
  RobustCandidate(state, PumaDrives(), ControllerKind::kPid);
}
BENCHMARK(BM_RobustCandidatePumaDrives)->Unit(benchmark::kMillisecond);
void BM_RobustPlantsAsSingleRunsPumaDrives(benchmark::State& state) {
  PlantsAsSingleRuns(state, PumaDrives(), ControllerKind::kPid);
}
BENCHMARK(BM_RobustPlantsAsSingleRunsPumaDrives)->Unit(benchmark::kMillisecond);

#ifdef ARMTUNE_MPIEXEC
// The MPI layer's overhead: a robust set-2 tune (33 training plants, 1000
// validation plants, --max-evals 600) as 2 ranks x 1 thread against
// 1 rank x 2 threads, the two alternating within each iteration so that
// both see the same machine. Target: ratio <= 1.15 (median of the
// iterations). The whole command runs, output folder and all; bytes_per_item
// is rank 0's MPI traffic over the work items it took part in (restart
// evaluations x plants + validation runs).
double RunSeconds(const std::string& cmd) {
  const auto t0 = std::chrono::steady_clock::now();
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("failed: " + cmd);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
void BM_RobustTuneSet2RanksVsThreads(benchmark::State& state) {
  const std::string dir = std::filesystem::temp_directory_path() / ("armtune_bench_mpi_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string tune = "'" ARMTUNE_BIN "' tune --set 2 --robust --max-evals 600 ";
  const std::string env = "cd '" + dir + "' && OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ";
  const std::string quiet = " >/dev/null 2>&1";
  const std::string source = "ARMTUNE_DATA_DIR='" ARMTUNE_SOURCE_DIR "' ";
  std::vector<double> threads_s, ranks_s, ratio;
  for (auto _ : state) {
    threads_s.push_back(RunSeconds(env + source + tune + "--threads 2 --out t" + quiet));
    ranks_s.push_back(RunSeconds(env + "'" ARMTUNE_MPIEXEC "' -x ARMTUNE_DATA_DIR='" ARMTUNE_SOURCE_DIR "' -np 2 " + tune +
                                 "--threads 1 --out r" + quiet));
    ratio.push_back(ranks_s.back() / threads_s.back());
    state.SetIterationTime(threads_s.back() + ranks_s.back());
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  state.counters["one_rank_two_threads_s"] = median(threads_s);
  state.counters["two_ranks_one_thread_s"] = median(ranks_s);
  state.counters["ratio"] = median(ratio);
  std::ifstream in(dir + "/r/timing.json");
  const nlohmann::json timing = nlohmann::json::parse(in);
  state.counters["mpi_bytes"] = timing["mpi_bytes"].get<double>();
  state.counters["mpi_collectives"] = timing["mpi_collectives"].get<double>();
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_RobustTuneSet2RanksVsThreads)->Iterations(3)->UseManualTime()->Unit(benchmark::kSecond);
#endif

// Identification (SPEC section 14): a seven-joint arm (the Panda, its
// drives' friction on) from 60 s of 1 kHz data, the whole of Identify: the
// filter, the base parameters, the regressor at every sample, the fits and
// the validation on the held-out quarter; and the regressor's cost per sample.
void BM_IdentifyPanda60s(benchmark::State& state) {
  const ProblemSpec spec = LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/panda.toml");
  const ChainArm& arm = *spec.Plant().chain();
  const ident::RobotLog log =
      armtune::testing::SyntheticLog(arm, armtune::testing::RandomFourier(7, 5, 0.1, 1.0, 3), 60, 1000, {0.1, 2.4e-5, 1});
  ident::IdentifySpec s;
  s.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(ident::Identify(arm, log, nullptr, s));
}
BENCHMARK(BM_IdentifyPanda60s)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kSecond)->MinTime(2);

void BM_RegressorPanda(benchmark::State& state) {
  const ProblemSpec spec = LoadProblemFile(std::string(ARMTUNE_SOURCE_DIR) + "/problems/panda.toml");
  const ChainArm& arm = *spec.Plant().chain();
  Eigen::MatrixXd y(7, ident::ParamCount(7));
  double q[7] = {0.1, -0.4, 0.3, -1.2, 0.2, 1.1, 0.5}, dq[7] = {0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.6}, ddq[7] = {1, -1, 2, 0.5, -0.3, 0.8, -2};
  for (auto _ : state) {
    ident::Regressor(arm.rigid(), 0.01, q, dq, ddq, y);
    benchmark::DoNotOptimize(y.data());
  }
}
BENCHMARK(BM_RegressorPanda);

}  // namespace

BENCHMARK_MAIN();
