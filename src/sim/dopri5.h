// Adaptive Dormand-Prince 5(4) with dense output, written to match MATLAB's
// ode45 step for step: the same tableau, the same error norm
//   err = h * max_i |sum_j E_j k_ji| / max(|y_i|, |y_new_i|, atol/rtol),
// accepted when err <= rtol, the same step-size rules (growth <= 5x, shrink
// >= 0.1x on the first rejection, then halving, no growth after a rejection),
// the same initial-step guess, MaxStep = 0.1 |tf - t0| by default, and the
// same 4th-order interpolant (ntrp45).
//
// Why not Boost.Odeint's runge_kutta_dopri5 (which the tests use as the
// independent second integrator): (1) its error norm and step control are
// not ode45's, and the paper's loose-tolerance chattering depends on them;
// (2) its calc_state recomputes seven divisions per interpolated point and
// hides the stage derivatives, while here each accepted step hands the sink
// the interpolant as polynomial coefficients, so the 10 001-point metric grid
// is a vectorizable Horner loop. tests/bench measures the difference.
//
// Header-only because it is a template over the state size N and the
// right-hand side / sink callables; nothing here allocates.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include "common/fast_math.h"

namespace armtune {

struct Dopri5Options {
  double rtol = 1e-3;        // relative tolerance (ode45 RelTol), > 0
  double atol = 1e-6;        // absolute tolerance (ode45 AbsTol), > 0
  double h_max = 0.0;        // largest step [s]; 0 = 0.1 |tf - t0| (ode45 MaxStep)
  double h_initial = 0.0;    // first step [s]; 0 = ode45's initial-step guess
  long max_rhs_evals = 0;    // stop with kRhsBudget past this many; 0 = unlimited
};

enum class Dopri5Outcome {
  kCompleted,          // reached tf
  kStepSizeUnderflow,  // the step fell below 16 eps(t) (ode45's failure mode)
  kNonFinite,          // the state became NaN/inf and no smaller step helped
  kRhsBudget,          // max_rhs_evals would be exceeded
  kStoppedBySink,      // the sink returned false
};

struct Dopri5Result {
  Dopri5Outcome outcome = Dopri5Outcome::kCompleted;
  double t = 0.0;             // time reached [s]
  long rhs_evals = 0;         // right-hand-side evaluations, the initial one included
  long steps = 0;             // accepted steps
  long rejected = 0;          // rejected step attempts
  double next_h = 0.0;        // the step size the integrator would try next
};

// One accepted step [t0, t0 + h] and its interpolant, for theta in [0, 1]:
//   y(t0 + theta h) = y0 + theta (p[0] + theta (p[1] + theta (p[2] + theta p[3])))
template <int N>
struct DenseStep {
  double t0 = 0.0;
  double h = 0.0;
  std::array<double, N> y0{};
  std::array<std::array<double, N>, 4> p{};
  double Eval(int i, double theta) const {
    return y0[i] + theta * (p[0][i] + theta * (p[1][i] + theta * (p[2][i] + theta * p[3][i])));
  }
};

namespace dopri5_detail {
// Butcher tableau of Dormand & Prince (1980); b = row 7 (first same as last).
inline constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
inline constexpr double a21 = 1.0 / 5;
inline constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
inline constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
inline constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                        a54 = -212.0 / 729;
inline constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247,
                        a64 = 49.0 / 176, a65 = -5103.0 / 18656;
inline constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192,
                        a75 = -2187.0 / 6784, a76 = 11.0 / 84;
// Error estimate coefficients (5th minus 4th order solution).
inline constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920,
                        e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;
// ntrp45 interpolation matrix: rows = stages 1..7 (stage 2 is zero), cols = theta^1..theta^4.
inline constexpr double bi[7][4] = {
    {1.0, -183.0 / 64, 37.0 / 12, -145.0 / 128},
    {0.0, 0.0, 0.0, 0.0},
    {0.0, 1500.0 / 371, -1000.0 / 159, 1000.0 / 371},
    {0.0, -125.0 / 32, 125.0 / 12, -375.0 / 64},
    {0.0, 9477.0 / 3392, -729.0 / 106, 25515.0 / 6784},
    {0.0, -11.0 / 7, 11.0 / 3, -55.0 / 28},
    {0.0, 3.0 / 2, -4.0, 5.0 / 2},
};
inline double Eps(double t) {
  const double a = std::abs(t);
  return std::nextafter(a, std::numeric_limits<double>::infinity()) - a;
}
}  // namespace dopri5_detail

// One integration as a state machine, so that several integrations can
// advance together (the simulator's lanes: one plant each, their right-hand
// sides evaluated at once) while each takes exactly the steps, and computes
// exactly the numbers, it would take alone (IntegrateDopri5 below). A
// driver calls the members of each in this order:
//   construct (on a Dopri5Work); rhs(t0, y) into k(1); Start();
//   while (!finished()) {
//     if (!BeginAttempt()) break;                 // RHS budget exhausted
//     for S = 2..7: StageInput<S>(&t, &y); rhs(t, y) into k(S);
//     if (EndAttempt()) Advance(sink(dense()));   // accepted
//   }
// The stage derivatives, stage states and the interpolant of one
// integration: apart from the stepper's scalars, because the right-hand
// side receives pointers into these, and the stepper's own state (in
// registers) should not be seen to escape with them.
template <int N>
struct Dopri5Work {
  std::array<std::array<double, N>, 7> k{};
  std::array<double, N> ytmp{}, ynew{};
  DenseStep<N> dense;
};

template <int N>
class Dopri5Stepper {
 public:
  using State = std::array<double, N>;
  Dopri5Stepper(Dopri5Work<N>& work, State& y, double t0, double tf, const Dopri5Options& opt)
      : k_(work.k), ytmp_(work.ytmp), ynew_(work.ynew), dense_(work.dense), y_(y), opt_(opt), t_(t0), tf_(tf), span_(tf - t0),
        h_max_(opt.h_max > 0 ? std::min(opt.h_max, span_) : 0.1 * span_), threshold_(opt.atol / opt.rtol) {
    res_.rhs_evals = 1;  // k(1) at t0, the caller's
  }

  double* k(int stage) { return k_[stage - 1].data(); }
  double t() const { return t_; }
  bool finished() const { return finished_; }
  const Dopri5Result& result() const { return res_; }
  const DenseStep<N>& dense() const { return dense_; }

  // The first step size, from k(1) (ode45's guess unless opt.h_initial).
  [[gnu::always_inline]] void Start() {
    absh_ = std::min(h_max_, span_);
    if (opt_.h_initial > 0) {
      absh_ = std::min(absh_, opt_.h_initial);
    } else {
      double rh = 0.0;
      for (int i = 0; i < N; ++i) rh = std::max(rh, std::abs(k_[0][i]) / std::max(std::abs(y_[i]), threshold_));
      rh /= 0.8 * FastPowNonNeg(opt_.rtol, kPow);
      if (absh_ * rh > 1.0) absh_ = 1.0 / rh;
    }
    absh_ = std::max(absh_, 16.0 * dopri5_detail::Eps(t_));
    new_step_ = true;
  }

  // Sets up an attempt; false (and finished) when the RHS budget would be exceeded.
  [[gnu::always_inline]] bool BeginAttempt() {
    if (new_step_) {
      h_min_ = 16.0 * dopri5_detail::Eps(t_);
      absh_ = std::min(h_max_, std::max(h_min_, absh_));
      h_ = absh_;
      if (1.1 * absh_ >= std::abs(tf_ - t_)) {
        h_ = tf_ - t_;
        absh_ = std::abs(h_);
        done_ = true;
      }
      no_failed_ = true;
      new_step_ = false;
    }
    if (opt_.max_rhs_evals > 0 && res_.rhs_evals + 6 > opt_.max_rhs_evals) {
      res_.outcome = Dopri5Outcome::kRhsBudget;
      res_.t = t_;
      finished_ = true;
      return false;
    }
    return true;
  }

  // The time and state at which stage S (2..7) evaluates the right-hand side.
  template <int S>
  [[gnu::always_inline]] void StageInput(double* ts, const double** ys) {
    using namespace dopri5_detail;
    static_assert(S >= 2 && S <= 7);
    const State &k1 = k_[0], &k2 = k_[1], &k3 = k_[2], &k4 = k_[3], &k5 = k_[4], &k6 = k_[5];
    const double h = h_;
    *ys = ytmp_.data();
    if constexpr (S == 2) {
      for (int i = 0; i < N; ++i) ytmp_[i] = y_[i] + h * (a21 * k1[i]);
      *ts = t_ + c2 * h;
    } else if constexpr (S == 3) {
      for (int i = 0; i < N; ++i) ytmp_[i] = y_[i] + h * (a31 * k1[i] + a32 * k2[i]);
      *ts = t_ + c3 * h;
    } else if constexpr (S == 4) {
      for (int i = 0; i < N; ++i) ytmp_[i] = y_[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
      *ts = t_ + c4 * h;
    } else if constexpr (S == 5) {
      for (int i = 0; i < N; ++i) ytmp_[i] = y_[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
      *ts = t_ + c5 * h;
    } else if constexpr (S == 6) {
      for (int i = 0; i < N; ++i)
        ytmp_[i] = y_[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
      tnew_ = done_ ? tf_ : t_ + h;
      h_ = tnew_ - t_;
      *ts = tnew_;
    } else {  // the new state, at which k7 (the next step's k1) is evaluated
      for (int i = 0; i < N; ++i)
        ynew_[i] = y_[i] + h * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
      *ts = tnew_;
      *ys = ynew_.data();
    }
  }

  // After k(7): true if the step is accepted (dense() is then its
  // interpolant); false if rejected (retry: BeginAttempt again) or failed
  // (finished()).
  [[gnu::always_inline]] bool EndAttempt() {
    using namespace dopri5_detail;
    res_.rhs_evals += 6;
    const State &k1 = k_[0], &k3 = k_[2], &k4 = k_[3], &k5 = k_[4], &k6 = k_[5], &k7 = k_[6];
    bool finite = true;
    double num = 0.0;
    for (int i = 0; i < N; ++i) {
      const double ei = e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i];
      const double scale = std::max(std::max(std::abs(y_[i]), std::abs(ynew_[i])), threshold_);
      num = std::max(num, std::abs(ei) / scale);
      finite = finite && std::isfinite(ynew_[i]) && std::isfinite(k7[i]);
    }
    err_ = absh_ * num;
    if (finite && err_ <= opt_.rtol) {
      ++res_.steps;
      const double h = h_;
      dense_.t0 = t_;
      dense_.h = h;
      dense_.y0 = y_;
      for (int m = 0; m < 4; ++m)
        for (int i = 0; i < N; ++i)
          dense_.p[m][i] = h * (bi[0][m] * k1[i] + bi[2][m] * k3[i] + bi[3][m] * k4[i] + bi[4][m] * k5[i] +
                                bi[5][m] * k6[i] + bi[6][m] * k7[i]);
      if (no_failed_) {
        const double temp = 1.25 * FastPowNonNeg(err_ / opt_.rtol, kPow);
        absh_ = temp > 0.2 ? absh_ / temp : 5.0 * absh_;
      }
      t_ = tnew_;
      y_ = ynew_;
      k_[0] = k7;
      return true;
    }
    ++res_.rejected;
    if (absh_ <= h_min_) {
      res_.outcome = finite ? Dopri5Outcome::kStepSizeUnderflow : Dopri5Outcome::kNonFinite;
      res_.t = t_;
      finished_ = true;
      return false;
    }
    if (no_failed_ && finite) {
      no_failed_ = false;
      absh_ = std::max(h_min_, absh_ * std::max(0.1, 0.8 * FastPowNonNeg(opt_.rtol / err_, kPow)));
    } else {
      no_failed_ = false;
      absh_ = std::max(h_min_, (finite ? 0.5 : 0.1) * absh_);
    }
    h_ = absh_;
    done_ = false;
    return false;
  }

  // After an accepted step, with the sink's answer for it.
  [[gnu::always_inline]] void Advance(bool sink_ok) {
    new_step_ = true;
    if (!sink_ok) {
      res_.outcome = Dopri5Outcome::kStoppedBySink;
      res_.t = t_;
      res_.next_h = absh_;
      finished_ = true;
    } else if (done_) {
      res_.t = t_;
      res_.next_h = absh_;
      finished_ = true;
    }
  }

 private:
  static constexpr double kPow = 1.0 / 5;
  std::array<State, 7>& k_;
  State &ytmp_, &ynew_;
  DenseStep<N>& dense_;
  State& y_;
  const Dopri5Options& opt_;
  double t_, tf_, span_, h_max_, threshold_;
  double absh_ = 0.0, h_ = 0.0, h_min_ = 0.0, tnew_ = 0.0, err_ = 0.0;
  bool done_ = false, no_failed_ = true, new_step_ = true, finished_ = false;
  Dopri5Result res_;
};

// Integrates dy/dt = rhs(t, y) from t0 to tf (tf > t0), updating y in place.
//   rhs(double t, const double* y, double* dydt)
//   sink(const DenseStep<N>&) -> bool   called after every accepted step;
//                                       false stops the integration.
// The same steps and numbers as Dopri5Stepper driven alone (the lane tests,
// tests/sim/lanes_test.cc, compare the two bit for bit, rejections, budget
// stops and divergence included). One integration keeps this loop rather
// than driving the stepper because it is faster: its state lives in locals
// that no store through the right-hand side's output can alias, while the
// stepper's members must be reloaded after every right-hand side (measured:
// the stepper made BM_EvaluateSet2PidSmc about 7 % slower).
template <int N, class Rhs, class Sink>
Dopri5Result IntegrateDopri5(Rhs&& rhs, std::array<double, N>& y, double t0, double tf,
                             const Dopri5Options& opt, Sink&& sink) {
  using namespace dopri5_detail;
  using State = std::array<double, N>;
  Dopri5Result res;
  const double span = tf - t0;
  const double h_max = opt.h_max > 0 ? std::min(opt.h_max, span) : 0.1 * span;
  const double threshold = opt.atol / opt.rtol;
  constexpr double kPow = 1.0 / 5;

  State k1, k2, k3, k4, k5, k6, k7, ytmp, ynew;
  double t = t0;
  rhs(t, y.data(), k1.data());
  res.rhs_evals = 1;

  double absh = std::min(h_max, span);
  if (opt.h_initial > 0) {
    absh = std::min(absh, opt.h_initial);
  } else {
    double rh = 0.0;
    for (int i = 0; i < N; ++i) rh = std::max(rh, std::abs(k1[i]) / std::max(std::abs(y[i]), threshold));
    rh /= 0.8 * FastPowNonNeg(opt.rtol, kPow);
    if (absh * rh > 1.0) absh = 1.0 / rh;
  }
  absh = std::max(absh, 16.0 * Eps(t));

  DenseStep<N> dense;
  bool done = false;
  while (!done) {
    const double h_min = 16.0 * Eps(t);
    absh = std::min(h_max, std::max(h_min, absh));
    double h = absh;
    if (1.1 * absh >= std::abs(tf - t)) {
      h = tf - t;
      absh = std::abs(h);
      done = true;
    }
    bool no_failed = true;
    double err = 0.0;
    double tnew = t;
    for (;;) {
      if (opt.max_rhs_evals > 0 && res.rhs_evals + 6 > opt.max_rhs_evals) {
        res.outcome = Dopri5Outcome::kRhsBudget;
        res.t = t;
        return res;
      }
      for (int i = 0; i < N; ++i) ytmp[i] = y[i] + h * (a21 * k1[i]);
      rhs(t + c2 * h, ytmp.data(), k2.data());
      for (int i = 0; i < N; ++i) ytmp[i] = y[i] + h * (a31 * k1[i] + a32 * k2[i]);
      rhs(t + c3 * h, ytmp.data(), k3.data());
      for (int i = 0; i < N; ++i) ytmp[i] = y[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
      rhs(t + c4 * h, ytmp.data(), k4.data());
      for (int i = 0; i < N; ++i)
        ytmp[i] = y[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
      rhs(t + c5 * h, ytmp.data(), k5.data());
      for (int i = 0; i < N; ++i)
        ytmp[i] = y[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
      tnew = done ? tf : t + h;
      h = tnew - t;
      rhs(tnew, ytmp.data(), k6.data());
      for (int i = 0; i < N; ++i)
        ynew[i] = y[i] + h * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
      rhs(tnew, ynew.data(), k7.data());
      res.rhs_evals += 6;

      bool finite = true;
      double num = 0.0;
      for (int i = 0; i < N; ++i) {
        const double ei = e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i];
        const double scale = std::max(std::max(std::abs(y[i]), std::abs(ynew[i])), threshold);
        num = std::max(num, std::abs(ei) / scale);
        finite = finite && std::isfinite(ynew[i]) && std::isfinite(k7[i]);
      }
      err = absh * num;
      if (finite && err <= opt.rtol) break;

      ++res.rejected;
      if (absh <= h_min) {
        res.outcome = finite ? Dopri5Outcome::kStepSizeUnderflow : Dopri5Outcome::kNonFinite;
        res.t = t;
        return res;
      }
      if (no_failed && finite) {
        no_failed = false;
        absh = std::max(h_min, absh * std::max(0.1, 0.8 * FastPowNonNeg(opt.rtol / err, kPow)));
      } else {
        no_failed = false;
        absh = std::max(h_min, (finite ? 0.5 : 0.1) * absh);
      }
      h = absh;
      done = false;
    }
    ++res.steps;

    dense.t0 = t;
    dense.h = h;
    dense.y0 = y;
    for (int m = 0; m < 4; ++m)
      for (int i = 0; i < N; ++i)
        dense.p[m][i] = h * (bi[0][m] * k1[i] + bi[2][m] * k3[i] + bi[3][m] * k4[i] +
                             bi[4][m] * k5[i] + bi[5][m] * k6[i] + bi[6][m] * k7[i]);

    if (no_failed) {
      const double temp = 1.25 * FastPowNonNeg(err / opt.rtol, kPow);
      absh = temp > 0.2 ? absh / temp : 5.0 * absh;
    }
    t = tnew;
    y = ynew;
    k1 = k7;
    if (!sink(dense)) {
      res.outcome = Dopri5Outcome::kStoppedBySink;
      res.t = t;
      res.next_h = absh;
      return res;
    }
  }
  res.t = t;
  res.next_h = absh;
  return res;
}

}  // namespace armtune
