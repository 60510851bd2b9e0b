#include "sim/simulator.h"

#include <cmath>
#include <optional>
#include <type_traits>

#include <fmt/format.h>

#include "common/batch_kernels.h"
#include "common/error.h"
#include "common/random.h"
#include "sim/dopri5.h"
#include "sim/lane_plant.h"

namespace armtune {

std::string_view ToString(SimMode mode) { return EnumToString(mode); }
bool ParseSimMode(std::string_view text, SimMode* out) { return EnumFromString(text, out); }

std::span<const EnumName<SimMode>> EnumNames(SimMode) {
  static constexpr EnumName<SimMode> kNames[] = {{SimMode::kContinuous, "continuous"}, {SimMode::kSampled, "sampled"}};
  return kNames;
}

std::string SimConfig::Validate() const {
  if (!std::isfinite(duration_s) || duration_s <= 0)
    return fmt::format("duration = {} must be a finite time > 0 s", duration_s);
  if (!std::isfinite(rtol) || rtol <= 0 || rtol >= 1)
    return fmt::format("rtol = {} must lie in (0, 1)", rtol);
  if (!std::isfinite(atol) || atol <= 0) return fmt::format("atol = {} must be > 0", atol);
  if (!std::isfinite(sample_time_s) || sample_time_s <= 0 || sample_time_s > duration_s)
    return fmt::format("sample_time = {} must lie in (0, duration = {}] s", sample_time_s, duration_s);
  if (!std::isfinite(metric_step_s) || metric_step_s <= 0 || metric_step_s > duration_s)
    return fmt::format("metric_step = {} must lie in (0, duration = {}] s", metric_step_s, duration_s);
  if (duration_s / metric_step_s > 1e7)
    return fmt::format("metric_step = {} gives {:.3g} grid points over duration = {} s; at most 1e7", metric_step_s,
                       duration_s / metric_step_s, duration_s);
  if ((mode == SimMode::kSampled || noise_q_std > 0 || noise_dq_std > 0) && duration_s / sample_time_s > 1e8)
    return fmt::format("sample_time = {} gives {:.3g} samples over duration = {} s; at most 1e8", sample_time_s,
                       duration_s / sample_time_s, duration_s);
  if (!std::isfinite(max_step_s) || max_step_s < 0)
    return fmt::format("max_step = {} must be >= 0 (0 = default)", max_step_s);
  if (max_rhs_evals < 100 || max_rhs_evals > 1'000'000'000'000)
    return fmt::format("max_rhs_evals = {} must lie in [100, 1e12]", max_rhs_evals);
  if (!(noise_q_std >= 0) || !(noise_dq_std >= 0) || !std::isfinite(noise_q_std) || !std::isfinite(noise_dq_std))
    return fmt::format("noise standard deviations ({}, {}) must be finite and >= 0", noise_q_std, noise_dq_std);
  if ((noise_q_std > 0 || noise_dq_std > 0) && mode != SimMode::kSampled)
    return "measurement noise needs mode = sampled (the sensors are read at each sample)";
  return {};
}

namespace {

constexpr double kMaxAngle = 1e3;  // rad: beyond this the arm has spun ~160 turns
constexpr double kMaxRate = 1e5;   // rad/s

// Turns integrator steps into grid points: collects them in a PointBatch,
// interpolates, and hands full batches to the controller (continuous mode),
// the metric accumulator and the observer. NJ joints; P is the plant policy
// below (it computes the batch's torques).
template <int NJ, class P>
class GridFeeder {
 public:
  using V = typename P::V;
  GridFeeder(const MetricGrid& grid, const Controller& ctrl, P& plant, MetricAccumulator& acc, GridObserver* obs)
      : grid_(grid), ctrl_(ctrl), plant_(plant), acc_(acc), obs_(obs) {
    b_.nj = NJ;
    // A step's reference is constant: written into the batch once, here.
    if (ctrl.reference().is_step())
      for (int i = 0; i < NJ; ++i)
        for (int k = 0; k < kBatch; ++k) {
          b_.qd[i][k] = ctrl.target()[i];
          b_.dqd[i][k] = 0.0;
          b_.ddqd[i][k] = 0.0;
        }
  }

  bool done() const { return next_ >= grid_.n_points; }
  long next() const { return next_; }
  double time(long j) const { return static_cast<double>(j) * grid_.h; }

  // Continuous mode: grid points up to t1 (all remaining if final) from the
  // 3 NJ-state interpolant; torque computed from the interpolated state.
  void FromContinuousStep(const DenseStep<3 * NJ>& s, bool final) {
    const double t1 = s.t0 + s.h, tol = 1e-9 * grid_.h;
    int start = b_.n;
    while (!done() && (final || time(next_) <= t1 + tol)) {
      b_.t[b_.n] = time(next_);
      theta_[b_.n] = (b_.t[b_.n] - s.t0) / s.h;
      ++b_.n;
      ++next_;
      if (b_.n == kBatch) {
        Interpolate(s, start);
        Flush(true);
        start = 0;
      }
    }
    Interpolate(s, start);
  }

  // Sampled mode: grid points of sample k up to t1 (all of sample k's if
  // final) from the 2 NJ-state plant interpolant, with the held torque.
  template <class SampleOf>
  [[gnu::always_inline]] void FromSampledStep(const DenseStep<2 * NJ>& s, bool final, long k, SampleOf sample_of,
                                              const V& x, const V& tau) {
    const double t1 = s.t0 + s.h, tol = 1e-9 * grid_.h;
    while (!done() && sample_of(next_) == k && (final || time(next_) <= t1 + tol)) {
      const int j = b_.n;
      const double th = (time(next_) - s.t0) / s.h;
      b_.t[j] = time(next_);
      V qd = ctrl_.target(), dqd = V::Zero(NJ), ddqd = V::Zero(NJ);
      if (!ctrl_.reference().is_step()) ctrl_.reference().Eval(b_.t[j], &qd, &dqd, &ddqd);
      for (int i = 0; i < NJ; ++i) {
        b_.q[i][j] = s.Eval(i, th);
        b_.dq[i][j] = s.Eval(NJ + i, th);
        b_.x[i][j] = x[i];
        b_.qd[i][j] = qd[i];
        b_.dqd[i][j] = dqd[i];
        b_.ddqd[i][j] = ddqd[i];
        b_.e[i][j] = qd[i] - b_.q[i][j];
        b_.f[i][j] = 0.0;
        b_.tau[i][j] = tau[i];
      }
      ++b_.n;
      ++next_;
      if (b_.n == kBatch) Flush(false);
    }
  }

  void Flush(bool compute_torque) {
    if (b_.n == 0) return;
    if (compute_torque) plant_.TorqueBatch(b_);
    acc_.Add(b_);
    if (obs_) obs_->OnBatch(b_);
    b_.n = 0;
  }

 private:
  // Horner evaluation of the interpolant for batch slots [start, b_.n).
  void Interpolate(const DenseStep<3 * NJ>& s, int start) {
    for (int i = 0; i < 3 * NJ; ++i) {
      double* dst = (i < NJ ? b_.x[i] : i < 2 * NJ ? b_.q[i - NJ] : b_.dq[i - 2 * NJ]) + start;
      kernels::Quartic(theta_ + start, b_.n - start, s.y0[i], s.p[0][i], s.p[1][i], s.p[2][i], s.p[3][i], dst);
    }
  }

  const MetricGrid& grid_;
  const Controller& ctrl_;
  P& plant_;
  MetricAccumulator& acc_;
  GridObserver* obs_;
  long next_ = 0;
  PointBatch b_;
  alignas(64) double theta_[kBatch];
};

// The plant policies: the built-in two-link arm (Vec2 arithmetic, closed-form
// dynamics; kPaperStep: the right-hand side calls the paper's law directly,
// so the hot path carries nothing of tracking) and a URDF chain (JVec, the
// fixed-size recursions of model/rigid_chain.h through the ChainDynamics
// workspaces of the plant and the controller's model).
template <bool kPaperStep, bool kFriction>
struct BuiltinPlant {
  using V = Vec2;
  static constexpr int kJoints = 2;
  BuiltinPlant(const TwoLinkArm& p, const Controller& c) : plant(p), ctrl(c), nominal{*c.nominal().two_link()} {}
  const TwoLinkArm& plant;
  const Controller& ctrl;
  TwoLinkNominal nominal;  // the controller's model, evaluated at the state

  // Continuous right-hand side, y = [x q dq].
  void Rhs(double t, const double* y, double* dy) {
    const Vec2 q(y[2], y[3]), dq(y[4], y[5]), z(y[0], y[1]);
    const ArmTrig trig = ArmTrig::Of(q);
    Vec2 e;
    Vec2 tau;
    if constexpr (kPaperStep) {
      tau = ctrl.PaperTorque(nominal.arm, q, trig.c2, dq, z, &e);
    } else {
      nominal.trig = trig;
      if (ctrl.shapes_integral()) {
        Vec2 dx;
        tau = ctrl.Torque(nominal, t, q, dq, z, &e, &dx);
        e = dx;  // the integrals' rate (anti-windup, integral limit)
      } else {
        tau = ctrl.Torque(nominal, t, q, dq, z, &e);
      }
    }
    const Vec2 ddq = plant.ForwardDynamicsOf<kFriction>(trig, dq, tau);
    dy[0] = e[0];
    dy[1] = e[1];
    dy[2] = y[4];
    dy[3] = y[5];
    dy[4] = ddq[0];
    dy[5] = ddq[1];
  }
  // Sampled: the plant under a held torque, s = [q dq].
  void Accel(const double* s, const Vec2& tau, double* ds) {
    const Vec2 ddq = plant.ForwardDynamicsOf<kFriction>(ArmTrig::Of(Vec2(s[0], s[1])), Vec2(s[2], s[3]), tau);
    ds[0] = s[2];
    ds[1] = s[3];
    ds[2] = ddq[0];
    ds[3] = ddq[1];
  }
  Vec2 Torque(double t, const Vec2& q, const Vec2& dq, const Vec2& x, Vec2* e, Vec2* dx) {
    if (ctrl.paper_step()) {
      const Vec2 tau = ctrl.PaperTorque(nominal.arm, q, FastCos(q[1]), dq, x, e);  // the paper's law needs cos q2 only
      *dx = *e;
      return tau;
    }
    if (ctrl.paper_torque()) {  // the same torque; anti-windup shapes the integrals' rate
      nominal.At(q);
      return ctrl.PaperTorqueAndRate(nominal, q, FastCos(q[1]), dq, x, e, dx);
    }
    nominal.At(q);
    return ctrl.Torque(nominal, t, q, dq, x, e, dx);
  }
  void TorqueBatch(PointBatch& b) { ctrl.TorqueBatch(b, nominal); }
};

template <int NJ>
struct ChainPlant {
  using V = JVec;
  static constexpr int kJoints = NJ;
  // When the controller's model is the plant itself (no [nominal], no
  // mismatch), one workspace serves both and B(q), its Cholesky factor and
  // C + G are formed once per right-hand side (CRBA + Newton-Euler in one
  // pass), for B^ f and for the forward dynamics; otherwise the controller's
  // model takes one Newton-Euler pass and the plant CRBA + Cholesky.
  ChainPlant(const Arm& plant, const Controller& c)
      : dyn(*plant.chain()), ctrl(c), nominal{Workspace(plant, c)} {}
  ChainDynamics dyn;
  std::optional<ChainDynamics> own_nominal;
  const Controller& ctrl;
  ChainNominal nominal;  // the controller's model, through `dyn` or `own_nominal`
  JVec q = JVec::Zero(NJ), dq = JVec::Zero(NJ), z = JVec::Zero(NJ), e = JVec::Zero(NJ), ddq = JVec::Zero(NJ),
       dx = JVec::Zero(NJ);

  void Rhs(double t, const double* y, double* dy) {
    for (int i = 0; i < NJ; ++i) z[i] = y[i], q[i] = y[NJ + i], dq[i] = y[2 * NJ + i];
    nominal.At(q);
    const JVec tau = ctrl.Torque(nominal, t, q, dq, z, &e, ctrl.shapes_integral() ? &dx : nullptr);
    dyn.ForwardDynamics(q, dq, tau, &ddq);
    const JVec& rate = ctrl.shapes_integral() ? dx : e;  // anti-windup, integral limit
    for (int i = 0; i < NJ; ++i) dy[i] = rate[i], dy[NJ + i] = dq[i], dy[2 * NJ + i] = ddq[i];
  }
  void Accel(const double* s, const JVec& tau, double* ds) {
    for (int i = 0; i < NJ; ++i) q[i] = s[i], dq[i] = s[NJ + i];
    dyn.ForwardDynamics(q, dq, tau, &ddq);
    for (int i = 0; i < NJ; ++i) ds[i] = s[NJ + i], ds[NJ + i] = ddq[i];
  }
  JVec Torque(double t, const JVec& qm, const JVec& dqm, const JVec& x, JVec* err, JVec* rate) {
    nominal.At(qm);
    return ctrl.Torque(nominal, t, qm, dqm, x, err, rate);
  }
  void TorqueBatch(PointBatch& b) { ctrl.TorqueBatch(b, nominal); }

 private:
  ChainDynamics& Workspace(const Arm& plant, const Controller& c) {
    if (plant.SameObject(c.nominal())) {
      dyn.share_mass(true);
      return dyn;
    }
    return own_nominal.emplace(*c.nominal().chain());
  }
};

bool StateSane(const double* q, const double* dq, int n, std::string* why) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(q[i]) || !std::isfinite(dq[i])) {
      *why = "non-finite state";
      return false;
    }
    if (std::abs(q[i]) > kMaxAngle || std::abs(dq[i]) > kMaxRate) {
      *why = fmt::format("state beyond bounds (|q| <= {:g} rad, |dq| <= {:g} rad/s)", kMaxAngle,
                         kMaxRate);
      return false;
    }
  }
  return true;
}

SimStatus StatusFrom(const Dopri5Result& r, const std::string& sink_reason) {
  SimStatus st;
  st.t = r.t;
  switch (r.outcome) {
    case Dopri5Outcome::kCompleted: break;
    case Dopri5Outcome::kStepSizeUnderflow:
      st.code = SimStatusCode::kDiverged;
      st.reason = "step size underflow";
      break;
    case Dopri5Outcome::kNonFinite:
      st.code = SimStatusCode::kDiverged;
      st.reason = "non-finite state";
      break;
    case Dopri5Outcome::kRhsBudget:
      st.code = SimStatusCode::kBudgetExceeded;
      st.reason = "RHS evaluation budget exhausted (stiff or too slow to settle)";
      break;
    case Dopri5Outcome::kStoppedBySink:
      st.code = SimStatusCode::kDiverged;
      st.reason = sink_reason;
      break;
  }
  return st;
}

// The integrator's settings for a continuous run.
Dopri5Options ContinuousOptions(const SimConfig& cfg) {
  Dopri5Options opt;
  opt.rtol = cfg.rtol;
  opt.atol = cfg.atol;
  opt.h_max = cfg.max_step_s;
  opt.max_rhs_evals = cfg.max_rhs_evals;
  return opt;
}

// A continuous run's result from its integration and its metrics (grid flushed).
SimResult ContinuousResult(const Dopri5Result& r, const std::string& why, const MetricAccumulator& acc) {
  SimResult out;
  out.status = StatusFrom(r, why);
  out.rhs_evals = r.rhs_evals;
  out.steps = r.steps;
  out.rejected = r.rejected;
  if (out.status.ok()) out.metrics = acc.Finish();
  return out;
}

template <class P>
SimResult SimulateContinuous(P& plant, const Controller& ctrl, const typename P::V& q0, const SimConfig& cfg,
                             const MetricGrid& grid, GridObserver* obs) {
  constexpr int NJ = P::kJoints;
  MetricAccumulator acc(grid);
  GridFeeder<NJ, P> feeder(grid, ctrl, plant, acc, obs);
  auto rhs = [&](double t, const double* y, double* dy) { plant.Rhs(t, y, dy); };
  std::array<double, 3 * NJ> y{};
  for (int i = 0; i < NJ; ++i) y[NJ + i] = q0[i];
  std::string why;
  const double tf = cfg.duration_s;
  auto sink = [&](const DenseStep<3 * NJ>& s) {
    if (!StateSane(&y[NJ], &y[2 * NJ], NJ, &why)) return false;
    feeder.FromContinuousStep(s, s.t0 + s.h >= tf);
    return true;
  };
  const Dopri5Result r = IntegrateDopri5<3 * NJ>(rhs, y, 0.0, tf, ContinuousOptions(cfg), sink);
  feeder.Flush(true);
  return ContinuousResult(r, why, acc);
}

// Sampled mode, shared by the single run and the lanes. What the controller
// reads at sample k: the state y = [q dq], with the configured noise.
template <int NJ, class V>
[[gnu::always_inline]] inline void MeasuredState(const std::array<double, 2 * NJ>& y, const SimConfig& cfg, long k,
                                                 V* qm, V* dqm) {
  for (int i = 0; i < NJ; ++i) (*qm)[i] = y[i], (*dqm)[i] = y[NJ + i];
  if (cfg.noise_q_std > 0 || cfg.noise_dq_std > 0) {
    for (int i = 0; i < NJ; ++i) {
      (*qm)[i] += cfg.noise_q_std * Gaussian(cfg.noise_seed, k, i);
      (*dqm)[i] += cfg.noise_dq_std * Gaussian(cfg.noise_seed, k, NJ + i);
    }
  }
}
// The integrator's settings for the sample [tk, te], its first step the
// last sample's next one, its budget what the run has left.
Dopri5Options SampleOptions(const SimConfig& cfg, double tk, double te, double next_h, long rhs_used) {
  Dopri5Options opt;
  opt.rtol = cfg.rtol;
  opt.atol = cfg.atol;
  opt.h_max = cfg.max_step_s > 0 ? std::min(cfg.max_step_s, te - tk) : te - tk;
  opt.h_initial = next_h;
  opt.max_rhs_evals = cfg.max_rhs_evals - rhs_used;
  return opt;
}
// The latest sample instant at or before grid point j.
struct SampleOf {
  double h, ts;
  long operator()(long j) const { return static_cast<long>(std::floor(static_cast<double>(j) * h / ts + 1e-9)); }
};
// SPEC section 11: I_{k+1} from the values at t_k.
template <class V>
void IntegralAfterSample(const Controller& ctrl, const V& e, const V& dx, double ts, V* x) {
  if (ctrl.shapes_integral())
    ctrl.StepIntegral(x, dx, ts);
  else
    *x += ts * e;
}
// The horizon ends on a sample instant: its grid points are at y.
template <size_t N>
DenseStep<static_cast<int>(N)> AtInstant(double tk, const std::array<double, N>& y) {
  DenseStep<static_cast<int>(N)> here;
  here.t0 = tk;
  here.h = 1.0;
  here.y0 = y;
  return here;
}
// One sample's integration into the run's counts; false (and the run's
// status set) unless it completed.
[[gnu::always_inline]] inline bool AddSample(const Dopri5Result& r, const std::string& why, SimResult* out,
                                             double* next_h) {
  out->rhs_evals += r.rhs_evals;
  out->steps += r.steps;
  out->rejected += r.rejected;
  *next_h = r.next_h;
  if (r.outcome == Dopri5Outcome::kCompleted) return true;
  out->status = StatusFrom(r, why);
  return false;
}
long LastSample(const SimConfig& cfg) {
  return static_cast<long>(std::floor(cfg.duration_s / cfg.sample_time_s + 1e-9));
}

template <class P>
SimResult SimulateSampled(P& plant, const typename P::V& q0, const SimConfig& cfg, const MetricGrid& grid,
                          const Controller& ctrl, GridObserver* obs) {
  using V = typename P::V;
  constexpr int NJ = P::kJoints;
  MetricAccumulator acc(grid);
  GridFeeder<NJ, P> feeder(grid, ctrl, plant, acc, obs);
  const double ts = cfg.sample_time_s, tf = cfg.duration_s;
  const long last_sample = LastSample(cfg);
  const SampleOf sample_of{grid.h, ts};
  std::array<double, 2 * NJ> y{};
  for (int i = 0; i < NJ; ++i) y[i] = q0[i];
  V x = V::Zero(NJ), tau = V::Zero(NJ), e = V::Zero(NJ), dx = V::Zero(NJ), qm = V::Zero(NJ), dqm = V::Zero(NJ);
  auto rhs = [&](double, const double* s, double* ds) { plant.Accel(s, tau, ds); };
  SimResult out;
  std::string why;
  double next_h = 0.0;
  for (long k = 0; k <= last_sample && !feeder.done(); ++k) {
    const double tk = static_cast<double>(k) * ts;
    const double te = std::min(static_cast<double>(k + 1) * ts, tf);
    MeasuredState<NJ>(y, cfg, k, &qm, &dqm);
    tau = plant.Torque(tk, qm, dqm, x, &e, &dx);  // q_d, dq_d, ddq_d read at t_k, held with tau
    if (te - tk <= 1e-12 * tf) {
      feeder.FromSampledStep(AtInstant(tk, y), true, k, sample_of, x, tau);
      break;
    }
    const Dopri5Options opt = SampleOptions(cfg, tk, te, next_h, out.rhs_evals);
    auto sink = [&](const DenseStep<2 * NJ>& s) {
      if (!StateSane(&y[0], &y[NJ], NJ, &why)) return false;
      feeder.FromSampledStep(s, s.t0 + s.h >= te, k, sample_of, x, tau);
      return true;
    };
    const Dopri5Result r = IntegrateDopri5<2 * NJ>(rhs, y, tk, te, opt, sink);
    if (!AddSample(r, why, &out, &next_h)) return out;
    IntegralAfterSample(ctrl, e, dx, ts, &x);
  }
  feeder.Flush(false);
  out.status.t = tf;
  out.metrics = acc.Finish();
  return out;
}

template <class P>
SimResult Run(P& plant, const Controller& controller, const typename P::V& q0, const SimConfig& config,
              GridObserver* observer) {
  const MetricGrid grid = MetricGrid::For(q0, controller.reference(), config.duration_s, config.metric_step_s);
  return config.mode == SimMode::kContinuous ? SimulateContinuous(plant, controller, q0, config, grid, observer)
                                             : SimulateSampled(plant, q0, config, grid, controller, observer);
}

// Up to kLanes built-in arms under one controller with the paper's step law,
// continuous mode, their right-hand sides in lanes (sim/lane_plant.h). Each
// arm keeps its own integration (Dopri5Stepper: its own steps, rejections
// and end), its own grid and metrics; the lanes only share the right-hand
// side's arithmetic, so every result equals SimulateContinuous's on its arm
// bit for bit. A lane whose run has ended idles until the others end.
struct ContinuousLane {
  using P = BuiltinPlant<true, false>;
  ContinuousLane(const TwoLinkArm& arm, const Controller& ctrl, const Vec2& q0, const MetricGrid& grid,
                 const Dopri5Options& opt, double tf)
      : plant(arm, ctrl), acc(grid), feeder(grid, ctrl, plant, acc, nullptr), stepper(work, y, 0.0, tf, opt), tf_(tf) {
    y[2] = q0[0];
    y[3] = q0[1];
  }
  bool Sink() {
    if (!StateSane(&y[2], &y[4], 2, &why)) return false;
    const DenseStep<6>& s = stepper.dense();
    feeder.FromContinuousStep(s, s.t0 + s.h >= tf_);
    return true;
  }
  SimResult Finish() {
    feeder.Flush(true);
    return ContinuousResult(stepper.result(), why, acc);
  }
  P plant;
  MetricAccumulator acc;
  GridFeeder<2, P> feeder;
  std::array<double, 6> y{};  // before stepper, which refers to it
  Dopri5Work<6> work;
  Dopri5Stepper<6> stepper;
  std::string why;
  double tf_;
};

void SimulateContinuousLanes(const TwoLinkArm* const* arms, int n, const Controller& ctrl, const Vec2& q0,
                             const SimConfig& cfg, SimResult* out) {
  const MetricGrid grid = MetricGrid::For(JVec(q0), ctrl.reference(), cfg.duration_s, cfg.metric_step_s);
  const Dopri5Options opt = ContinuousOptions(cfg);
  const PaperLawLanes law = PaperLawLanes::Of(ctrl, arms, n);
  std::optional<ContinuousLane> lane[kLanes];
  for (int k = 0; k < n; ++k) lane[k].emplace(*arms[k], ctrl, q0, grid, opt, cfg.duration_s);
  alignas(32) double yin[6][kLanes], kout[6][kLanes];
  for (int k = 0; k < kLanes; ++k)
    for (int i = 0; i < 6; ++i) yin[i][k] = lane[k < n ? k : 0]->y[i];
  PaperLawRhsLanes(law, yin, kout);
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < 6; ++i) lane[k]->stepper.k(1)[i] = kout[i][k];
    lane[k]->stepper.Start();
  }
  bool active[kLanes] = {};
  auto stage = [&](auto s) {
    for (int k = 0; k < n; ++k) {
      if (!active[k]) continue;
      double ts;
      const double* ys;
      lane[k]->stepper.template StageInput<s()>(&ts, &ys);
      for (int i = 0; i < 6; ++i) yin[i][k] = ys[i];
    }
    PaperLawRhsLanes(law, yin, kout);  // an idle lane recomputes its last input, unused
    for (int k = 0; k < n; ++k)
      if (active[k])
        for (int i = 0; i < 6; ++i) lane[k]->stepper.k(s())[i] = kout[i][k];
  };
  for (;;) {
    bool any = false;
    for (int k = 0; k < n; ++k) {
      Dopri5Stepper<6>& st = lane[k]->stepper;
      active[k] = !st.finished() && st.BeginAttempt();
      any = any || active[k];
    }
    if (!any) break;
    stage(std::integral_constant<int, 2>{});
    stage(std::integral_constant<int, 3>{});
    stage(std::integral_constant<int, 4>{});
    stage(std::integral_constant<int, 5>{});
    stage(std::integral_constant<int, 6>{});
    stage(std::integral_constant<int, 7>{});
    for (int k = 0; k < n; ++k)
      if (active[k] && lane[k]->stepper.EndAttempt()) lane[k]->stepper.Advance(lane[k]->Sink());
  }
  for (int k = 0; k < n; ++k) out[k] = lane[k]->Finish();
}

// Up to kLanes chain arms of NJ joints under one controller, sampled mode.
// Each arm runs SimulateSampled's loop on its own (its samples, controller
// output, Dormand-Prince steps and rejections, grid and metrics), as a
// state machine that asks for one right-hand side at a time; the lanes
// share the forward dynamics' arithmetic (rigid::ForwardDynamicsLanes), so
// every result equals SimulateSampled's on its arm bit for bit.
template <int NJ>
class SampledChainLane {
 public:
  static constexpr int N = 2 * NJ;
  SampledChainLane(const Arm& arm, const Controller& ctrl, const JVec& q0, const MetricGrid& grid, const SimConfig& cfg)
      : plant_(arm, ctrl), ctrl_(ctrl), cfg_(cfg), acc_(grid), feeder_(grid, ctrl, plant_, acc_, nullptr),
        sample_of_{grid.h, cfg.sample_time_s}, last_sample_(LastSample(cfg)) {
    for (int i = 0; i < NJ; ++i) y_[i] = q0[i];
    BeginSample();
  }
  // Whether the lane waits for a right-hand side (else its run has ended).
  bool wants() const { return out_ != nullptr; }
  // Its input into lane k: the state and the held torque.
  void Input(int k, double (*q)[kLanes], double (*dq)[kLanes], double (*tau)[kLanes]) const {
    for (int i = 0; i < NJ; ++i) q[i][k] = in_[i], dq[i][k] = in_[NJ + i], tau[i][k] = tau_[i];
  }
  // The right-hand side for that input, from lane k of ddq.
  void Deliver(int k, const double (*ddq)[kLanes]) {
    for (int i = 0; i < NJ; ++i) out_[i] = in_[NJ + i], out_[NJ + i] = ddq[i][k];
    Dopri5Stepper<N>& st = *stepper_;
    if (stage_ == 1) {
      st.Start();
      Attempt();
      return;
    }
    if (stage_ < 7) {
      Stage(stage_ + 1);
      return;
    }
    if (st.EndAttempt()) {
      const DenseStep<N>& s = st.dense();
      const bool ok = StateSane(&y_[0], &y_[NJ], NJ, &why_);
      if (ok) feeder_.FromSampledStep(s, s.t0 + s.h >= te_, k_, sample_of_, x_, tau_);
      st.Advance(ok);
    }
    if (st.finished())
      EndSample();
    else
      Attempt();
  }
  SimResult result() && { return std::move(res_); }

 private:
  // Sample k_'s controller output and integration, or the run's end.
  void BeginSample() {
    out_ = nullptr;
    const double ts = cfg_.sample_time_s, tf = cfg_.duration_s;
    if (k_ > last_sample_ || feeder_.done()) return Complete();
    const double tk = static_cast<double>(k_) * ts;
    te_ = std::min(static_cast<double>(k_ + 1) * ts, tf);
    MeasuredState<NJ>(y_, cfg_, k_, &qm_, &dqm_);
    tau_ = plant_.Torque(tk, qm_, dqm_, x_, &e_, &dx_);
    if (te_ - tk <= 1e-12 * tf) {
      feeder_.FromSampledStep(AtInstant(tk, y_), true, k_, sample_of_, x_, tau_);
      return Complete();
    }
    opt_ = SampleOptions(cfg_, tk, te_, next_h_, res_.rhs_evals);
    stepper_.emplace(work_, y_, tk, te_, opt_);
    stage_ = 1;
    in_ = y_.data();
    out_ = stepper_->k(1);
  }
  void Attempt() {
    if (stepper_->BeginAttempt())
      Stage(2);
    else
      EndSample();
  }
  void Stage(int s) {
    double t;
    Dopri5Stepper<N>& st = *stepper_;
    switch (s) {
      case 2: st.template StageInput<2>(&t, &in_); break;
      case 3: st.template StageInput<3>(&t, &in_); break;
      case 4: st.template StageInput<4>(&t, &in_); break;
      case 5: st.template StageInput<5>(&t, &in_); break;
      case 6: st.template StageInput<6>(&t, &in_); break;
      default: st.template StageInput<7>(&t, &in_); break;
    }
    stage_ = s;
    out_ = st.k(s);
  }
  void EndSample() {
    if (!AddSample(stepper_->result(), why_, &res_, &next_h_)) {
      out_ = nullptr;
      return;
    }
    IntegralAfterSample(ctrl_, e_, dx_, cfg_.sample_time_s, &x_);
    ++k_;
    BeginSample();
  }
  void Complete() {
    feeder_.Flush(false);
    res_.status.t = cfg_.duration_s;
    res_.metrics = acc_.Finish();
    out_ = nullptr;
  }

  ChainPlant<NJ> plant_;
  const Controller& ctrl_;
  const SimConfig& cfg_;
  MetricAccumulator acc_;
  GridFeeder<NJ, ChainPlant<NJ>> feeder_;
  SampleOf sample_of_;
  long last_sample_, k_ = 0;
  std::array<double, N> y_{};
  JVec x_ = JVec::Zero(NJ), tau_ = JVec::Zero(NJ), e_ = JVec::Zero(NJ), dx_ = JVec::Zero(NJ), qm_ = JVec::Zero(NJ),
       dqm_ = JVec::Zero(NJ);
  double te_ = 0, next_h_ = 0;
  Dopri5Options opt_;
  Dopri5Work<N> work_;
  std::optional<Dopri5Stepper<N>> stepper_;
  int stage_ = 0;
  const double* in_ = nullptr;
  double* out_ = nullptr;  // where the awaited right-hand side goes; null once the run has ended
  std::string why_;
  SimResult res_;
};

template <int NJ>
void SimulateSampledChainLanes(const Arm* const* arms, int n, const Controller& ctrl, const JVec& q0,
                               const SimConfig& cfg, SimResult* out) {
  const MetricGrid grid = MetricGrid::For(q0, ctrl.reference(), cfg.duration_s, cfg.metric_step_s);
  const RigidChain* chains[kLanes];
  const JointDrives* drives[kLanes];
  for (int k = 0; k < n; ++k) chains[k] = &arms[k]->chain()->rigid(), drives[k] = &arms[k]->chain()->drives();
  const rigid::ChainLanes lanes = rigid::ChainLanes::Of(chains, drives, n);
  std::optional<SampledChainLane<NJ>> lane[kLanes];
  for (int k = 0; k < n; ++k) lane[k].emplace(*arms[k], ctrl, q0, grid, cfg);
  // A lane without a run (k >= n, or ended) computes its last input again, unused.
  alignas(32) double q[NJ][kLanes] = {}, dq[NJ][kLanes] = {}, tau[NJ][kLanes] = {}, ddq[NJ][kLanes];
  bool wants[kLanes] = {};
  for (;;) {
    bool any = false;
    for (int k = 0; k < n; ++k) {
      wants[k] = lane[k]->wants();
      if (wants[k]) lane[k]->Input(k, q, dq, tau);
      any = any || wants[k];
    }
    if (!any) break;
    rigid::ForwardDynamicsLanes(lanes, q, dq, tau, ddq);
    for (int k = 0; k < n; ++k)
      if (wants[k]) lane[k]->Deliver(k, ddq);
  }
  for (int k = 0; k < n; ++k) out[k] = std::move(*lane[k]).result();
}

template <int NJ>
SimResult RunChain(const Arm& plant, const Controller& controller, const JVec& q0, const SimConfig& config,
                   GridObserver* observer) {
  ChainPlant<NJ> p(plant, controller);
  return Run(p, controller, q0, config, observer);
}

}  // namespace

std::vector<SimResult> SimulateEach(std::span<const Arm* const> plants, const Controller& controller, const JVec& q0,
                                    const SimConfig& config) {
  if (std::string err = config.Validate(); !err.empty()) throw InputError("[simulation] " + err);
  // Which lanes can run a plant (under this controller), or none.
  enum class Lanes { kNone, kPaperContinuous, kChainSampled };
  auto lanes_for = [&](const Arm& a) {
    if (const TwoLinkArm* two = a.two_link())
      return config.mode == SimMode::kContinuous && q0.size() == 2 && PaperLawLanes::Fits(controller, *two, *two)
                 ? Lanes::kPaperContinuous
                 : Lanes::kNone;
    const ChainArm* chain = a.chain();
    return chain && !chain->kdl_solvers() && config.mode == SimMode::kSampled && q0.size() == a.joints() &&
                   controller.joints() == a.joints() && controller.nominal().chain() != nullptr
               ? Lanes::kChainSampled
               : Lanes::kNone;
  };
  // Whether b can share a group with a (the lanes' own conditions).
  auto joins = [&](const Arm& a, const Arm& b, Lanes kind) {
    if (kind == Lanes::kPaperContinuous) return PaperLawLanes::Fits(controller, *b.two_link(), *a.two_link());
    return a.joints() == b.joints() && a.chain()->rigid().g == b.chain()->rigid().g;
  };
  std::vector<SimResult> out(plants.size());
  const Arm* group[kLanes];
  int n = 0;
  Lanes kind = Lanes::kNone;
  size_t first = 0;  // index of group[0]
  auto flush = [&] {
    if (n == 1) {
      out[first] = Simulate(*group[0], controller, q0, config);
    } else if (n > 1 && kind == Lanes::kPaperContinuous) {
      const TwoLinkArm* two[kLanes];
      for (int k = 0; k < n; ++k) two[k] = group[k]->two_link();
      SimulateContinuousLanes(two, n, controller, Vec2(q0), config, &out[first]);
    } else if (n > 1) {
      auto run = [&](auto nj) { SimulateSampledChainLanes<nj()>(group, n, controller, q0, config, &out[first]); };
      switch (group[0]->joints()) {
        case 1: run(std::integral_constant<int, 1>{}); break;
        case 2: run(std::integral_constant<int, 2>{}); break;
        case 3: run(std::integral_constant<int, 3>{}); break;
        case 4: run(std::integral_constant<int, 4>{}); break;
        case 5: run(std::integral_constant<int, 5>{}); break;
        case 6: run(std::integral_constant<int, 6>{}); break;
        case 7: run(std::integral_constant<int, 7>{}); break;
        default: throw std::logic_error("SimulateEach: unsupported joint count");
      }
    }
    n = 0;
  };
  for (size_t k = 0; k < plants.size(); ++k) {
    const Lanes own = lanes_for(*plants[k]);
    if (n > 0 && (own != kind || !joins(*group[0], *plants[k], kind))) flush();
    if (own == Lanes::kNone) {
      out[k] = Simulate(*plants[k], controller, q0, config);
      continue;
    }
    if (n == 0) first = k, kind = own;
    group[n++] = plants[k];
    if (n == kLanes) flush();
  }
  flush();
  return out;
}

// The one place that picks the plant policy by the kind of arm.
SimResult Simulate(const Arm& plant, const Controller& controller, const JVec& q0, const SimConfig& config,
                   GridObserver* observer) {
  if (std::string err = config.Validate(); !err.empty()) throw InputError("[simulation] " + err);
  if (controller.joints() != plant.joints() || q0.size() != plant.joints() ||
      (plant.two_link() == nullptr) != (controller.nominal().two_link() == nullptr))
    throw std::logic_error("Simulate: the arm, its controller's model and q0 disagree on the arm or on N");
  if (const TwoLinkArm* two = plant.two_link()) {
    const Vec2 q(q0);
    // The policy is fixed per run: the paper's law or the general one, with
    // or without the drives' friction term.
    auto run = [&](auto paper, auto friction) {
      BuiltinPlant<decltype(paper)::value, decltype(friction)::value> p(*two, controller);
      return Run(p, controller, q, config, observer);
    };
    using T = std::true_type;
    using F = std::false_type;
    if (controller.paper_step()) return two->has_friction() ? run(T{}, T{}) : run(T{}, F{});
    return two->has_friction() ? run(F{}, T{}) : run(F{}, F{});
  }
  switch (plant.joints()) {
    case 1: return RunChain<1>(plant, controller, q0, config, observer);
    case 2: return RunChain<2>(plant, controller, q0, config, observer);
    case 3: return RunChain<3>(plant, controller, q0, config, observer);
    case 4: return RunChain<4>(plant, controller, q0, config, observer);
    case 5: return RunChain<5>(plant, controller, q0, config, observer);
    case 6: return RunChain<6>(plant, controller, q0, config, observer);
    case 7: return RunChain<7>(plant, controller, q0, config, observer);
  }
  throw std::logic_error("Simulate: unsupported joint count");
}

}  // namespace armtune
