#include "ident/consistent.h"

#include <cmath>
#include <memory>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <ceres/jet.h>
#include <fmt/format.h>

#include "ident/householder.h"

#include "ident/regressor.h"

namespace armtune::ident {

Eigen::Matrix4d PseudoInertia(const double* pi) {
  Eigen::Matrix3d i;
  i << pi[4], pi[5], pi[6], pi[5], pi[7], pi[8], pi[6], pi[8], pi[9];
  Eigen::Matrix4d j;
  j.topLeftCorner<3, 3>() = 0.5 * i.trace() * Eigen::Matrix3d::Identity() - i;
  j.topRightCorner<3, 1>() << pi[1], pi[2], pi[3];
  j.bottomLeftCorner<1, 3>() << pi[1], pi[2], pi[3];
  j(3, 3) = pi[0];
  return j;
}

namespace {

// Floors of the prior's scale per kind of parameter: m [kg], h [kg m], I [kg m^2]; J, b, fc.
constexpr double kFloor[] = {0.01, 1e-3, 1e-4, 1e-2, 1.0, 1.0};

double Scale(int index, int n, double value) {
  const int nb = kBodyParams * n;
  int kind;
  if (index < nb) {
    const int p = index % kBodyParams;
    kind = p == 0 ? 0 : p < 4 ? 1 : 2;
  } else {
    kind = 3 + (index - nb) / n;
  }
  return std::max(std::abs(value), kFloor[kind]);
}

}  // namespace

void LinkFromLogCholesky(const double* theta, double* pi) { LinkFromLogCholeskyT(theta, pi); }

void LogCholeskyOf(const double* pi, double* theta) {
  Eigen::Matrix4d j = PseudoInertia(pi);
  // Just inside the consistent set: a pseudo-inertia on its boundary (a
  // point mass, a rod) or outside it gets its Sigma's smallest direction
  // lifted to 1e-6 of its largest, and a tiny mass.
  if (!(j(3, 3) > 0)) j(3, 3) = 1e-6;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(j);
  const double top = std::max(es.eigenvalues().maxCoeff(), 1e-12);
  if (es.eigenvalues().minCoeff() < 1e-6 * top) {
    Eigen::Vector4d ev = es.eigenvalues().cwiseMax(1e-6 * top);
    j = es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
  }
  // J = U U^T with U upper: the Cholesky factor of the reversed matrix, reversed.
  Eigen::Matrix4d rev = j.reverse();
  const Eigen::Matrix4d l = Eigen::LLT<Eigen::Matrix4d>(rev).matrixL();
  const Eigen::Matrix4d u = l.reverse();
  const double e = u(3, 3);
  theta[0] = std::log(e);
  theta[1] = std::log(u(0, 0) / e), theta[2] = std::log(u(1, 1) / e), theta[3] = std::log(u(2, 2) / e);
  theta[4] = u(0, 1) / e, theta[5] = u(1, 2) / e, theta[6] = u(0, 2) / e;
  theta[7] = u(0, 3) / e, theta[8] = u(1, 3) / e, theta[9] = u(2, 3) / e;
}

bool PhysicallyConsistent(const double* pi, double rel) {
  const Eigen::Vector4d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(PseudoInertia(pi)).eigenvalues();
  return ev.minCoeff() > rel * ev.maxCoeff() && ev.minCoeff() > 0;
}

namespace {

// L with a = L L^T (lower), by plain loops; false if a is not positive definite.
// x = (L L^T)^-1 b.
Eigen::VectorXd CholeskySolve(const Eigen::MatrixXd& l, const Eigen::VectorXd& b) {
  const long n = l.rows();
  Eigen::VectorXd y(n), x(n);
  for (long i = 0; i < n; ++i) {
    double s = b[i];
    for (long k = 0; k < i; ++k) s -= l(i, k) * y[k];
    y[i] = s / l(i, i);
  }
  for (long i = n - 1; i >= 0; --i) {
    double s = y[i];
    for (long k = i + 1; k < n; ++k) s -= l(k, i) * x[k];
    x[i] = s / l(i, i);
  }
  return x;
}

// The fit's residuals and their Jacobian at x (theta of each link, then the drives).
class Objective {
 public:
  Objective(const BaseParameters& base, const BaseFit& fit, const Eigen::VectorXd& prior_x, const Eigen::VectorXd& scale,
            double prior_weight, int n)
      : n_(n), p_(static_cast<int>(prior_x.size())), r_(base.rank()), x0_(prior_x), sqrt_w_(std::sqrt(prior_weight)), scale_(scale) {
    rp_ = Times(fit.weighted_r, base.projection);
    rb_ = Times(fit.weighted_r, fit.beta);
  }
  int residuals() const { return r_ + p_; }
  Eigen::VectorXd Pi(const Eigen::VectorXd& x, Eigen::MatrixXd* dpi) const {
    Eigen::VectorXd pi = x;
    if (dpi) *dpi = Eigen::MatrixXd::Identity(p_, p_);
    for (int k = 0; k < n_; ++k) {
      using Jet = ceres::Jet<double, kBodyParams>;
      Jet th[kBodyParams], pj[kBodyParams];
      for (int i = 0; i < kBodyParams; ++i) th[i] = Jet(x[kBodyParams * k + i], i);
      LinkFromLogCholeskyT(th, pj);
      for (int i = 0; i < kBodyParams; ++i) {
        pi[kBodyParams * k + i] = pj[i].a;
        if (dpi)
          for (int l = 0; l < kBodyParams; ++l) (*dpi)(kBodyParams * k + i, kBodyParams * k + l) = pj[i].v[l];
      }
    }
    return pi;
  }
  void Eval(const Eigen::VectorXd& x, Eigen::VectorXd* f, Eigen::MatrixXd* jac) const {
    Eigen::MatrixXd dpi;
    const Eigen::VectorXd pi = Pi(x, jac ? &dpi : nullptr);
    f->resize(residuals());
    const Eigen::MatrixXd d = Times(rp_, pi);
    for (int i = 0; i < r_; ++i) (*f)[i] = d(i, 0) - rb_(i, 0);
    for (int c = 0; c < p_; ++c) (*f)[r_ + c] = sqrt_w_ * (x[c] - x0_[c]) / scale_[c];
    if (jac) {
      *jac = Eigen::MatrixXd::Zero(residuals(), p_);
      jac->topRows(r_) = Times(rp_, dpi);
      for (int c = 0; c < p_; ++c) (*jac)(r_ + c, c) = sqrt_w_ / scale_[c];
    }
  }

 private:
  int n_, p_, r_;
  Eigen::VectorXd x0_;
  double sqrt_w_;
  Eigen::VectorXd scale_;
  Eigen::MatrixXd rp_, rb_;
};

}  // namespace

ConsistentFit FitConsistent(const BaseParameters& base, const BaseFit& fit, const Eigen::VectorXd& prior_pi,
                            double prior_weight) {
  const int p = static_cast<int>(prior_pi.size()), n = p / (kBodyParams + kDriveParams);
  // The start and the prior's target: the problem's links in log-Cholesky
  // coordinates (moved just inside the consistent set where a URDF's rod or
  // point mass lies on its boundary), its drives as they are (at least 0).
  Eigen::VectorXd x0(p);
  for (int k = 0; k < n; ++k) LogCholeskyOf(prior_pi.data() + kBodyParams * k, x0.data() + kBodyParams * k);
  for (int d = kBodyParams * n; d < p; ++d) x0[d] = std::max(prior_pi[d], 0.0);
  // Scales: alpha and d1..d3 are logarithms (1: a factor e in mass or in the
  // inertia's principal lengths), s and t lengths in metres (0.1 m); the
  // drives their own size, with a floor.
  Eigen::VectorXd scale(p);
  for (int c = 0; c < p; ++c) scale[c] = c < kBodyParams * n ? (c % kBodyParams < 4 ? 1.0 : 0.1) : Scale(c, n, prior_pi[c]);
  const Objective obj(base, fit, x0, scale, prior_weight, n);
  // Levenberg-Marquardt with Marquardt's scaling; the drives projected onto
  // [0, inf) after each step. Written out rather than Ceres': Ceres' solver
  // reached different last bits in two programs on the same input (its
  // dense algebra is not ours to pin), and the report must not.
  Eigen::VectorXd x = x0, f;
  Eigen::MatrixXd jac;
  obj.Eval(x, &f, &jac);
  double cost = 0.5 * f.squaredNorm(), lambda = 1e-4, nu = 2;
  ConsistentFit out;
  Eigen::VectorXd diag = Eigen::VectorXd::Constant(p, 1e-6);  // Marquardt's scaling: the largest diag(J^T J) seen
  for (int it = 0; it < 500; ++it) {
    out.iterations = it + 1;
    const Eigen::MatrixXd a = Gram(jac);
    const Eigen::VectorXd g = Times(jac.transpose(), f);
    for (int c = 0; c < p; ++c) diag[c] = std::min(std::max(diag[c], a(c, c)), 1e32);
    bool accepted = false;
    while (lambda < 1e32) {
      Eigen::MatrixXd m = a;
      for (int c = 0; c < p; ++c) m(c, c) += lambda * diag[c];
      // A drive at its bound that the gradient pushes further out stays
      // there this step (its row and column out of the system).
      Eigen::VectorXd gg = g;
      for (int d = kBodyParams * n; d < p; ++d)
        if (x[d] <= 0 && g[d] > 0) {
          m.row(d).setZero(), m.col(d).setZero();
          m(d, d) = 1, gg[d] = 0;
        }
      Eigen::MatrixXd l;
      if (!Cholesky(m, &l)) {
        lambda *= nu, nu *= 2;
        continue;
      }
      const Eigen::VectorXd step = -CholeskySolve(l, gg);
      Eigen::VectorXd xn = x + step;
      for (int d = kBodyParams * n; d < p; ++d) xn[d] = std::max(xn[d], 0.0);
      const Eigen::VectorXd taken = xn - x;
      Eigen::VectorXd fn;
      obj.Eval(xn, &fn, nullptr);
      const double cn = 0.5 * fn.squaredNorm();
      // The model's predicted decrease for the step taken.
      const Eigen::MatrixXd jt = Times(jac, taken);
      const double predicted = -(g.dot(taken) + 0.5 * jt.col(0).squaredNorm());
      const double rho = predicted > 0 ? (cost - cn) / predicted : -1;
      if (std::isfinite(cn) && cn < cost && rho > 1e-3) {
        const double drop = cost - cn, size = taken.norm();
        x = xn;
        cost = cn;
        obj.Eval(x, &f, &jac);
        lambda *= std::max(1.0 / 3, 1 - std::pow(2 * rho - 1, 3));
        nu = 2;
        accepted = true;
              if (drop <= 1e-9 * cost || size <= 1e-10 * (x.norm() + 1e-10)) out.converged = true;
        break;
      }
      lambda *= nu, nu *= 2;
    }
    if (!accepted) out.converged = true;  // no step lowers the cost: a stationary point
    if (out.converged) break;
  }
  out.message = fmt::format("Levenberg-Marquardt: {} iterations, cost {:.6g}, {}", out.iterations, cost,
                            out.converged ? "converged" : "stopped at 500 iterations");
  out.theta = x;
  Eigen::MatrixXd dpi;
  out.pi = obj.Pi(x, &dpi);
  for (int i = 0; i < base.rank(); ++i) out.data_cost += f[i] * f[i];
  for (int i = base.rank(); i < f.size(); ++i) out.prior_cost += f[i] * f[i];
  // Covariance: the Gauss-Newton (J^T J)^-1 of the coordinates, carried to
  // the parameters by the map's Jacobian.
  out.std_error = Eigen::VectorXd::Constant(p, std::numeric_limits<double>::quiet_NaN());
  Eigen::MatrixXd l;
  if (Cholesky(Gram(jac), &l)) {
    Eigen::MatrixXd c(p, p);
    for (int i = 0; i < p; ++i) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(p);
      e[i] = 1;
      c.col(i) = CholeskySolve(l, e);
    }
    out.theta_covariance = c;
    const Eigen::MatrixXd cp = Times(Times(dpi, c), dpi.transpose());
    out.std_error = cp.diagonal().cwiseMax(0).cwiseSqrt();
  }
  return out;
}

}  // namespace armtune::ident
