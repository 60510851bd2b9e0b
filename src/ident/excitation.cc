#include "ident/excitation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <fmt/format.h>
#include <nlopt.hpp>

#include "common/error.h"
#include "common/fast_math.h"
#include "common/random.h"
#include "ident/base_parameters.h"
#include "ident/householder.h"
#include "ident/regressor.h"
#include "model/chain_arm.h"

namespace armtune::ident {

namespace {

constexpr double kRangeUse = 0.98;  // the share of each joint's position range the trajectory may use

// The search's decision vector: per joint the harmonics 2..L of a and b
// (in [-1, 1]), then per joint its centre (a fraction of its range).
class Problem {
 public:
  Problem(const ChainArm& arm, const ExcitationSpec& spec) : arm_(arm), spec_(spec), n_(arm.joints()), l_(spec.harmonics) {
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
    size_t k = 0;
    for (int j = 0; j < n_; ++j) {
      double sa = 0, sb = 0;
      for (int l = 2; l <= l_; ++l) {
        f.a(j, l - 1) = x[k++];
        f.b(j, l - 1) = x[k++];
        sa += f.a(j, l - 1), sb += l * f.b(j, l - 1);
      }
      f.a(j, 0) = -sa, f.b(j, 0) = -sb;
    }
    // The shapes' extremes over the grid: the series with no offset.
    f.q0 = Eigen::VectorXd::Zero(n_);
    std::vector<double> smax(static_cast<size_t>(n_), 0.0), smin = smax, vm = smax, am = smax;
    for (long i = 0; i < samples_; ++i) {
      double s[kMaxJoints], ds[kMaxJoints], dds[kMaxJoints];
      f.AtPhases(&sin_(i, 0), &cos_(i, 0), s, ds, dds);
      for (size_t j = 0; j < static_cast<size_t>(n_); ++j)
        smax[j] = std::max(smax[j], s[j]), smin[j] = std::min(smin[j], s[j]), vm[j] = std::max(vm[j], std::abs(ds[j])),
        am[j] = std::max(am[j], std::abs(dds[j]));
    }
    for (int j = 0; j < n_; ++j) {
      const double c = lower_[j] + x[k++] * (upper_[j] - lower_[j]);
      const size_t u = static_cast<size_t>(j);
      const double smax_j = smax[u], smin_j = smin[u], vm_j = vm[u], am_j = am[u];
      double scale = std::numeric_limits<double>::infinity();
      if (vm_j > 0) scale = std::min(scale, vmax_[j] / vm_j);
      if (am_j > 0) scale = std::min(scale, amax_[j] / am_j);
      if (smax_j > 0) scale = std::min(scale, (upper_[j] - c) / smax_j);
      if (smin_j < 0) scale = std::min(scale, (c - lower_[j]) / -smin_j);
      // A hair inside, so that the rounding of the scaled series cannot put
      // the binding sample a last bit beyond its limit.
      scale = std::isfinite(scale) ? scale * (1 - 1e-9) : 0;
      f.a.row(j) *= scale, f.b.row(j) *= scale;
      f.q0[j] = c;
    }
    return f;
  }

  double Condition(const FourierTrajectory& f) const {
    const long r = base_.rank();
    Eigen::MatrixXd w(static_cast<long>(cond_rows_.size()) * n_, r);
    Eigen::MatrixXd y(n_, ParamCount(n_));
    for (size_t s = 0; s < cond_rows_.size(); ++s) {
      const long i = cond_rows_[s];
      double q[kMaxJoints], dq[kMaxJoints], ddq[kMaxJoints];
      f.AtPhases(&sin_(i, 0), &cos_(i, 0), q, dq, ddq);
      Regressor(arm_.rigid(), arm_.drives().friction_velocity, q, dq, ddq, y);
      for (int j = 0; j < n_; ++j)
        for (long c = 0; c < r; ++c) w(static_cast<long>(s) * n_ + j, c) = y(j, base_.independent[static_cast<size_t>(c)]);
    }
    const Eigen::MatrixXd rr = HouseholderR(w);
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(rr).singularValues();
    return sv[sv.size() - 1] > 0 ? sv[0] / sv[sv.size() - 1] : std::numeric_limits<double>::infinity();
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
  long samples_ = 0;
  Eigen::VectorXd t_, lower_, upper_, vmax_, amax_;
  // sin and cos of w l t per sample (row) and harmonic, row-major: a row is what AtPhases reads.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> sin_, cos_;
  std::vector<long> cond_rows_;
  std::vector<std::string> names_;
  BaseParameters base_;
};

}  // namespace

Excitation Excite(const ChainArm& arm, const ExcitationSpec& spec) {
  const Problem p(arm, spec);
  Excitation e;
  e.spec = spec;
  e.base_parameters = p.rank();
  // Ten random feasible trajectories: the comparison, and the best of them the start.
  std::vector<double> conds;
  std::vector<double> start;
  double best = std::numeric_limits<double>::infinity();
  for (long k = 0; k < 10; ++k) {
    const std::vector<double> x = p.Random(spec.seed, k);
    const double c = p.Condition(p.Trajectory(x));
    conds.push_back(c);
    if (c < best) best = c, start = x;
  }
  std::vector<double> sorted = conds;
  std::sort(sorted.begin(), sorted.end());
  e.random_condition = (sorted[4] + sorted[5]) / 2;
  e.start_condition = best;
  // Subplex on log(cond) from the best of the random trajectories:
  // derivative-free and deterministic. (Measured on the PUMA 560 and the
  // Panda: restarting it in rounds, BOBYQA, COBYLA, Nelder-Mead, PRAXIS, CRS2
  // and ESCH did no better over seeds; docs/identification.md.)
  std::vector<double> lo(static_cast<size_t>(p.dims()), -1.0), hi(static_cast<size_t>(p.dims()), 1.0);
  for (int j = 0; j < arm.joints(); ++j) lo[lo.size() - 1 - static_cast<size_t>(j)] = 0.0, hi[hi.size() - 1 - static_cast<size_t>(j)] = 1.0;
  struct Data {
    const Problem* p;
    int evals = 0;
  } data{&p};
  auto objective = [](const std::vector<double>& x, std::vector<double>&, void* d) {
    auto* state = static_cast<Data*>(d);
    ++state->evals;
    const double c = state->p->Condition(state->p->Trajectory(x));
    return std::isfinite(c) ? std::log(c) : 1e300;
  };
  std::vector<double> x = start;
  double fx = std::log(best);
  nlopt::opt opt(nlopt::LN_SBPLX, static_cast<unsigned>(p.dims()));
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_maxeval(spec.max_evals);
  opt.set_xtol_rel(1e-6);
  opt.set_initial_step(0.2);
  opt.set_min_objective(objective, &data);
  std::vector<double> y = x;
  double fy = fx;
  try {
    opt.optimize(y, fy);
  } catch (const nlopt::roundoff_limited&) {
    fy = opt.last_optimum_value();
  }
  if (fy < fx) x = y;
  e.evaluations = data.evals;
  e.trajectory = p.Trajectory(x);
  e.condition = p.Condition(e.trajectory);
  if (!(e.condition <= best)) {  // never worse than the start
    e.trajectory = p.Trajectory(start);
    e.condition = best;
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
