#include "ident/fourier.h"

#include <numbers>
#include <stdexcept>

#include "common/fast_math.h"

namespace armtune::ident {

void FourierTrajectory::At(double t, double* q, double* dq, double* ddq) const {
  const double w = 2 * std::numbers::pi * base_hz;
  double sn[32], cs[32];
  if (harmonics() > 32) throw std::logic_error("FourierTrajectory::At: at most 32 harmonics");
  for (int l = 1; l <= harmonics(); ++l) FastSinCos(w * l * t, &sn[l - 1], &cs[l - 1]);
  AtPhases(sn, cs, q, dq, ddq);
}

void FourierTrajectory::AtPhases(const double* sin_l, const double* cos_l, double* q, double* dq, double* ddq) const {
  for (int j = 0; j < joints(); ++j) JointAtPhases(j, sin_l, cos_l, q0[j], &q[j], &dq[j], &ddq[j]);
}

void FourierTrajectory::JointAtPhases(int j, const double* sin_l, const double* cos_l, double offset, double* q,
                                      double* dq, double* ddq) const {
  const double w = 2 * std::numbers::pi * base_hz;
  *q = offset, *dq = 0, *ddq = 0;
  for (int l = 1; l <= harmonics(); ++l) {
    const double wl = w * l, aj = a(j, l - 1), bj = b(j, l - 1), s = sin_l[l - 1], c = cos_l[l - 1];
    *q += aj / wl * s - bj / wl * c;
    *dq += aj * c + bj * s;
    *ddq += -aj * wl * s + bj * wl * c;
  }
}

}  // namespace armtune::ident
