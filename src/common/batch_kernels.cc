#include "common/batch_kernels.h"

#include <algorithm>
#include <cmath>

#include "common/fast_math.h"

#define ARMTUNE_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))

namespace armtune::kernels {

ARMTUNE_CLONES void Quartic(const double* __restrict theta, int n, double a0, double a1, double a2,
                            double a3, double a4, double* __restrict out) {
  for (int k = 0; k < n; ++k) {
    const double t = theta[k];
    out[k] = a0 + t * (a1 + t * (a2 + t * (a3 + t * a4)));
  }
}

ARMTUNE_CLONES void PidSurface(const double* __restrict e, const double* __restrict dq,
                               const double* __restrict x, int n, double kp, double kd, double ki,
                               double* __restrict s) {
  for (int k = 0; k < n; ++k) s[k] = kp * e[k] - kd * dq[k] + ki * x[k];
}

ARMTUNE_CLONES void PidSmcCommand(const double* __restrict e, const double* __restrict dq,
                                  const double* __restrict x, int n, double kp, double kd, double ki,
                                  double k_sal, double sigma, double* __restrict f) {
  for (int k = 0; k < n; ++k) {
    const double s = kp * e[k] - kd * dq[k] + ki * x[k];
    f[k] = s + k_sal * std::copysign(FastPowNonNeg(std::abs(s), sigma), s);
  }
}

ARMTUNE_CLONES void ComputedTorque(const double* __restrict q2, const double* __restrict f0,
                                   const double* __restrict f1, int n, const double* __restrict b,
                                   double* __restrict tau0, double* __restrict tau1) {
  const double b00 = b[0], b01 = b[1], b11 = b[2], c00 = b[3], c01 = b[4];
  for (int k = 0; k < n; ++k) {
    const double c = FastCos(q2[k]);
    const double m01 = b01 + c01 * c;
    tau0[k] = (b00 + c00 * c) * f0[k] + m01 * f1[k];
    tau1[k] = m01 * f0[k] + b11 * f1[k];
  }
}

ARMTUNE_CLONES void JointBlockSums(const double* __restrict e, const double* __restrict q,
                                   const double* __restrict tau, int n, double t0, double h,
                                   double band, double dir, double qf, JointBlock* out) {
  double se2 = 0, sae = 0, stae = 0, over = out->max_over, peak = out->peak, tv = 0;
  long outside = -1;
  for (int k = 0; k < n; ++k) {
    const double ae = std::abs(e[k]);
    se2 += e[k] * e[k];
    sae += ae;
    stae += (t0 + k * h) * ae;
    const double o = (q[k] - qf) * dir;
    over = o > over ? o : over;
    const double at = std::abs(tau[k]);
    peak = at > peak ? at : peak;
    outside = ae > band ? k : outside;
  }
  for (int k = 1; k < n; ++k) tv += std::abs(tau[k] - tau[k - 1]);
  out->sum_e2 = se2;
  out->sum_ae = sae;
  out->sum_tae = stae;
  out->max_over = over;
  out->peak = peak;
  out->tv = tv;
  out->last_outside = outside;
}

ARMTUNE_CLONES double SumSquares2(const double* __restrict a, const double* __restrict b, int n) {
  double s = 0;
  for (int k = 0; k < n; ++k) s += a[k] * a[k] + b[k] * b[k];
  return s;
}

}  // namespace armtune::kernels
