// Physically consistent standard parameters (SPEC section 14): the base
// parameters say only what the data can see; a model to simulate and tune
// on needs every link's mass, centre of mass and inertia, and each must be
// a body that can exist. Each link's pseudo-inertia
//
//   J = [ Sigma  h ]     Sigma = tr(I)/2 1 - I  (I about the frame's origin)
//       [ h^T    m ]
//
// is positive definite exactly when the link is physically consistent (m >
// 0, a positive-definite inertia about its centre of mass whose principal
// moments satisfy the triangle inequalities; Wensing, Kim and Slotine 2017).
// The log-Cholesky coordinates theta of Rucker and Wensing (2022),
//
//   J = U U^T,  U = e^alpha [ e^d1  s12   s13   t1 ]
//                           [ 0     e^d2  s23   t2 ]
//                           [ 0     0     e^d3  t3 ]
//                           [ 0     0     0     1  ],
//
// map all of R^10 onto the consistent bodies, so an unconstrained search over
// theta never leaves them. Levenberg-Marquardt minimizes
//
//   || R (P pi(theta) - beta_hat) ||^2 + prior_weight sum_i ((x_i - x0_i) / scale_i)^2
//
// R the weighted fit's factor (ident/base_parameters.h: the Mahalanobis
// distance to the base estimate), x the links' coordinates and the drives,
// x0 the problem's: the prior decides what the data
// cannot see (on the log-Cholesky coordinates, so that a body near the
// boundary costs without bound). The drives' J, b, fc are bounded below by 0.
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>

#include "ident/base_parameters.h"

namespace armtune::ident {

// A link's 10 parameters (m, h, I) from its log-Cholesky coordinates, for
// doubles and for automatic differentiation's jets.
template <class T>
void LinkFromLogCholeskyT(const T* th, T* pi) {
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
void LinkFromLogCholesky(const double* theta, double* pi);
// The coordinates of a link, after moving a pseudo-inertia that is not
// positive definite (a rod with no inertia about its axis) just inside.
void LogCholeskyOf(const double* pi, double* theta);
// Whether a link is physically consistent: J positive definite, its
// smallest eigenvalue above `rel` times its largest.
bool PhysicallyConsistent(const double* pi, double rel = 0);

struct ConsistentFit {
  Eigen::VectorXd pi;           // 13 N standard parameters
  Eigen::VectorXd std_error;    // their standard errors ((J^T J)^-1 of the coordinates, carried to pi)
  Eigen::VectorXd theta;        // 10 per link, then the 3 N drive values
  Eigen::MatrixXd theta_covariance;  // empty if J^T J is singular
  double data_cost = 0;         // || R (P pi - beta_hat) ||^2
  double prior_cost = 0;
  int iterations = 0;
  bool converged = false;
  std::string message;          // the solver's summary line
};

ConsistentFit FitConsistent(const BaseParameters& base, const BaseFit& fit, const Eigen::VectorXd& prior_pi,
                            double prior_weight);

}  // namespace armtune::ident
