#include "sim/simulator.h"

#include <cmath>

#include <fmt/format.h>

#include "common/batch_kernels.h"
#include "common/error.h"
#include "common/random.h"
#include "sim/dopri5.h"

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
// the metric accumulator and the observer.
class GridFeeder {
 public:
  GridFeeder(const MetricGrid& grid, const Controller& ctrl, MetricAccumulator& acc,
             GridObserver* obs)
      : grid_(grid), ctrl_(ctrl), acc_(acc), obs_(obs) {
    // A step's reference is constant: written into the batch once, here.
    if (ctrl.reference().is_step())
      for (int i = 0; i < 2; ++i)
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
  // 6-state interpolant; torque computed from the interpolated state.
  void FromContinuousStep(const DenseStep<6>& s, bool final) {
    const double t1 = s.t0 + s.h, tol = 1e-9 * grid_.h;
    int start = b_.n;
    while (!done() && (final || time(next_) <= t1 + tol)) {
      b_.t[b_.n] = time(next_);
      theta_[b_.n] = (b_.t[b_.n] - s.t0) / s.h;
      ++b_.n;
      ++next_;
      if (b_.n == kBatch) {
        Interpolate6(s, start);
        Flush(true);
        start = 0;
      }
    }
    Interpolate6(s, start);
  }

  // Sampled mode: grid points of sample k up to t1 (all of sample k's if
  // final) from the 4-state plant interpolant, with the held torque.
  template <class SampleOf>
  void FromSampledStep(const DenseStep<4>& s, bool final, long k, SampleOf sample_of,
                       const Vec2& x, const Vec2& tau) {
    const double t1 = s.t0 + s.h, tol = 1e-9 * grid_.h;
    while (!done() && sample_of(next_) == k && (final || time(next_) <= t1 + tol)) {
      const int j = b_.n;
      const double th = (time(next_) - s.t0) / s.h;
      b_.t[j] = time(next_);
      Vec2 qd = ctrl_.target(), dqd(0, 0), ddqd(0, 0);
      if (!ctrl_.reference().is_step()) ctrl_.reference().Eval(b_.t[j], &qd, &dqd, &ddqd);
      for (int i = 0; i < 2; ++i) {
        b_.q[i][j] = s.Eval(i, th);
        b_.dq[i][j] = s.Eval(2 + i, th);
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
    if (compute_torque) ctrl_.TorqueBatch(b_);
    acc_.Add(b_);
    if (obs_) obs_->OnBatch(b_);
    b_.n = 0;
  }

 private:
  // Horner evaluation of the interpolant for batch slots [start, b_.n).
  void Interpolate6(const DenseStep<6>& s, int start) {
    double* dst[6] = {b_.x[0], b_.x[1], b_.q[0], b_.q[1], b_.dq[0], b_.dq[1]};
    for (int i = 0; i < 6; ++i)
      kernels::Quartic(theta_ + start, b_.n - start, s.y0[i], s.p[0][i], s.p[1][i], s.p[2][i],
                       s.p[3][i], dst[i] + start);
  }

  const MetricGrid& grid_;
  const Controller& ctrl_;
  MetricAccumulator& acc_;
  GridObserver* obs_;
  long next_ = 0;
  PointBatch b_;
  alignas(64) double theta_[kBatch];
};

bool StateSane(const double* q, const double* dq, std::string* why) {
  for (int i = 0; i < 2; ++i) {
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

// kPaperStep: the right-hand side calls the paper's law directly (step
// reference, no compensation), so the hot path carries nothing of tracking.
template <bool kPaperStep>
SimResult SimulateContinuous(const TwoLinkArm& plant, const Controller& ctrl, const Vec2& q0,
                             const SimConfig& cfg, const MetricGrid& grid, GridObserver* obs) {
  MetricAccumulator acc(grid);
  GridFeeder feeder(grid, ctrl, acc, obs);
  auto rhs = [&](double t, const double* y, double* dy) {
    const Vec2 q(y[2], y[3]), dq(y[4], y[5]), z(y[0], y[1]);
    const ArmTrig trig = ArmTrig::Of(q);
    Vec2 e;
    const Vec2 tau = kPaperStep ? ctrl.PaperTorque(q, trig.c2, dq, z, &e) : ctrl.Torque(t, q, trig, dq, z, &e);
    const Vec2 ddq = plant.ForwardDynamics(trig, dq, tau);
    dy[0] = e[0];
    dy[1] = e[1];
    dy[2] = y[4];
    dy[3] = y[5];
    dy[4] = ddq[0];
    dy[5] = ddq[1];
  };
  std::array<double, 6> y{0.0, 0.0, q0[0], q0[1], 0.0, 0.0};
  std::string why;
  const double tf = cfg.duration_s;
  auto sink = [&](const DenseStep<6>& s) {
    if (!StateSane(&y[2], &y[4], &why)) return false;
    feeder.FromContinuousStep(s, s.t0 + s.h >= tf);
    return true;
  };
  Dopri5Options opt;
  opt.rtol = cfg.rtol;
  opt.atol = cfg.atol;
  opt.h_max = cfg.max_step_s;
  opt.max_rhs_evals = cfg.max_rhs_evals;
  const Dopri5Result r = IntegrateDopri5<6>(rhs, y, 0.0, tf, opt, sink);
  feeder.Flush(true);
  SimResult out;
  out.status = StatusFrom(r, why);
  out.rhs_evals = r.rhs_evals;
  out.steps = r.steps;
  out.rejected = r.rejected;
  if (out.status.ok()) out.metrics = acc.Finish();
  return out;
}

SimResult SimulateSampled(const TwoLinkArm& plant, const Controller& ctrl, const Vec2& q0,
                          const SimConfig& cfg, const MetricGrid& grid, GridObserver* obs) {
  MetricAccumulator acc(grid);
  GridFeeder feeder(grid, ctrl, acc, obs);
  const double ts = cfg.sample_time_s, tf = cfg.duration_s;
  const long last_sample = static_cast<long>(std::floor(tf / ts + 1e-9));
  // The latest sample instant at or before grid point j.
  auto sample_of = [&](long j) {
    return static_cast<long>(std::floor(static_cast<double>(j) * grid.h / ts + 1e-9));
  };
  std::array<double, 4> y{q0[0], q0[1], 0.0, 0.0};
  Vec2 x(0.0, 0.0), tau(0.0, 0.0), e(0.0, 0.0);
  auto rhs = [&](double, const double* s, double* ds) {
    const Vec2 ddq = plant.ForwardDynamics(Vec2(s[0], s[1]), Vec2(s[2], s[3]), tau);
    ds[0] = s[2];
    ds[1] = s[3];
    ds[2] = ddq[0];
    ds[3] = ddq[1];
  };
  SimResult out;
  std::string why;
  double next_h = 0.0;
  for (long k = 0; k <= last_sample && !feeder.done(); ++k) {
    const double tk = static_cast<double>(k) * ts;
    const double te = std::min(static_cast<double>(k + 1) * ts, tf);
    Vec2 qm(y[0], y[1]), dqm(y[2], y[3]);
    if (cfg.noise_q_std > 0 || cfg.noise_dq_std > 0) {
      for (int i = 0; i < 2; ++i) {
        qm[i] += cfg.noise_q_std * Gaussian(cfg.noise_seed, k, i);
        dqm[i] += cfg.noise_dq_std * Gaussian(cfg.noise_seed, k, 2 + i);
      }
    }
    tau = ctrl.Torque(tk, qm, dqm, x, &e);  // q_d, dq_d, ddq_d read at t_k, held with tau
    if (te - tk <= 1e-12 * tf) {
      // The horizon ends on this sample instant: its grid points are at y.
      DenseStep<4> here;
      here.t0 = tk;
      here.h = 1.0;
      here.y0 = y;
      feeder.FromSampledStep(here, true, k, sample_of, x, tau);
      break;
    }
    Dopri5Options opt;
    opt.rtol = cfg.rtol;
    opt.atol = cfg.atol;
    opt.h_max = cfg.max_step_s > 0 ? std::min(cfg.max_step_s, te - tk) : te - tk;
    opt.h_initial = next_h;
    opt.max_rhs_evals = cfg.max_rhs_evals - out.rhs_evals;
    auto sink = [&](const DenseStep<4>& s) {
      if (!StateSane(&y[0], &y[2], &why)) return false;
      feeder.FromSampledStep(s, s.t0 + s.h >= te, k, sample_of, x, tau);
      return true;
    };
    const Dopri5Result r = IntegrateDopri5<4>(rhs, y, tk, te, opt, sink);
    out.rhs_evals += r.rhs_evals;
    out.steps += r.steps;
    out.rejected += r.rejected;
    next_h = r.next_h;
    if (r.outcome != Dopri5Outcome::kCompleted) {
      out.status = StatusFrom(r, why);
      return out;
    }
    x += ts * e;
  }
  feeder.Flush(false);
  out.status.t = tf;
  out.metrics = acc.Finish();
  return out;
}

}  // namespace

SimResult Simulate(const TwoLinkArm& plant, const Controller& controller, const Vec2& q0,
                   const SimConfig& config, GridObserver* observer) {
  if (std::string err = config.Validate(); !err.empty()) throw InputError("[simulation] " + err);
  const MetricGrid grid = MetricGrid::For(q0, controller.reference(), config.duration_s, config.metric_step_s);
  return config.mode == SimMode::kContinuous
             ? (controller.paper_step() ? SimulateContinuous<true>(plant, controller, q0, config, grid, observer)
                                        : SimulateContinuous<false>(plant, controller, q0, config, grid, observer))
             : SimulateSampled(plant, controller, q0, config, grid, observer);
}

}  // namespace armtune
