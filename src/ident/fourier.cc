#include "ident/fourier.h"

#include <numbers>

#include "common/fast_math.h"

namespace armtune::ident {

void FourierTrajectory::At(double t, double* q, double* dq, double* ddq) const {
  const double w = 2 * std::numbers::pi * base_hz;
  for (int j = 0; j < joints(); ++j) q[j] = q0[j], dq[j] = 0, ddq[j] = 0;
  for (int l = 1; l <= harmonics(); ++l) {
    double s, c;
    FastSinCos(w * l * t, &s, &c);
    const double wl = w * l;
    for (int j = 0; j < joints(); ++j) {
      const double aj = a(j, l - 1), bj = b(j, l - 1);
      q[j] += aj / wl * s - bj / wl * c;
      dq[j] += aj * c + bj * s;
      ddq[j] += -aj * wl * s + bj * wl * c;
    }
  }
}

}  // namespace armtune::ident
