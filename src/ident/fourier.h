// A finite Fourier series per joint (Swevers, Ganseman, Tukel, de Schutter
// and Van Brussel 1997), the exciting trajectory of identification:
//
//   q_j(t)   = q0_j + sum_l  a_jl / (w l) sin(w l t) - b_jl / (w l) cos(w l t)
//   dq_j(t)  =        sum_l  a_jl cos(w l t) + b_jl sin(w l t)
//   ddq_j(t) =        sum_l -a_jl w l sin(w l t) + b_jl w l cos(w l t)
//
// w = 2 pi base_hz, l = 1..harmonics: periodic with period 1 / base_hz.
#pragma once

#include <Eigen/Core>

namespace armtune::ident {

struct FourierTrajectory {
  double base_hz = 0.1;
  Eigen::MatrixXd a, b;  // joints x harmonics
  Eigen::VectorXd q0;    // joints
  int joints() const { return static_cast<int>(a.rows()); }
  int harmonics() const { return static_cast<int>(a.cols()); }
  // q, dq, ddq at t (arrays of joints()).
  void At(double t, double* q, double* dq, double* ddq) const;
  // The same from sin(w l t) and cos(w l t), l = 1..harmonics(), already
  // computed (a caller that evaluates one grid many times tabulates them).
  void AtPhases(const double* sin_l, const double* cos_l, double* q, double* dq, double* ddq) const;
  // Joint j's series alone, from `offset` instead of q0[j] (0: its shape).
  void JointAtPhases(int j, const double* sin_l, const double* cos_l, double offset, double* q, double* dq,
                     double* ddq) const;
};

}  // namespace armtune::ident
