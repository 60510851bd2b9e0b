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
#include "model/log_cholesky.h"

namespace armtune::ident {

// A link's 10 parameters (m, h, I) from its log-Cholesky coordinates
// (LinkFromLogCholeskyT of model/log_cholesky.h, with std::exp).
void LinkFromLogCholesky(const double* theta, double* pi);
// The coordinates of a link, after moving a pseudo-inertia that is not
// positive definite (a rod with no inertia about its axis) just inside.
void LogCholeskyOf(const double* pi, double* theta);
// A link's pseudo-inertia [tr(I)/2 1 - I, h; h^T, m] from its 10 parameters.
Eigen::Matrix4d PseudoInertia(const double* pi);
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
