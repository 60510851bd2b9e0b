// Least squares by Householder reflections, written out (Golub and Van
// Loan, algorithm 5.2.1, unblocked): the R factor of a tall matrix and a
// least-squares solve.
//
// Why not Eigen's HouseholderQR: it works in panels of 48 columns and
// applies each panel to the rest by matrix products whose blocking Eigen
// sizes from the CPU's cache sizes, so the order of the sums, and the last
// bits of R, depend on the machine. Identification's reports must have the
// same bits everywhere (docs/design.md, "Reproducible bits"): these loops
// run in one fixed order. Measured on the Panda's 60 s identification
// (BM_IdentifyPanda60s, one thread): 0.89 s of CPU with these loops, 0.71 s
// with Eigen's QR (not side by side: the first beside a test run, the second
// on an idle machine), well inside the 10 s target.
#pragma once

#include <Eigen/Core>

namespace armtune::ident {

// The k x k upper-triangular R with m^T m = R^T R (k = m.cols(); rows below
// m.rows() zero when m has fewer rows than columns).
Eigen::MatrixXd HouseholderR(const Eigen::MatrixXd& m);
// x minimizing || a x - b || for each column of b (a of full column rank).
Eigen::MatrixXd HouseholderSolve(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

// x = R^-1 b for upper-triangular R (k x k, nonzero diagonal), by back
// substitution in a fixed order (Eigen's triangular solve with many
// right-hand sides is blocked by the cache sizes, as its QR is).
Eigen::MatrixXd UpperSolve(const Eigen::MatrixXd& r, const Eigen::MatrixXd& b);
// a^T a and a b by plain loops in a fixed order (the same reason).
Eigen::MatrixXd Gram(const Eigen::MatrixXd& a);
Eigen::MatrixXd Times(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);
// The lower-triangular L with a = L L^T (a symmetric), in a fixed order
// (Eigen's LLT is blocked and multiplies by cache-sized products); false
// when a is not positive definite.
bool Cholesky(const Eigen::MatrixXd& a, Eigen::MatrixXd* l);

}  // namespace armtune::ident
