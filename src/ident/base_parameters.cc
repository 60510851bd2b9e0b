#include "ident/base_parameters.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <fmt/format.h>

#include "common/parallel.h"
#include "common/random.h"
#include "ident/householder.h"
#include "ident/regressor.h"

namespace armtune::ident {
namespace {

// The square upper-triangular factor R of m (m^T m = R^T R).
Eigen::MatrixXd Triangular(const Eigen::MatrixXd& m) { return HouseholderR(m); }

// The R factors stacked, each scaled: rows of the whole least-squares
// problem in a few (r + 1)-row blocks.
Eigen::MatrixXd Stacked(const Normal& n, const Eigen::VectorXd& scale) {
  const long k = n.r.front().cols();
  Eigen::MatrixXd m(k * static_cast<long>(n.r.size()), k);
  for (size_t j = 0; j < n.r.size(); ++j) m.middleRows(static_cast<long>(j) * k, k) = n.r[j] * scale[static_cast<long>(j)];
  return m;
}

double SquaredResidual(const Eigen::MatrixXd& r, const Eigen::VectorXd& beta) {
  Eigen::VectorXd x(beta.size() + 1);
  x << beta, -1.0;
  return (r * x).squaredNorm();
}

constexpr long kChunk = 1024;  // samples per block of the accumulation

}  // namespace

BaseParameters FindBaseParameters(const RigidChain& chain, double friction_velocity, const std::vector<std::string>& names) {
  const int n = chain.n, p = ParamCount(n);
  if (static_cast<int>(names.size()) != p) throw std::logic_error("FindBaseParameters: one name per parameter");
  const int states = 20 * n;
  Eigen::MatrixXd y(static_cast<long>(states) * n, p);
  Eigen::MatrixXd one(n, p);
  constexpr std::uint64_t kSeed = 0x62617365ULL;  // fixed: the base set is a property of the geometry
  for (int s = 0; s < states; ++s) {
    double q[kMaxJoints], dq[kMaxJoints], ddq[kMaxJoints];
    for (int k = 0; k < n; ++k) {
      q[k] = std::numbers::pi * (2 * Uniform01(kSeed, s, 3 * k) - 1);
      dq[k] = 3 * (2 * Uniform01(kSeed, s, 3 * k + 1) - 1);
      ddq[k] = 3 * (2 * Uniform01(kSeed, s, 3 * k + 2) - 1);
    }
    Regressor(chain, friction_velocity, q, dq, ddq, one);
    y.middleRows(static_cast<long>(s) * n, n) = one;
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(y.rows(), y.cols());
  qr.setThreshold(1e-9);
  qr.compute(y);
  const long r = qr.rank();
  BaseParameters b;
  const auto& perm = qr.colsPermutation().indices();
  for (long i = 0; i < p; ++i) (i < r ? b.independent : b.dependent).push_back(perm[i]);
  // In the standard order, so reports list them link by link.
  std::sort(b.independent.begin(), b.independent.end());
  std::sort(b.dependent.begin(), b.dependent.end());
  Eigen::MatrixXd yb(y.rows(), r), yd(y.rows(), p - r);
  for (long i = 0; i < r; ++i) yb.col(i) = y.col(b.independent[static_cast<size_t>(i)]);
  for (long i = 0; i < p - r; ++i) yd.col(i) = y.col(b.dependent[static_cast<size_t>(i)]);
  b.k = HouseholderSolve(yb, yd);
  // What is rounding in K (a column that is exactly zero, a combination
  // that does not involve it) is zero.
  const double scale = std::max(1.0, b.k.cwiseAbs().maxCoeff());
  b.k = b.k.unaryExpr([&](double v) { return std::abs(v) < 1e-10 * scale ? 0.0 : v; });
  b.projection = Eigen::MatrixXd::Zero(r, p);
  for (long i = 0; i < r; ++i) {
    b.projection(i, b.independent[static_cast<size_t>(i)]) = 1;
    for (long d = 0; d < p - r; ++d) b.projection(i, b.dependent[static_cast<size_t>(d)]) = b.k(i, d);
    std::string e = names[static_cast<size_t>(b.independent[static_cast<size_t>(i)])];
    for (long d = 0; d < p - r; ++d) {
      const double c = b.k(i, d);
      if (c == 0) continue;
      const std::string& name = names[static_cast<size_t>(b.dependent[static_cast<size_t>(d)])];
      if (std::abs(std::abs(c) - 1) < 1e-9)
        e += fmt::format(" {} {}", c < 0 ? "-" : "+", name);
      else
        e += fmt::format(" {} {:.6g} {}", c < 0 ? "-" : "+", std::abs(c), name);
    }
    b.expressions.push_back(e);
  }
  return b;
}

Normal Accumulate(const RigidChain& chain, double friction_velocity, const BaseParameters& base, const SampleSet& s,
                  long begin, long end, int threads, double min_speed) {
  const int n = chain.n, p = ParamCount(n);
  const long r = base.rank();
  const long chunks = (end - begin + kChunk - 1) / kChunk;
  std::vector<std::vector<Eigen::MatrixXd>> parts(static_cast<size_t>(chunks));
  ParallelFor(chunks, threads, [&](long c) {
    const long from = begin + c * kChunk, to = std::min(end, from + kChunk);
    std::vector<Eigen::MatrixXd> rows(static_cast<size_t>(n), Eigen::MatrixXd(to - from, r + 1));
    Eigen::MatrixXd y(n, p);
    for (long i = from; i < to; ++i) {
      double q[kMaxJoints], dq[kMaxJoints], ddq[kMaxJoints];
      for (int k = 0; k < n; ++k) q[k] = s.q(i, k), dq[k] = s.dq(i, k), ddq[k] = s.ddq(i, k);
      Regressor(chain, friction_velocity, q, dq, ddq, y);
      for (int j = 0; j < n; ++j) {
        Eigen::MatrixXd& m = rows[static_cast<size_t>(j)];
        for (long b = 0; b < r; ++b) m(i - from, b) = y(j, base.independent[static_cast<size_t>(b)]);
        m(i - from, r) = s.tau(i, j);
        if (std::abs(s.dq(i, j)) < min_speed) m.row(i - from).setZero();  // a zero row adds nothing to R
      }
    }
    auto& out = parts[static_cast<size_t>(c)];
    for (int j = 0; j < n; ++j) out.push_back(Triangular(rows[static_cast<size_t>(j)]));
  });
  Normal out;
  out.samples = end - begin;
  for (int j = 0; j < n; ++j) {
    long kept = 0;
    for (long i = begin; i < end; ++i) kept += !(std::abs(s.dq(i, j)) < min_speed);
    out.rows.push_back(kept);
  }
  for (int j = 0; j < n; ++j) {
    Eigen::MatrixXd all(static_cast<long>(chunks) * (r + 1), r + 1);
    for (long c = 0; c < chunks; ++c) all.middleRows(c * (r + 1), r + 1) = parts[static_cast<size_t>(c)][static_cast<size_t>(j)];
    out.r.push_back(Triangular(all));
  }
  return out;
}

Eigen::MatrixXd PredictTorque(const RigidChain& chain, double friction_velocity, const BaseParameters& base,
                              const SampleSet& s, long begin, long end, long stride, const Eigen::VectorXd& beta) {
  const int n = chain.n;
  Eigen::MatrixXd y(n, ParamCount(n));
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(ParamCount(n));
  for (int b = 0; b < base.rank(); ++b) pi[base.independent[static_cast<size_t>(b)]] = beta[b];
  Eigen::MatrixXd out((end - begin + stride - 1) / stride, n);
  for (long i = begin, row = 0; i < end; i += stride, ++row) {
    double q[kMaxJoints], dq[kMaxJoints], ddq[kMaxJoints];
    for (int k = 0; k < n; ++k) q[k] = s.q(i, k), dq[k] = s.dq(i, k), ddq[k] = s.ddq(i, k);
    Regressor(chain, friction_velocity, q, dq, ddq, y);
    out.row(row) = (y * pi).transpose();
  }
  return out;
}

Eigen::VectorXd PredictionRms(const Normal& n, const Eigen::VectorXd& beta) {
  Eigen::VectorXd rms(static_cast<long>(n.r.size()));
  for (size_t j = 0; j < n.r.size(); ++j)
    rms[static_cast<long>(j)] = std::sqrt(SquaredResidual(n.r[j], beta) / static_cast<double>(std::max(1L, n.rows[j])));
  return rms;
}

BaseFit FitBase(const Normal& n, const Eigen::VectorXd& prior) {
  const long joints = static_cast<long>(n.r.size());
  const long r = n.r.front().cols() - 1;
  double rows_all = 0;  // rows kept over all joints
  for (long j = 0; j < joints; ++j) rows_all += static_cast<double>(n.rows[static_cast<size_t>(j)]);
  BaseFit fit;
  // Which directions the log excites at all: a pivoted QR of the
  // regressor's factor with its columns scaled to unit norm.
  const Eigen::MatrixXd plain = Triangular(Stacked(n, Eigen::VectorXd::Ones(joints)));
  const Eigen::MatrixXd a = plain.leftCols(r);
  Eigen::VectorXd norms = a.colwise().norm().transpose();
  Eigen::MatrixXd scaled = a;
  for (long i = 0; i < r; ++i) scaled.col(i) = norms[i] > 0 ? Eigen::VectorXd(a.col(i) / norms[i]) : Eigen::VectorXd::Zero(a.rows());
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> pq(r, r);
  pq.setThreshold(1e-8);
  pq.compute(scaled);
  fit.identifiable.assign(static_cast<size_t>(r), false);
  for (long i = 0; i < pq.rank(); ++i) fit.identifiable[static_cast<size_t>(pq.colsPermutation().indices()[i])] = true;
  for (long i = 0; i < r; ++i)
    if (!(norms[i] > 0)) fit.identifiable[static_cast<size_t>(i)] = false;
  std::vector<long> free;
  for (long i = 0; i < r; ++i)
    if (fit.identifiable[static_cast<size_t>(i)]) free.push_back(i);
  const long k = static_cast<long>(free.size());
  // min || A beta - b || with the unexcited entries held at the prior.
  auto solve = [&](const Eigen::MatrixXd& m, Eigen::MatrixXd* r_free) {
    Eigen::VectorXd rhs = m.col(r);
    Eigen::VectorXd beta = prior;
    for (long i = 0; i < r; ++i)
      if (!fit.identifiable[static_cast<size_t>(i)]) rhs -= m.col(i) * prior[i];
    Eigen::MatrixXd af(m.rows(), k);
    for (long i = 0; i < k; ++i) af.col(i) = m.col(free[static_cast<size_t>(i)]);
    const Eigen::MatrixXd rf = Triangular(af);
    Eigen::MatrixXd aug(af.rows(), k + 1);
    aug << af, rhs;
    const Eigen::MatrixXd ra = Triangular(aug);
    const Eigen::VectorXd x = UpperSolve(ra.topLeftCorner(k, k), ra.col(k).head(k));
    for (long i = 0; i < k; ++i) beta[free[static_cast<size_t>(i)]] = x[i];
    if (r_free) *r_free = rf;
    return beta;
  };
  const Eigen::VectorXd ordinary = solve(plain, nullptr);
  // Per-joint noise from the ordinary fit's residuals, floored so that an
  // exact (noise-free) log still gives finite weights.
  fit.noise_std.resize(joints);
  for (long j = 0; j < joints; ++j) {
    const double t = static_cast<double>(std::max(1L, n.rows[static_cast<size_t>(j)]));
    const double dof = std::max(1.0, t - static_cast<double>(k) / static_cast<double>(joints));
    const double tau_rms = std::sqrt(n.r[static_cast<size_t>(j)].col(r).squaredNorm() / t);
    const double s = std::sqrt(SquaredResidual(n.r[static_cast<size_t>(j)], ordinary) / dof);
    fit.noise_std[j] = std::max(s, 1e-9 * tau_rms + std::numeric_limits<double>::min());
  }
  const Eigen::VectorXd w = fit.noise_std.cwiseInverse();
  Eigen::MatrixXd rf;
  fit.beta = solve(Triangular(Stacked(n, w)), &rf);
  double weighted = 0;
  for (long j = 0; j < joints; ++j) weighted += SquaredResidual(n.r[static_cast<size_t>(j)], fit.beta) * w[j] * w[j];
  const double s2 = weighted / std::max(1.0, rows_all - static_cast<double>(k));
  fit.covariance = Eigen::MatrixXd::Zero(r, r);
  fit.std_error = Eigen::VectorXd::Constant(r, std::numeric_limits<double>::infinity());
  if (k > 0) {
    const Eigen::MatrixXd rinv = UpperSolve(rf.topLeftCorner(k, k), Eigen::MatrixXd::Identity(k, k));
    const Eigen::MatrixXd cov = s2 * Times(rinv, rinv.transpose());
    for (long i = 0; i < k; ++i) {
      for (long l = 0; l < k; ++l) fit.covariance(free[static_cast<size_t>(i)], free[static_cast<size_t>(l)]) = cov(i, l);
      fit.std_error[free[static_cast<size_t>(i)]] = std::sqrt(cov(i, i));
    }
  }
  fit.weighted_r = Eigen::MatrixXd::Zero(r, r);
  for (long i = 0; i < k; ++i)
    for (long l = 0; l < k; ++l) fit.weighted_r(i, free[static_cast<size_t>(l)]) = rf(i, l) / std::sqrt(s2);
  fit.rms = PredictionRms(n, fit.beta);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a);
  const Eigen::VectorXd sv = svd.singularValues();
  fit.condition = sv.size() && sv[sv.size() - 1] > 0 ? sv[0] / sv[sv.size() - 1] : std::numeric_limits<double>::infinity();
  return fit;
}

}  // namespace armtune::ident
