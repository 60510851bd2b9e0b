#include "ident/consistent.h"

#include <cmath>
#include <memory>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <ceres/ceres.h>

#include "ident/regressor.h"

namespace armtune::ident {
namespace {

template <class T>
void FromTheta(const T* th, T* pi) {
  using std::exp;
  const T e = exp(th[0]);
  // U (row-major 4 x 4, upper) scaled by e^alpha.
  T u[4][4] = {{e * exp(th[1]), e * th[4], e * th[6], e * th[7]},
               {T(0), e * exp(th[2]), e * th[5], e * th[8]},
               {T(0), T(0), e * exp(th[3]), e * th[9]},
               {T(0), T(0), T(0), e}};
  T j[4][4];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      j[r][c] = T(0);
      for (int k = 0; k < 4; ++k) j[r][c] += u[r][k] * u[c][k];
    }
  const T tr = j[0][0] + j[1][1] + j[2][2];
  pi[0] = j[3][3];
  pi[1] = j[0][3], pi[2] = j[1][3], pi[3] = j[2][3];
  // I = tr(Sigma) 1 - Sigma: xx, xy, xz, yy, yz, zz
  pi[4] = tr - j[0][0], pi[5] = -j[0][1], pi[6] = -j[0][2], pi[7] = tr - j[1][1], pi[8] = -j[1][2], pi[9] = tr - j[2][2];
}

Eigen::Matrix4d Pseudo(const double* pi) {
  Eigen::Matrix3d i;
  i << pi[4], pi[5], pi[6], pi[5], pi[7], pi[8], pi[6], pi[8], pi[9];
  Eigen::Matrix4d j;
  j.topLeftCorner<3, 3>() = 0.5 * i.trace() * Eigen::Matrix3d::Identity() - i;
  j.topRightCorner<3, 1>() << pi[1], pi[2], pi[3];
  j.bottomLeftCorner<1, 3>() << pi[1], pi[2], pi[3];
  j(3, 3) = pi[0];
  return j;
}

// Floors of the prior's scale per kind of parameter: m [kg], h [kg m], I [kg m^2]; J, b, fc.
constexpr double kFloor[] = {0.01, 1e-3, 1e-4, 1e-4, 1e-3, 1e-2};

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

struct Cost {
  const BaseParameters* base;
  const BaseFit* fit;
  const Eigen::VectorXd* prior;  // theta of the problem's links (10 N), then its drives (3 N)
  std::vector<double> scale;
  double sqrt_w;
  int n;
  template <class T>
  bool operator()(T const* const* blocks, T* residual) const {
    const int p = ParamCount(n), r = base->rank();
    std::vector<T> pi(static_cast<size_t>(p));
    for (int k = 0; k < n; ++k) FromTheta(blocks[k], &pi[static_cast<size_t>(kBodyParams * k)]);
    for (int d = 0; d < 3 * n; ++d) pi[static_cast<size_t>(kBodyParams * n + d)] = blocks[n][d];
    std::vector<T> diff(static_cast<size_t>(r));
    for (int i = 0; i < r; ++i) {
      T b = T(0);
      for (int c = 0; c < p; ++c)
        if (base->projection(i, c) != 0) b += base->projection(i, c) * pi[static_cast<size_t>(c)];
      diff[static_cast<size_t>(i)] = b - fit->beta[i];
    }
    for (int i = 0; i < r; ++i) {
      T s = T(0);
      for (int c = 0; c < r; ++c)
        if (fit->weighted_r(i, c) != 0) s += fit->weighted_r(i, c) * diff[static_cast<size_t>(c)];
      residual[i] = s;
    }
    // The prior: on the links' log-Cholesky coordinates (a consistent body
    // near the boundary costs without bound, so the optimum stays inside),
    // on the drives' values.
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < kBodyParams; ++i) {
        const int c = kBodyParams * k + i;
        residual[r + c] = sqrt_w * (blocks[k][i] - (*prior)[c]) / scale[static_cast<size_t>(c)];
      }
    for (int d = 0; d < 3 * n; ++d) {
      const int c = kBodyParams * n + d;
      residual[r + c] = sqrt_w * (pi[static_cast<size_t>(c)] - (*prior)[c]) / scale[static_cast<size_t>(c)];
    }
    return true;
  }
};

}  // namespace

void LinkFromLogCholesky(const double* theta, double* pi) { FromTheta(theta, pi); }

void LogCholeskyOf(const double* pi, double* theta) {
  Eigen::Matrix4d j = Pseudo(pi);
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
  const Eigen::Vector4d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(Pseudo(pi)).eigenvalues();
  return ev.minCoeff() > rel * ev.maxCoeff() && ev.minCoeff() > 0;
}

ConsistentFit FitConsistent(const BaseParameters& base, const BaseFit& fit, const Eigen::VectorXd& prior_pi,
                            double prior_weight) {
  const int p = static_cast<int>(prior_pi.size()), n = p / (kBodyParams + kDriveParams);
  std::vector<std::vector<double>> blocks(static_cast<size_t>(n) + 1);
  for (int k = 0; k < n; ++k) {
    blocks[static_cast<size_t>(k)].resize(kBodyParams);
    LogCholeskyOf(prior_pi.data() + kBodyParams * k, blocks[static_cast<size_t>(k)].data());
  }
  blocks[static_cast<size_t>(n)].assign(prior_pi.data() + kBodyParams * n, prior_pi.data() + p);
  for (double& v : blocks[static_cast<size_t>(n)]) v = std::max(v, 0.0);
  // The prior's target: the problem's links in log-Cholesky coordinates
  // (moved just inside the consistent set where a URDF's rod or point mass
  // lies on its boundary), its drives as they are.
  auto target = std::make_shared<Eigen::VectorXd>(p);
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < kBodyParams; ++i) (*target)[kBodyParams * k + i] = blocks[static_cast<size_t>(k)][static_cast<size_t>(i)];
  for (int d = 0; d < 3 * n; ++d) (*target)[kBodyParams * n + d] = blocks[static_cast<size_t>(n)][static_cast<size_t>(d)];
  auto* cost = new Cost{&base, &fit, target.get(), {}, std::sqrt(prior_weight), n};
  // Scales: alpha and d1..d3 are logarithms (1: a factor e in mass or in the
  // inertia's principal lengths), s and t lengths in metres (0.1 m); the
  // drives their own size, with a floor.
  for (int c = 0; c < p; ++c)
    cost->scale.push_back(c < kBodyParams * n ? (c % kBodyParams < 4 ? 1.0 : 0.1) : Scale(c, n, prior_pi[c]));
  auto* fn = new ceres::DynamicAutoDiffCostFunction<Cost, 10>(cost);
  for (int k = 0; k < n; ++k) fn->AddParameterBlock(kBodyParams);
  fn->AddParameterBlock(3 * n);
  fn->SetNumResiduals(base.rank() + p);
  ceres::Problem problem;
  std::vector<double*> ptrs;
  for (auto& b : blocks) ptrs.push_back(b.data());
  problem.AddResidualBlock(fn, nullptr, ptrs);
  for (int d = 0; d < 3 * n; ++d) problem.SetParameterLowerBound(ptrs.back(), d, 0.0);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  // Converged when an iteration lowers the cost by less than 1e-7 of it:
  // the cost is a chi-square of order the rank, and on the PUMA 560 the
  // last hundreds of iterations move it in the seventh digit.
  options.max_num_iterations = 500;
  options.function_tolerance = 1e-7;
  options.gradient_tolerance = 1e-10;
  options.parameter_tolerance = 1e-8;
  options.num_threads = 1;  // the same bits everywhere
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  ConsistentFit out;
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.message = summary.BriefReport();
  out.theta.resize(p);
  out.pi.resize(p);
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < kBodyParams; ++i) out.theta[kBodyParams * k + i] = blocks[static_cast<size_t>(k)][static_cast<size_t>(i)];
    LinkFromLogCholesky(blocks[static_cast<size_t>(k)].data(), out.pi.data() + kBodyParams * k);
  }
  for (int d = 0; d < 3 * n; ++d) out.theta[kBodyParams * n + d] = out.pi[kBodyParams * n + d] = blocks[static_cast<size_t>(n)][static_cast<size_t>(d)];
  // The two terms at the optimum.
  {
    std::vector<double> res(static_cast<size_t>(base.rank() + p));
    std::vector<const double*> cptrs(ptrs.begin(), ptrs.end());
    (*cost)(cptrs.data(), res.data());
    for (int i = 0; i < base.rank(); ++i) out.data_cost += res[static_cast<size_t>(i)] * res[static_cast<size_t>(i)];
    for (int i = 0; i < p; ++i) out.prior_cost += res[static_cast<size_t>(base.rank() + i)] * res[static_cast<size_t>(base.rank() + i)];
  }
  // Covariance of theta, carried to pi by the Jacobian of the map.
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::DENSE_SVD;
  copt.null_space_rank = -1;
  copt.num_threads = 1;
  ceres::Covariance cov(copt);
  std::vector<const double*> cblocks(ptrs.begin(), ptrs.end());
  out.std_error = Eigen::VectorXd::Constant(p, std::numeric_limits<double>::quiet_NaN());
  if (cov.Compute(cblocks, &problem)) {
    Eigen::MatrixXd c(p, p);
    if (cov.GetCovarianceMatrix(cblocks, c.data())) {
      // Ceres writes row-major; the matrix is symmetric.
      out.theta_covariance = c;
      Eigen::MatrixXd jac = Eigen::MatrixXd::Identity(p, p);
      for (int k = 0; k < n; ++k) {
        using Jet = ceres::Jet<double, kBodyParams>;
        Jet th[kBodyParams], pj[kBodyParams];
        for (int i = 0; i < kBodyParams; ++i) th[i] = Jet(out.theta[kBodyParams * k + i], i);
        FromTheta(th, pj);
        for (int i = 0; i < kBodyParams; ++i)
          for (int l = 0; l < kBodyParams; ++l) jac(kBodyParams * k + i, kBodyParams * k + l) = pj[i].v[l];
      }
      const Eigen::MatrixXd cp = jac * c * jac.transpose();
      out.std_error = cp.diagonal().cwiseMax(0).cwiseSqrt();
    }
  }
  return out;
}

}  // namespace armtune::ident
