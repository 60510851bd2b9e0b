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
  const double w = 2 * std::numbers::pi * base_hz;
  for (int j = 0; j < joints(); ++j) {
    q[j] = q0[j], dq[j] = 0, ddq[j] = 0;
    for (int l = 1; l <= harmonics(); ++l) {
      const double wl = w * l, aj = a(j, l - 1), bj = b(j, l - 1), s = sin_l[l - 1], c = cos_l[l - 1];
      q[j] += aj / wl * s - bj / wl * c;
      dq[j] += aj * c + bj * s;
      ddq[j] += -aj * wl * s + bj * wl * c;
    }
  }
}

}  // namespace armtune::ident
