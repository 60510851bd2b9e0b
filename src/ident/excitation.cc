#include "ident/excitation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <fmt/format.h>
#include <nlopt.hpp>

#include "common/error.h"
#include "common/fast_math.h"
#include "common/parallel.h"
#include "common/random.h"
#include "ident/base_parameters.h"
#include "ident/householder.h"
#include "ident/regressor.h"
#include "model/chain_arm.h"

namespace armtune::ident {

namespace {

constexpr double kRangeUse = 0.98;  // the share of each joint's position range the trajectory may use
constexpr int kStarts = 3;           // the search's starts: the best of the random trajectories
constexpr int kMaxBase = ParamCount(kMaxJoints);  // at most every standard parameter

// The search's decision vector: per joint the harmonics 2..L of a and b
// (in [-1, 1]), then per joint its centre (a fraction of its range).
class Problem {
 public:
  Problem(const ChainArm& arm, const ExcitationSpec& spec, int threads)
      : arm_(arm), spec_(spec), n_(arm.joints()), l_(spec.harmonics), threads_(threads) {
    const double w = 2 * std::numbers::pi * spec.base_frequency;
    samples_ = static_cast<long>(std::llround(spec.Duration() * spec.rate_hz)) + 1;
    t_.resize(samples_);
    sin_.resize(samples_, l_), cos_.resize(samples_, l_);
    for (long i = 0; i < samples_; ++i) {
      t_[i] = static_cast<double>(i) / spec.rate_hz;
      for (int l = 1; l <= l_; ++l) FastSinCos(w * l * t_[i], &sin_(i, l - 1), &cos_(i, l - 1));
    }
    lower_.resize(n_), upper_.resize(n_), vmax_.resize(n_), amax_.resize(n_);
    for (int j = 0; j < n_; ++j) {
      double lo = arm.lower_limits()[j], hi = arm.upper_limits()[j];
      if (!std::isfinite(lo) || !std::isfinite(hi)) lo = -std::numbers::pi, hi = std::numbers::pi;  // no URDF range
      const double mid = (lo + hi) / 2, half = (hi - lo) / 2 * kRangeUse;
      lower_[j] = mid - half, upper_[j] = mid + half;
      vmax_[j] = std::min(spec.max_velocity, arm.velocity_limits()[j]);
      amax_[j] = spec.max_acceleration;
    }
    names_ = ParameterNames(arm.link_names(), arm.joint_names());
    base_ = FindBaseParameters(arm.rigid(), arm.drives().friction_velocity, names_);
    // The condition number is taken on 200 samples of the grid.
    const long stride = std::max<long>(1, (samples_ - 1) / 200);
    for (long i = 0; i < samples_; i += stride) cond_rows_.push_back(i);
  }
  int dims() const { return n_ * (2 * (l_ - 1) + 1); }

  // The trajectory of x: coefficients scaled to the limits.
  FourierTrajectory Trajectory(const std::vector<double>& x) const {
    FourierTrajectory f;
    f.base_hz = spec_.base_frequency;
    f.a = Eigen::MatrixXd::Zero(n_, l_), f.b = Eigen::MatrixXd::Zero(n_, l_);
    f.q0 = Eigen::VectorXd::Zero(n_);
    for (int j = 0; j < n_; ++j) SetJoint(x, j, &f);
    return f;
  }

  // Joint j's row of f from x: its series brought to rest at the ends, then
  // scaled to the largest amplitude its limits allow about its centre. A
  // joint's row depends on its own coordinates only, so a change of one
  // coordinate redoes one row (what the gradient does).
  void SetJoint(const std::vector<double>& x, int j, FourierTrajectory* f) const {
    size_t k = static_cast<size_t>(j) * static_cast<size_t>(2 * (l_ - 1));
    double sa = 0, sb = 0;
    for (int l = 2; l <= l_; ++l) {
      f->a(j, l - 1) = x[k++];
      f->b(j, l - 1) = x[k++];
      sa += f->a(j, l - 1), sb += l * f->b(j, l - 1);
    }
    f->a(j, 0) = -sa, f->b(j, 0) = -sb;
    // The shape's extremes over the grid: the series with no offset.
    double smax_j = 0, smin_j = 0, vm_j = 0, am_j = 0;
    for (long i = 0; i < samples_; ++i) {
      double s, ds, dds;
      f->JointAtPhases(j, &sin_(i, 0), &cos_(i, 0), 0.0, &s, &ds, &dds);
      smax_j = std::max(smax_j, s), smin_j = std::min(smin_j, s), vm_j = std::max(vm_j, std::abs(ds)),
      am_j = std::max(am_j, std::abs(dds));
    }
    const double c = lower_[j] + x[static_cast<size_t>(dims() - n_ + j)] * (upper_[j] - lower_[j]);
    double scale = std::numeric_limits<double>::infinity();
    if (vm_j > 0) scale = std::min(scale, vmax_[j] / vm_j);
    if (am_j > 0) scale = std::min(scale, amax_[j] / am_j);
    if (smax_j > 0) scale = std::min(scale, (upper_[j] - c) / smax_j);
    if (smin_j < 0) scale = std::min(scale, (c - lower_[j]) / -smin_j);
    // A hair inside, so that the rounding of the scaled series cannot put
    // the binding sample a last bit beyond its limit.
    scale = std::isfinite(scale) ? scale * (1 - 1e-9) : 0;
    f->a.row(j) *= scale, f->b.row(j) *= scale;
    f->q0[j] = c;
  }

  // fn(row, base regressor row) for each row of the base regressor along f
  // at the condition number's samples.
  template <class Fn>
  void ForEachRow(const FourierTrajectory& f, Fn&& fn) const {
    const long r = base_.rank();
    Eigen::MatrixXd ycol(n_, ParamCount(n_));
    double row[kMaxBase];
    for (size_t s = 0; s < cond_rows_.size(); ++s) {
      const long i = cond_rows_[s];
      double q[kMaxJoints], dq[kMaxJoints], ddq[kMaxJoints];
      f.AtPhases(&sin_(i, 0), &cos_(i, 0), q, dq, ddq);
      Regressor(arm_.rigid(), arm_.drives().friction_velocity, q, dq, ddq, ycol);
      for (int j = 0; j < n_; ++j) {
        for (long c = 0; c < r; ++c) row[c] = ycol(j, base_.independent[static_cast<size_t>(c)]);
        fn(static_cast<long>(s) * n_ + j, row);
      }
    }
  }

  // The base regressor along f at the condition number's samples.
  Eigen::MatrixXd BaseRegressor(const FourierTrajectory& f) const {
    Eigen::MatrixXd w(static_cast<long>(cond_rows_.size()) * n_, base_.rank());
    ForEachRow(f, [&](long row, const double* y_row) {
      for (long c = 0; c < w.cols(); ++c) w(row, c) = y_row[c];
    });
    return w;
  }

  double Condition(const FourierTrajectory& f) const {
    const Eigen::MatrixXd rr = HouseholderR(BaseRegressor(f));
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(rr).singularValues();
    return sv[sv.size() - 1] > 0 ? sv[0] / sv[sv.size() - 1] : std::numeric_limits<double>::infinity();
  }

  // log(cond) at x and, when asked, its gradient: d sigma_i = u_i^T dW v_i
  // (u_i = W v_i / sigma_i), with dW v_i from a forward difference of W
  // along each coordinate. A coordinate moves one joint's row of the
  // trajectory, its amplitude rule included, so only that row is redone; W
  // itself is formed once.
  double LogCondition(const std::vector<double>& x, std::vector<double>* grad) const {
    const FourierTrajectory f = Trajectory(x);
    const Eigen::MatrixXd w = BaseRegressor(f);
    const Eigen::MatrixXd rr = HouseholderR(w);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(rr, Eigen::ComputeFullV);
    const Eigen::VectorXd sv = svd.singularValues();
    const long last = sv.size() - 1;
    if (!(sv[last] > 0)) {
      if (grad) std::fill(grad->begin(), grad->end(), 0.0);
      return 1e300;
    }
    if (grad) {
      const Eigen::VectorXd v0 = svd.matrixV().col(0), v1 = svd.matrixV().col(last);
      const Eigen::VectorXd u0 = w * v0 / sv[0], u1 = w * v1 / sv[last];
      const size_t per_joint = static_cast<size_t>(2 * (l_ - 1));
      // Each coordinate's entry is computed alone and stored by index, so the
      // thread count changes no bit.
      ParallelFor(static_cast<long>(x.size()), threads_, [&](long kk) {
        const size_t k = static_cast<size_t>(kk);
        std::vector<double> xk = x;
        const double h = xk[k] + 1e-6 <= 1.0 ? 1e-6 : -1e-6;  // every coordinate's upper bound is 1
        xk[k] += h;
        const size_t coeffs = per_joint * static_cast<size_t>(n_);  // then the joints' centres
        const int j = static_cast<int>(k < coeffs ? k / per_joint : k - coeffs);
        FourierTrajectory fk = f;
        SetJoint(xk, j, &fk);
        // u^T W' v at the moved point, row by row (W' itself is not formed).
        double p0 = 0, p1 = 0;
        ForEachRow(fk, [&](long row, const double* y_row) {
          double r0 = 0, r1 = 0;
          for (long c = 0; c < v0.size(); ++c) r0 += y_row[c] * v0[c], r1 += y_row[c] * v1[c];
          p0 += u0[row] * r0, p1 += u1[row] * r1;
        });
        (*grad)[k] = (p0 - sv[0]) / (h * sv[0]) - (p1 - sv[last]) / (h * sv[last]);
      });
    }
    return std::log(sv[0] / sv[last]);
  }

  std::vector<double> Random(std::uint64_t seed, long index) const {
    std::vector<double> x(static_cast<size_t>(dims()));
    const int coeffs = n_ * 2 * (l_ - 1);
    for (int k = 0; k < dims(); ++k) {
      const double u = Uniform01(seed, index, k);
      x[static_cast<size_t>(k)] = k < coeffs ? 2 * u - 1 : 0.3 + 0.4 * u;
    }
    return x;
  }

  long samples() const { return samples_; }
  const Eigen::VectorXd& t() const { return t_; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  const Eigen::VectorXd& vmax() const { return vmax_; }
  const Eigen::VectorXd& amax() const { return amax_; }
  int rank() const { return base_.rank(); }

 private:
  const ChainArm& arm_;
  const ExcitationSpec& spec_;
  int n_, l_;
  int threads_;
  long samples_ = 0;
  Eigen::VectorXd t_, lower_, upper_, vmax_, amax_;
  // sin and cos of w l t per sample (row) and harmonic, row-major: a row is what AtPhases reads.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> sin_, cos_;
  std::vector<long> cond_rows_;
  std::vector<std::string> names_;
  BaseParameters base_;
};

}  // namespace

Excitation Excite(const ChainArm& arm, const ExcitationSpec& spec, int threads) {
  const Problem p(arm, spec, std::max(1, threads));
  Excitation e;
  e.spec = spec;
  e.base_parameters = p.rank();
  // Ten random feasible trajectories: the comparison, and the best of them the start.
  std::vector<double> conds;
  std::vector<std::vector<double>> randoms;
  for (long k = 0; k < 10; ++k) {
    randoms.push_back(p.Random(spec.seed, k));
    conds.push_back(p.Condition(p.Trajectory(randoms.back())));
  }
  std::vector<double> sorted = conds;
  std::sort(sorted.begin(), sorted.end());
  e.random_condition = (sorted[4] + sorted[5]) / 2;
  e.start_condition = sorted[0];
  std::vector<size_t> order(conds.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](size_t i, size_t j) { return conds[i] < conds[j]; });
  std::vector<double> lo(static_cast<size_t>(p.dims()), -1.0), hi(static_cast<size_t>(p.dims()), 1.0);
  for (int j = 0; j < arm.joints(); ++j) lo[lo.size() - 1 - static_cast<size_t>(j)] = 0.0, hi[hi.size() - 1 - static_cast<size_t>(j)] = 1.0;
  struct Data {
    const Problem* p;
    int evals = 0;
  } data{&p};
  auto objective = [](const std::vector<double>& x, std::vector<double>& g, void* d) {
    auto* state = static_cast<Data*>(d);
    ++state->evals;
    return state->p->LogCondition(x, g.empty() ? nullptr : &g);
  };
  // SLSQP on log(cond) with its gradient, from each of the best kStarts
  // random trajectories in turn with an equal share of the budget; the best
  // end wins. Measured on the PUMA 560 and the Panda (docs/identification.md):
  // Subplex from the best start (what this replaced; restarts of it, BOBYQA,
  // COBYLA, Nelder-Mead, PRAXIS, CRS2 and ESCH did no better) and MMA and
  // L-BFGS with the same gradient all stopped higher. The local optima SLSQP
  // reaches from different starts lie up to 20 % apart, so a few starts
  // matter more than a longer single run.
  std::vector<double> x = randoms[order[0]];
  double fx = std::log(sorted[0]);
  for (int s = 0; s < kStarts; ++s) {
    const size_t k = order[static_cast<size_t>(s)];
    nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(p.dims()));
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    const int share = spec.max_evals / kStarts + (s < spec.max_evals % kStarts ? 1 : 0);
    if (share < 1) break;
    opt.set_maxeval(share);
    opt.set_xtol_rel(1e-6);
    opt.set_min_objective(objective, &data);
    std::vector<double> y = randoms[k];
    double fy = std::log(conds[k]);
    try {
      opt.optimize(y, fy);
    } catch (const nlopt::roundoff_limited&) {
      fy = p.LogCondition(y, nullptr);
    } catch (const std::runtime_error&) {
      // NLOPT_FAILURE: SLSQP's line search or subproblem gave up. NLopt has
      // left in y the point it reached; that start ends there.
      fy = p.LogCondition(y, nullptr);
    }
    if (fy < fx) x = y, fx = fy;
  }
  e.evaluations = data.evals;
  e.trajectory = p.Trajectory(x);
  e.condition = p.Condition(e.trajectory);
  if (!(e.condition <= sorted[0])) {  // never worse than the start
    e.trajectory = p.Trajectory(randoms[order[0]]);
    e.condition = sorted[0];
  }
  e.t = p.t();
  const int n = arm.joints();
  e.q.resize(p.samples(), n), e.dq.resize(p.samples(), n), e.ddq.resize(p.samples(), n);
  for (long i = 0; i < p.samples(); ++i) {
    double q[kMaxJoints], dq[kMaxJoints], ddq[kMaxJoints];
    e.trajectory.At(e.t[i], q, dq, ddq);
    for (int j = 0; j < n; ++j) e.q(i, j) = q[j], e.dq(i, j) = dq[j], e.ddq(i, j) = ddq[j];
  }
  e.lower = p.lower(), e.upper = p.upper(), e.max_velocity = p.vmax(), e.max_acceleration = p.amax();
  return e;
}

}  // namespace armtune::ident
