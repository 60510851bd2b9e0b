// A rigid body from its log-Cholesky coordinates (Rucker and Wensing 2022):
// the map from all of R^10 onto the physically consistent bodies that the
// identification's consistent fit searches over (ident/consistent.h) and
// that an identified arm's uncertainty draws on (model/uncertainty.h).
//
// theta = (alpha, d1, d2, d3, s12, s23, s13, t1, t2, t3) gives the
// pseudo-inertia J = U U^T,
//
//   U = e^alpha [ e^d1  s12   s13   t1 ]
//               [ 0     e^d2  s23   t2 ]
//               [ 0     0     e^d3  t3 ]
//               [ 0     0     0     1  ],
//
// and the body's 10 parameters pi = (m, h = m c, I about the frame's origin:
// xx, xy, xz, yy, yz, zz) are read off J = [Sigma h; h^T m], I = tr(Sigma) 1
// - Sigma. J is positive definite for every theta, so every image is a body
// that can exist (m > 0, inertia about the centre of mass positive definite,
// its principal moments satisfying the triangle inequalities).
#pragma once

#include <cmath>

namespace armtune {

inline constexpr int kLogCholeskyParams = 10;

// The exponential the map uses: std::exp by default (and for automatic
// differentiation's jets); a caller that must give the same bits on every
// CPU passes its own.
struct StdExp {
  template <class T>
  T operator()(const T& x) const {
    using std::exp;
    return exp(x);
  }
};

template <class T, class Exp = StdExp>
void LinkFromLogCholeskyT(const T* th, T* pi, Exp exp_of = {}) {
  const T e = exp_of(th[0]);
  // U (row-major 4 x 4, upper) scaled by e^alpha.
  T u[4][4] = {{e * exp_of(th[1]), e * th[4], e * th[6], e * th[7]},
               {T(0), e * exp_of(th[2]), e * th[5], e * th[8]},
               {T(0), T(0), e * exp_of(th[3]), e * th[9]},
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

}  // namespace armtune
