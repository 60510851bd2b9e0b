#include "common/batch_kernels.h"

#include <algorithm>
#include <cmath>

#include "common/fast_math.h"
#include "common/control_laws.h"

namespace armtune::kernels {

namespace {
// Four doubles as one vector (GCC's and Clang's vector extension: one AVX
// register in the AVX2 and AVX-512 clones, two SSE2 registers in the
// baseline's). Used inside single functions only: as a parameter it would
// change the calling convention between the clones.
typedef double V4 __attribute__((vector_size(32)));
typedef long long M4 __attribute__((vector_size(32)));
}  // namespace
// v = the four doubles at p
#define ARMTUNE_LOAD4(v, p) __builtin_memcpy(&(v), (p), sizeof(V4))
// m = lane by lane, a > m ? a : m (the scalar form's choice, NaN and signed zeros included)
#define ARMTUNE_MAX4(m, a)                                                                          \
  do {                                                                                              \
    const M4 gt_ = (a) > (m);                                                                       \
    (m) = reinterpret_cast<V4>((gt_ & reinterpret_cast<M4>(a)) | (~gt_ & reinterpret_cast<M4>(m))); \
  } while (0)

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
  for (int k = 0; k < n; ++k) s[k] = laws::PidSurface(kp, kd, ki, e[k], dq[k], x[k]);
}

ARMTUNE_CLONES void PidSmcCommand(const double* __restrict e, const double* __restrict dq,
                                  const double* __restrict x, int n, double kp, double kd, double ki,
                                  double k_sal, double sigma, double* __restrict f) {
  for (int k = 0; k < n; ++k) {
    f[k] = laws::SmcCommand(laws::PidSurface(kp, kd, ki, e[k], dq[k], x[k]), k_sal, sigma);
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
                                   const double* __restrict tau, const double* __restrict d, int n,
                                   double t0, double h, double band, double dir, double qf, JointBlock* out) {
  // Per-point terms first (vectorized), then sums in four interleaved partial
  // accumulators: a fixed summation order, the same on every ISA clone.
  constexpr int kMax = 64;  // callers pass PointBatch blocks (kBatch = 64)
  alignas(64) double e2[kMax], ae[kMax], tae[kMax], ov[kMax], at[kMax];
  for (int k = 0; k < n; ++k) {
    ae[k] = std::abs(e[k]);
    e2[k] = e[k] * e[k];
    tae[k] = (t0 + k * h) * ae[k];
    ov[k] = (q[k] - qf) * dir;
    at[k] = std::abs(tau[k]);
  }
  // The four accumulators of a kind are the lanes of one 4-wide vector (GCC
  // left the scalar form unvectorized: measured, 10% of an evaluation of set
  // 2 sat in this loop's scalar adds and maxima). Lane j still sums the
  // points k + j in order, so the sums are the scalar form's to the bit.
  V4 s2v = {0, 0, 0, 0}, sav = s2v, stv = s2v;
  V4 mov = {out->max_over, out->max_over, out->max_over, out->max_over};
  V4 mpv = {out->peak, out->peak, out->peak, out->peak};
  V4 mev = {out->max_ae, out->max_ae, out->max_ae, out->max_ae};
  int k = 0;
  for (; k + 4 <= n; k += 4) {
    V4 a, x2, xt, xo, xp;
    ARMTUNE_LOAD4(a, ae + k);
    ARMTUNE_LOAD4(x2, e2 + k);
    ARMTUNE_LOAD4(xt, tae + k);
    ARMTUNE_LOAD4(xo, ov + k);
    ARMTUNE_LOAD4(xp, at + k);
    s2v += x2;
    sav += a;
    stv += xt;
    ARMTUNE_MAX4(mov, xo);
    ARMTUNE_MAX4(mpv, xp);
    ARMTUNE_MAX4(mev, a);
  }
  double s2[4], sa[4], st[4], mo[4], mp[4], me[4];
  for (int j = 0; j < 4; ++j)
    s2[j] = s2v[j], sa[j] = sav[j], st[j] = stv[j], mo[j] = mov[j], mp[j] = mpv[j], me[j] = mev[j];
  for (int j = 0; k < n; ++k, ++j) {
    s2[j] += e2[k];
    sa[j] += ae[k];
    st[j] += tae[k];
    mo[j] = ov[k] > mo[j] ? ov[k] : mo[j];
    mp[j] = at[k] > mp[j] ? at[k] : mp[j];
    me[j] = ae[k] > me[j] ? ae[k] : me[j];
  }
  // The settling band applies to |d| when given, else to |e|.
  alignas(64) double ad[kMax];
  const double* dist = ae;
  if (d) {
    for (int i = 0; i < n; ++i) ad[i] = std::abs(d[i]);
    dist = ad;
  }
  long outside = -1;
  for (int i = n - 1; i >= 0; --i)
    if (dist[i] > band) {
      outside = i;
      break;
    }
  double tv = 0;
  for (int i = 1; i < n; ++i) tv += std::abs(tau[i] - tau[i - 1]);
  out->sum_e2 = (s2[0] + s2[1]) + (s2[2] + s2[3]);
  out->sum_ae = (sa[0] + sa[1]) + (sa[2] + sa[3]);
  out->sum_tae = (st[0] + st[1]) + (st[2] + st[3]);
  out->max_over = std::max(std::max(mo[0], mo[1]), std::max(mo[2], mo[3]));
  out->peak = std::max(std::max(mp[0], mp[1]), std::max(mp[2], mp[3]));
  out->max_ae = std::max(std::max(me[0], me[1]), std::max(me[2], me[3]));
  out->tv = tv;
  out->last_outside = outside;
}

ARMTUNE_CLONES double SumSquares2(const double* __restrict a, const double* __restrict b, int n) {
  double s = 0;
  for (int k = 0; k < n; ++k) s += a[k] * a[k] + b[k] * b[k];
  return s;
}

}  // namespace armtune::kernels
