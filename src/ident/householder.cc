#include "ident/householder.h"

#include <algorithm>
#include <cmath>

namespace armtune::ident {
namespace {

// Reduces the columns [0, k) of the column-major rows x cols matrix a to
// upper-triangular form in place, applying each reflection to every column
// (the right-hand sides beyond k too).
void Reduce(double* a, long rows, long cols, long k) {
  for (long j = 0; j < std::min(k, rows); ++j) {
    double* cj = a + j * rows;
    double norm2 = 0;
    for (long i = j; i < rows; ++i) norm2 += cj[i] * cj[i];
    if (norm2 == 0) continue;
    const double norm = std::sqrt(norm2);
    const double alpha = cj[j] > 0 ? -norm : norm;
    // v = x - alpha e1 (stored in place of x), v^T v = 2 norm (norm + |x_j|).
    cj[j] -= alpha;
    const double vv = 2 * norm * (norm + std::abs(cj[j] + alpha));
    for (long c = j + 1; c < cols; ++c) {
      double* cc = a + c * rows;
      double s = 0;
      for (long i = j; i < rows; ++i) s += cj[i] * cc[i];
      const double f = 2 * s / vv;
      for (long i = j; i < rows; ++i) cc[i] -= f * cj[i];
    }
    cj[j] = alpha;
    for (long i = j + 1; i < rows; ++i) cj[i] = 0;
  }
}

}  // namespace

Eigen::MatrixXd HouseholderR(const Eigen::MatrixXd& m) {
  const long k = m.cols();
  Eigen::MatrixXd a = m;
  Reduce(a.data(), a.rows(), k, k);
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(k, k);
  const long rows = std::min(a.rows(), k);
  for (long c = 0; c < k; ++c)
    for (long i = 0; i <= std::min(c, rows - 1); ++i) r(i, c) = a(i, c);
  return r;
}

Eigen::MatrixXd HouseholderSolve(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const long k = a.cols(), nb = b.cols();
  Eigen::MatrixXd ab(a.rows(), k + nb);
  ab << a, b;
  Reduce(ab.data(), ab.rows(), k + nb, k);
  Eigen::MatrixXd x(k, nb);
  for (long c = 0; c < nb; ++c)
    for (long i = k - 1; i >= 0; --i) {
      double s = ab(i, k + c);
      for (long l = i + 1; l < k; ++l) s -= ab(i, l) * x(l, c);
      x(i, c) = s / ab(i, i);
    }
  return x;
}

Eigen::MatrixXd UpperSolve(const Eigen::MatrixXd& r, const Eigen::MatrixXd& b) {
  const long k = r.cols();
  Eigen::MatrixXd x(k, b.cols());
  for (long c = 0; c < b.cols(); ++c)
    for (long i = k - 1; i >= 0; --i) {
      double s = b(i, c);
      for (long l = i + 1; l < k; ++l) s -= r(i, l) * x(l, c);
      x(i, c) = s / r(i, i);
    }
  return x;
}

Eigen::MatrixXd Gram(const Eigen::MatrixXd& a) {
  const long n = a.cols(), m = a.rows();
  Eigen::MatrixXd g(n, n);
  for (long i = 0; i < n; ++i)
    for (long j = i; j < n; ++j) {
      double s = 0;
      for (long k = 0; k < m; ++k) s += a(k, i) * a(k, j);
      g(i, j) = g(j, i) = s;
    }
  return g;
}

Eigen::MatrixXd Times(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::MatrixXd c(a.rows(), b.cols());
  for (long j = 0; j < b.cols(); ++j)
    for (long i = 0; i < a.rows(); ++i) {
      double s = 0;
      for (long k = 0; k < a.cols(); ++k) s += a(i, k) * b(k, j);
      c(i, j) = s;
    }
  return c;
}

bool Cholesky(const Eigen::MatrixXd& a, Eigen::MatrixXd* l) {
  const long n = a.rows();
  *l = Eigen::MatrixXd::Zero(n, n);
  for (long j = 0; j < n; ++j) {
    double d = a(j, j);
    for (long k = 0; k < j; ++k) d -= (*l)(j, k) * (*l)(j, k);
    if (!(d > 0)) return false;
    (*l)(j, j) = std::sqrt(d);
    for (long i = j + 1; i < n; ++i) {
      double s = a(i, j);
      for (long k = 0; k < j; ++k) s -= (*l)(i, k) * (*l)(j, k);
      (*l)(i, j) = s / (*l)(j, j);
    }
  }
  return true;
}

}  // namespace armtune::ident
