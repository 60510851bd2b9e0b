#include "model/rigid_chain.h"

#include "common/fast_math.h"
#include "model/drives.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace armtune::rigid {

// Every kernel below runs in variants compiled for AVX-512, AVX2 + FMA and
// the x86-64 baseline, the one this CPU supports picked when the program
// loads (as the metric kernels of common/batch_kernels.cc), its loops over
// the joints fully unrolled. Measured on one PUMA 560 evaluation (medians
// of 3): 13.0 ms with the baseline's code, 11.7 ms with AVX2 + FMA, 10.6 ms
// unrolled as well (callgrind: 184 M instructions, then 113 M); the batch
// pass over the grid's points needs the vector width itself.
#if defined(__x86_64__) && defined(__ELF__) && defined(__GLIBC__) && !defined(ARMTUNE_NO_CLONES)
#define ARMTUNE_RIGID_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define ARMTUNE_RIGID_CLONES
#endif
// GCC inlines the whole lane recursion into each clone on request; clang
// refuses flatten next to target_clones and inlines the templates by itself.
#if defined(__clang__)
#define ARMTUNE_RIGID_FLATTEN
#else
#define ARMTUNE_RIGID_FLATTEN __attribute__((flatten))
#endif

namespace {

// Plain 3-vectors and row-major 3 x 3 matrices of doubles (declared in the
// header, as the packed body data). Why not Eigen's fixed-size 3 x 3 types:
// measured side by side in BM_ChainForwardDynamicsAba/N:6 on this machine,
// the articulated-body pass went from 844 ns on Eigen's types to 697 ns on
// these (Newton-Euler: no difference); GCC keeps fewer temporaries of these
// chains of 3-element products in memory. The tests check both the KDL path
// and an independent Euler-Lagrange model against these.
// Templates over T = double and Lane4 (common/lanes.h): the lanes of
// ForwardDynamicsLanes run these same bodies, one chain per lane.
template <class T>
ARMTUNE_LANE_INLINE V3T<T> operator+(const V3T<T>& a, const V3T<T>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class T>
ARMTUNE_LANE_INLINE V3T<T> operator-(const V3T<T>& a, const V3T<T>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class T>
ARMTUNE_LANE_INLINE V3T<T> operator*(T s, const V3T<T>& a) { return {s * a.x, s * a.y, s * a.z}; }
template <class T>
ARMTUNE_LANE_INLINE V3T<T>& operator+=(V3T<T>& a, const V3T<T>& b) { return a = a + b; }
template <class T>
ARMTUNE_LANE_INLINE T Dot(const V3T<T>& a, const V3T<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T>
ARMTUNE_LANE_INLINE V3T<T> Cross(const V3T<T>& a, const V3T<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

template <class T>
ARMTUNE_LANE_INLINE V3T<T> operator*(const M3T<T>& a, const V3T<T>& v) {
  return {a.m[0] * v.x + a.m[1] * v.y + a.m[2] * v.z, a.m[3] * v.x + a.m[4] * v.y + a.m[5] * v.z,
          a.m[6] * v.x + a.m[7] * v.y + a.m[8] * v.z};
}
// a^T v
template <class T>
ARMTUNE_LANE_INLINE V3T<T> TMul(const M3T<T>& a, const V3T<T>& v) {
  return {a.m[0] * v.x + a.m[3] * v.y + a.m[6] * v.z, a.m[1] * v.x + a.m[4] * v.y + a.m[7] * v.z,
          a.m[2] * v.x + a.m[5] * v.y + a.m[8] * v.z};
}
template <class T>
ARMTUNE_LANE_INLINE M3T<T> operator+(const M3T<T>& a, const M3T<T>& b) {
  M3T<T> r;
  for (int k = 0; k < 9; ++k) r.m[k] = a.m[k] + b.m[k];
  return r;
}
template <class T>
ARMTUNE_LANE_INLINE M3T<T>& operator+=(M3T<T>& a, const M3T<T>& b) { return a = a + b; }
// a b
template <class T>
ARMTUNE_LANE_INLINE M3T<T> Mul(const M3T<T>& a, const M3T<T>& b) {
  M3T<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[3 * i + j] = a(i, 0) * b(0, j) + a(i, 1) * b(1, j) + a(i, 2) * b(2, j);
  return r;
}
// a b^T
inline M3 MulT(const M3& a, const M3& b) {
  M3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[3 * i + j] = a(i, 0) * b(j, 0) + a(i, 1) * b(j, 1) + a(i, 2) * b(j, 2);
  return r;
}
// r s r^T for a symmetric s: symmetric, 6 entries computed.
template <class T>
ARMTUNE_LANE_INLINE M3T<T> Congruence(const M3T<T>& r, const M3T<T>& s) {
  const M3T<T> t = Mul(r, s);
  M3T<T> out;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) out.m[3 * i + j] = out.m[3 * j + i] = t(i, 0) * r(j, 0) + t(i, 1) * r(j, 1) + t(i, 2) * r(j, 2);
  return out;
}
// [p]x a and a [p]x
inline M3 SkewMul(const V3& p, const M3& a) {
  M3 r;
  for (int j = 0; j < 3; ++j) {
    r.m[j] = p.y * a(2, j) - p.z * a(1, j);
    r.m[3 + j] = p.z * a(0, j) - p.x * a(2, j);
    r.m[6 + j] = p.x * a(1, j) - p.y * a(0, j);
  }
  return r;
}
inline M3 MulSkew(const M3& a, const V3& p) {
  M3 r;
  for (int i = 0; i < 3; ++i) {
    r.m[3 * i] = a(i, 1) * p.z - a(i, 2) * p.y;
    r.m[3 * i + 1] = a(i, 2) * p.x - a(i, 0) * p.z;
    r.m[3 * i + 2] = a(i, 0) * p.y - a(i, 1) * p.x;
  }
  return r;
}
inline M3 Load(const Eigen::Matrix3d& e) {
  M3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[3 * i + j] = e(i, j);
  return r;
}
inline V3 Load(const Eigen::Vector3d& e) { return {e.x(), e.y(), e.z()}; }

using Body = PackedBody;
// Every packed body's joint turns about its own z axis (RigidChain::Prepare
// re-expresses each body in such a frame), so the motion subspace is e_z:
// S dq = (0, 0, dq), S^T f = f.z, and what multiplies by S costs a copy.
// a x (0, 0, s)
inline V3 CrossZ(const V3& a, double s) { return {a.y * s, -a.x * s, 0.0}; }
// a += a' x (0, 0, s), the z entry unchanged
template <class T>
ARMTUNE_LANE_INLINE void AddCrossZ(V3T<T>& a, const V3T<T>& b, T s) {
  a.x += b.y * s;
  a.y -= b.x * s;
}

// A body's orientation in its parent's frame at angle q: R0 Rz(q), 12 flops.
template <class T>
ARMTUNE_LANE_INLINE M3T<T> Rotation(const PackedBodyT<T>& b, T q) {
  T s, c;
  FastSinCos(q, &s, &c);
  M3T<T> r;
  for (int i = 0; i < 3; ++i) {
    const T r0 = b.r0.m[3 * i], r1 = b.r0.m[3 * i + 1];
    r.m[3 * i] = c * r0 + s * r1;
    r.m[3 * i + 1] = c * r1 - s * r0;
    r.m[3 * i + 2] = b.r0.m[3 * i + 2];
  }
  return r;
}

// A spatial inertia (rigid or articulated) as 3 x 3 blocks, acting on a
// motion (w; v) as (A w + B v; B^T w + C v); A and C symmetric.
struct Inertia6 {
  M3 a, b, c;
  static Inertia6 Of(const Body& body) {
    Inertia6 i;
    i.a = body.i_o;
    const V3& h = body.h;
    i.b = M3{{0, -h.z, h.y, h.z, 0, -h.x, -h.y, h.x, 0}};
    i.c = M3{{body.m, 0, 0, 0, body.m, 0, 0, 0, body.m}};
    return i;
  }
  // X^T I X for the motion transform X from the parent's frame to this
  // body's (pose R, p): the inertia expressed in the parent's frame. With
  // X^T = [1 P; 0 1] [R 0; 0 R], P = [p]x:
  //   A'' = A' + P B'^T - B' P - P C' P,  B'' = B' + P C',  C'' = C',
  // A' = R A R^T, B' = R B R^T, C' = R C R^T.
  Inertia6 ToParent(const M3& r, const V3& p) const {
    const M3 a1 = Congruence(r, a), b1 = MulT(Mul(r, b), r), c1 = Congruence(r, c);
    const M3 pc = SkewMul(p, c1);   // P C'
    const M3 b1p = MulSkew(b1, p);  // B' P
    const M3 pcp = MulSkew(pc, p);  // P C' P
    Inertia6 out;
    // P B'^T = -(B' P)^T (P skew), so A'' = A' - (B' P)^T - B' P - P C' P.
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out.a.m[3 * i + j] = a1(i, j) - b1p(j, i) - b1p(i, j) - pcp(i, j);
    out.b = b1 + pc;
    out.c = c1;
    return out;
  }
  void Add(const Inertia6& o) {
    a += o.a;
    b += o.b;
    c += o.c;
  }
};

// A rigid body's inertia (m, h = m c, I about the origin) moved to the
// parent's frame (pose R, p): h' = R h + m p and, with u = R h,
//   I' = R I R^T - (p u^T + u p^T) + 2 (u.p) 1 - m (p p^T - (p.p) 1).
// CRBA's composite inertias stay rigid, so this costs a third of ToParent.
template <class T>
struct Rigid {
  T m;
  V3T<T> h;
  M3T<T> i;
  ARMTUNE_LANE_INLINE Rigid ToParent(const M3T<T>& r, const V3T<T>& p) const {
    const V3T<T> u = r * h;
    Rigid out;
    out.m = m;
    out.h = u + m * p;
    out.i = Congruence(r, i);
    const T d = 2.0 * Dot(u, p) + m * Dot(p, p);
    const T pv[3] = {p.x, p.y, p.z}, uv[3] = {u.x, u.y, u.z};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        out.i.m[3 * a + b] += -(pv[a] * uv[b] + uv[a] * pv[b]) - m * pv[a] * pv[b] + (a == b ? d : T{});
    return out;
  }
};

// kVel: dq is nonzero (else every velocity term vanishes: the controller's
// B^ f and G^, and the metric grid's torques, take that cheaper pass).
// The bodies' orientations R_i(q_i) in their parents' frames.
// C is RigidChain (T = double) or ChainLanes (T = Lane4).
template <int N, class C, class T>
ARMTUNE_LANE_INLINE std::array<M3T<T>, N> Rotations(const C& c, const T* q) {
  std::array<M3T<T>, N> r;
  #pragma GCC unroll 7
  for (int i = 0; i < N; ++i) r[i] = Rotation(c.packed[static_cast<size_t>(i)], q[i]);
  return r;
}

template <int N, bool kVel, class C, class T>
ARMTUNE_LANE_INLINE void RneaAt(const C& c, const std::array<M3T<T>, N>& r, const T* dq, const T* ddq, bool gravity,
                                T* tau) {
  const PackedBodyT<T>* bd = c.packed.data();
  std::array<V3T<T>, N> n, f;
  V3T<T> w{T{}, T{}, T{}}, v{T{}, T{}, T{}}, aw{T{}, T{}, T{}}, av{T{}, T{}, gravity ? c.g : T{}};
  #pragma GCC unroll 7
  for (int i = 0; i < N; ++i) {
    const PackedBodyT<T>& b = bd[i];
    const T qdd = ddq ? ddq[i] : T{};
    // v_i = X v_{i-1} + s dq; a_i = X a_{i-1} + s ddq + v_i x s dq.
    const V3T<T> avn = TMul(r[i], av + Cross(aw, b.p0));
    aw = TMul(r[i], aw);
    aw.z += qdd;
    av = avn;
    if constexpr (kVel) {
      v = TMul(r[i], v + Cross(w, b.p0));
      w = TMul(r[i], w);
      w.z += dq[i];
      AddCrossZ(aw, w, dq[i]);
      AddCrossZ(av, v, dq[i]);
    }
    // f_i = I a_i + v_i x* I v_i.
    n[i] = b.i_o * aw + Cross(b.h, av);
    f[i] = b.m * av - Cross(b.h, aw);
    if constexpr (kVel) {
      const V3T<T> ln = b.i_o * w + Cross(b.h, v), lf = b.m * v - Cross(b.h, w);
      n[i] += Cross(w, ln) + Cross(v, lf);
      f[i] += Cross(w, lf);
    }
  }
  #pragma GCC unroll 7
  for (int i = N - 1; i >= 0; --i) {
    tau[i] = n[i].z;
    if (i > 0) {
      const V3T<T> fp = r[i] * f[i];
      n[i - 1] += r[i] * n[i] + Cross(bd[i].p0, fp);
      f[i - 1] += fp;
    }
  }
  if (c.has_armature && ddq)
    #pragma GCC unroll 7
    for (int i = 0; i < N; ++i) tau[i] += bd[i].armature * ddq[i];
}

template <int N>
inline void InverseDynamicsImpl(const RigidChain& c, const double* q, const double* dq, const double* ddq,
                                bool gravity, double* tau) {
  if (dq)
    RneaAt<N, true>(c, Rotations<N>(c, q), dq, ddq, gravity, tau);
  else
    RneaAt<N, false>(c, Rotations<N>(c, q), dq, ddq, gravity, tau);
}

// Forward dynamics by the articulated-body algorithm (Featherstone, table
// 7.1), in body coordinates. Measured against CRBA + Newton-Euler +
// Cholesky (ForwardDynamicsCrba) in BM_ChainForwardDynamics*, medians of 5
// side by side: first (on the Rodrigues rotations and the generic axis),
// ABA against CRBA: N = 2: 169 ns against 149; N = 3: 297 against 286;
// N = 6: 681 against 695; N = 7: 789 against 829, so CRBA ran up to three
// joints and ABA from four on. With the joint axes made z, armtune's own
// Cholesky, the AVX-512 / AVX2 variants and fully unrolled loops, medians of
// 5: N = 2: 85 against 56; N = 3: 174 against 113; N = 6: 441 against 330;
// N = 7: 636 against 454. CRBA + Cholesky is now the faster at every N, and
// ForwardDynamics<N> runs it; ABA stays callable (the tests' second method).
// (An ABA in base coordinates, which sums articulated inertias without the
// 6 x 6 congruence, was measured too: 8 % fewer instructions at N = 6 and
// twice the rounding error against KDL; dropped.)
template <int N>
inline void AbaImpl(const RigidChain& c, const double* q, const double* dq, const double* tau, double* ddq) {
  const Body* bd = c.packed.data();
  std::array<M3, N> r;
  std::array<V3, N> cw, cv, pn, pf, un, uf;
  std::array<Inertia6, N> ia;
  std::array<double, N> d, u;
  V3 w{0, 0, 0}, v{0, 0, 0};
  #pragma GCC unroll 7
  for (int i = 0; i < N; ++i) {
    const Body& b = bd[i];
    r[i] = Rotation(b, q[i]);
    v = TMul(r[i], v + Cross(w, b.p0));
    w = TMul(r[i], w);
    w.z += dq[i];
    cw[i] = CrossZ(w, dq[i]);
    cv[i] = CrossZ(v, dq[i]);
    ia[i] = Inertia6::Of(b);
    const V3 ln = b.i_o * w + Cross(b.h, v), lf = b.m * v - Cross(b.h, w);
    pn[i] = Cross(w, ln) + Cross(v, lf);
    pf[i] = Cross(w, lf);
  }
  #pragma GCC unroll 7
  for (int i = N - 1; i >= 0; --i) {
    const Body& b = bd[i];
    const Inertia6& I = ia[i];
    un[i] = {I.a(0, 2), I.a(1, 2), I.a(2, 2)};  // U = I_A S
    uf[i] = {I.b(2, 0), I.b(2, 1), I.b(2, 2)};
    d[i] = un[i].z + b.armature;  // the rotor spins with the joint alone
    u[i] = tau[i] - pn[i].z;
    if (i > 0) {
      const double inv = 1.0 / d[i];
      const double nv[3] = {un[i].x, un[i].y, un[i].z}, fv[3] = {uf[i].x, uf[i].y, uf[i].z};
      Inertia6 a;
      for (int x = 0; x < 3; ++x)
        for (int y = 0; y < 3; ++y) {
          a.a.m[3 * x + y] = I.a(x, y) - inv * nv[x] * nv[y];
          a.b.m[3 * x + y] = I.b(x, y) - inv * nv[x] * fv[y];
          a.c.m[3 * x + y] = I.c(x, y) - inv * fv[x] * fv[y];
        }
      // pa = pA + Ia c + U u / D, then to the parent as a force.
      const double ud = inv * u[i];
      const V3 an = pn[i] + a.a * cw[i] + a.b * cv[i] + ud * un[i];
      const V3 af = pf[i] + TMul(a.b, cw[i]) + a.c * cv[i] + ud * uf[i];
      ia[i - 1].Add(a.ToParent(r[i], b.p0));
      const V3 fp = r[i] * af;
      pn[i - 1] += r[i] * an + Cross(b.p0, fp);
      pf[i - 1] += fp;
    }
  }
  V3 aw{0, 0, 0}, av{0, 0, c.g};
  #pragma GCC unroll 7
  for (int i = 0; i < N; ++i) {
    const Body& b = bd[i];
    const V3 avn = TMul(r[i], av + Cross(aw, b.p0)) + cv[i];
    aw = TMul(r[i], aw) + cw[i];
    av = avn;
    ddq[i] = (u[i] - Dot(un[i], aw) - Dot(uf[i], av)) / d[i];
    aw.z += ddq[i];
  }
}

// B(q) by the composite-rigid-body algorithm (Featherstone, table 6.2).
template <int N, class C, class T>
ARMTUNE_LANE_INLINE void MassMatrixAt(const C& c, const std::array<M3T<T>, N>& r, T* bm) {
  const PackedBodyT<T>* bd = c.packed.data();
  std::array<Rigid<T>, N> ic;
  #pragma GCC unroll 7
  for (int i = 0; i < N; ++i) ic[i] = {bd[i].m, bd[i].h, bd[i].i_o};
  #pragma GCC unroll 7
  for (int i = N - 1; i > 0; --i) {
    const Rigid<T> up = ic[i].ToParent(r[i], bd[i].p0);
    ic[i - 1].m += up.m;
    ic[i - 1].h += up.h;
    ic[i - 1].i += up.i;
  }
  #pragma GCC unroll 7
  for (int i = 0; i < N; ++i) {
    // F = Ic S, a force in body i: (I e_z; e_z x h).
    const M3T<T>& ii = ic[i].i;
    V3T<T> fn{ii(0, 2), ii(1, 2), ii(2, 2)}, ff{-ic[i].h.y, ic[i].h.x, T{}};
    bm[i + N * i] = fn.z + bd[i].armature;
    #pragma GCC unroll 7
    for (int j = i; j > 0; --j) {
      const V3T<T> fp = r[j] * ff;
      fn = r[j] * fn + Cross(bd[j].p0, fp);
      ff = fp;
      const T hij = fn.z;
      bm[i + N * (j - 1)] = hij;
      bm[(j - 1) + N * i] = hij;
    }
  }
}

template <int N>
inline void MassMatrixImpl(const RigidChain& c, const double* q, double* bm) {
  MassMatrixAt<N>(c, Rotations<N>(c, q), bm);
}

// B(q) and C(q, dq) + G(q) at one state, the orientations computed once.
template <int N, class C, class T>
ARMTUNE_LANE_INLINE void MassMatrixAndBiasImpl(const C& c, const T* q, const T* dq, T* bm, T* bias) {
  const std::array<M3T<T>, N> r = Rotations<N>(c, q);
  MassMatrixAt<N>(c, r, bm);
  RneaAt<N, true>(c, r, dq, static_cast<const T*>(nullptr), true, bias);
}

template <int N, class T>
ARMTUNE_LANE_INLINE void CholeskyFactorImpl(const T* b, T* l, T* inv_diag) {
  #pragma GCC unroll 7
  for (int j = 0; j < N; ++j) {
    T d = b[j + N * j];
    #pragma GCC unroll 7
    for (int k = 0; k < j; ++k) d -= l[j + N * k] * l[j + N * k];
    const T ljj = LaneOps<T>::Sqrt(d);  // NaN unless positive definite
    const T inv = 1.0 / ljj;
    l[j + N * j] = ljj;
    inv_diag[j] = inv;
    #pragma GCC unroll 7
    for (int i = j + 1; i < N; ++i) {
      T s = b[i + N * j];
      #pragma GCC unroll 7
      for (int k = 0; k < j; ++k) s -= l[i + N * k] * l[j + N * k];
      l[i + N * j] = s * inv;
    }
  }
}

template <int N, class T>
ARMTUNE_LANE_INLINE void CholeskySolveImpl(const T* l, const T* inv_diag, const T* rhs, T* x) {
  T y[N];
  #pragma GCC unroll 7
  for (int i = 0; i < N; ++i) {  // L y = rhs
    T s = rhs[i];
    #pragma GCC unroll 7
    for (int k = 0; k < i; ++k) s -= l[i + N * k] * y[k];
    y[i] = s * inv_diag[i];
  }
  #pragma GCC unroll 7
  for (int i = N - 1; i >= 0; --i) {  // L^T x = y
    T s = y[i];
    #pragma GCC unroll 7
    for (int k = i + 1; k < N; ++k) s -= l[k + N * i] * y[k];
    y[i] = s * inv_diag[i];
  }
  #pragma GCC unroll 7
  for (int i = 0; i < N; ++i) x[i] = y[i];
}

template <int N>
inline void CrbaImpl(const RigidChain& c, const double* q, const double* dq, const double* tau, double* ddq) {
  double b[N * N], bias[N], t[N], l[N * N], inv[N];
  MassMatrixAndBiasImpl<N>(c, q, dq, b, bias);
  for (int i = 0; i < N; ++i) t[i] = tau[i] - bias[i];
  CholeskyFactorImpl<N>(b, l, inv);
  CholeskySolveImpl<N>(l, inv, t, ddq);
}

// One cloned, flattened entry point per kernel and joint count (Clang
// accepts target_clones on plain functions only, not on templates).
#define ARMTUNE_RIGID_ENTRIES(N)                                                                                 \
  ARMTUNE_RIGID_CLONES ARMTUNE_RIGID_FLATTEN void Id##N(const RigidChain& c, const double* q, const double* dq,  \
                                                        const double* ddq, bool gravity, double* tau) {          \
    InverseDynamicsImpl<N>(c, q, dq, ddq, gravity, tau);                                                         \
  }                                                                                                              \
  ARMTUNE_RIGID_CLONES ARMTUNE_RIGID_FLATTEN void Aba##N(const RigidChain& c, const double* q, const double* dq, \
                                                         const double* tau, double* ddq) {                      \
    AbaImpl<N>(c, q, dq, tau, ddq);                                                                              \
  }                                                                                                              \
  ARMTUNE_RIGID_CLONES ARMTUNE_RIGID_FLATTEN void Crba##N(const RigidChain& c, const double* q, const double* dq, \
                                                          const double* tau, double* ddq) {                      \
    CrbaImpl<N>(c, q, dq, tau, ddq);                                                                             \
  }                                                                                                              \
  ARMTUNE_RIGID_CLONES ARMTUNE_RIGID_FLATTEN void Mm##N(const RigidChain& c, const double* q, double* b) {       \
    MassMatrixImpl<N>(c, q, b);                                                                                  \
  }                                                                                                              \
  ARMTUNE_RIGID_CLONES ARMTUNE_RIGID_FLATTEN void Mmb##N(const RigidChain& c, const double* q, const double* dq, \
                                                         double* b, double* bias) {                              \
    MassMatrixAndBiasImpl<N>(c, q, dq, b, bias);                                                                 \
  }                                                                                                              \
  ARMTUNE_RIGID_CLONES ARMTUNE_RIGID_FLATTEN void CholF##N(const double* b, double* l, double* inv) {            \
    CholeskyFactorImpl<N>(b, l, inv);                                                                            \
  }                                                                                                              \
  ARMTUNE_RIGID_CLONES ARMTUNE_RIGID_FLATTEN void CholS##N(const double* l, const double* inv, const double* rhs, \
                                                           double* x) {                                          \
    CholeskySolveImpl<N>(l, inv, rhs, x);                                                                        \
  }
// ForwardDynamics (CrbaImpl, and ChainDynamics' shared path: B and C + G in
// one pass, then L L^T = B and the two triangular solves) on lanes.
template <int N>
inline void CrbaLanesImpl(const ChainLanes& c, const double (*q)[kLanes], const double (*dq)[kLanes],
                          const double (*tau)[kLanes], double (*ddq)[kLanes]) {
  Lane4 ql[N], dql[N], tl[N], b[N * N], bias[N], t[N], l[N * N], inv[N], x[N];
  for (int i = 0; i < N; ++i) ql[i] = LoadLanes(q[i]), dql[i] = LoadLanes(dq[i]), tl[i] = LoadLanes(tau[i]);
  if (c.any_friction)  // tau - F(dq) where the arm has friction, tau itself elsewhere
    for (int i = 0; i < N; ++i)
      tl[i] = LaneOps<Lane4>::Select(c.friction, tl[i] - DriveFriction(c.damping[i], c.coulomb[i], c.v_f, dql[i]),
                                     tl[i]);
  MassMatrixAndBiasImpl<N>(c, ql, dql, b, bias);
  for (int i = 0; i < N; ++i) t[i] = tl[i] - bias[i];
  CholeskyFactorImpl<N>(b, l, inv);
  CholeskySolveImpl<N>(l, inv, t, x);
  for (int i = 0; i < N; ++i) StoreLanes(x[i], ddq[i]);
}
#define ARMTUNE_RIGID_LANE_ENTRY(N)                                                                            \
  ARMTUNE_RIGID_CLONES ARMTUNE_RIGID_FLATTEN void CrbaLanes##N(const ChainLanes& c, const double (*q)[kLanes],  \
                                                               const double (*dq)[kLanes],                      \
                                                               const double (*tau)[kLanes], double (*ddq)[kLanes]) { \
    CrbaLanesImpl<N>(c, q, dq, tau, ddq);                                                                      \
  }
ARMTUNE_RIGID_LANE_ENTRY(1)
ARMTUNE_RIGID_LANE_ENTRY(2)
ARMTUNE_RIGID_LANE_ENTRY(3)
ARMTUNE_RIGID_LANE_ENTRY(4)
ARMTUNE_RIGID_LANE_ENTRY(5)
ARMTUNE_RIGID_LANE_ENTRY(6)
ARMTUNE_RIGID_LANE_ENTRY(7)
#undef ARMTUNE_RIGID_LANE_ENTRY
ARMTUNE_RIGID_ENTRIES(1)
ARMTUNE_RIGID_ENTRIES(2)
ARMTUNE_RIGID_ENTRIES(3)
ARMTUNE_RIGID_ENTRIES(4)
ARMTUNE_RIGID_ENTRIES(5)
ARMTUNE_RIGID_ENTRIES(6)
ARMTUNE_RIGID_ENTRIES(7)
#undef ARMTUNE_RIGID_ENTRIES
// F##N(args) for the template argument N.
#define ARMTUNE_RIGID_PICK(F, ...)         \
  if constexpr (N == 1) F##1(__VA_ARGS__); \
  else if constexpr (N == 2) F##2(__VA_ARGS__); \
  else if constexpr (N == 3) F##3(__VA_ARGS__); \
  else if constexpr (N == 4) F##4(__VA_ARGS__); \
  else if constexpr (N == 5) F##5(__VA_ARGS__); \
  else if constexpr (N == 6) F##6(__VA_ARGS__); \
  else F##7(__VA_ARGS__)
}  // namespace

template <int N>
void InverseDynamics(const RigidChain& c, const double* q, const double* dq, const double* ddq, bool gravity,
                     double* tau) {
  ARMTUNE_RIGID_PICK(Id, c, q, dq, ddq, gravity, tau);
}
template <int N>
void ForwardDynamics(const RigidChain& c, const double* q, const double* dq, const double* tau, double* ddq) {
  ARMTUNE_RIGID_PICK(Crba, c, q, dq, tau, ddq);
}
template <int N>
void ForwardDynamicsCrba(const RigidChain& c, const double* q, const double* dq, const double* tau, double* ddq) {
  ForwardDynamics<N>(c, q, dq, tau, ddq);  // the method ForwardDynamics runs, under its own name
}
template <int N>
void ForwardDynamicsAba(const RigidChain& c, const double* q, const double* dq, const double* tau, double* ddq) {
  ARMTUNE_RIGID_PICK(Aba, c, q, dq, tau, ddq);
}
template <int N>
void MassMatrix(const RigidChain& c, const double* q, double* b) {
  ARMTUNE_RIGID_PICK(Mm, c, q, b);
}
template <int N>
void MassMatrixAndBias(const RigidChain& c, const double* q, const double* dq, double* b, double* bias) {
  ARMTUNE_RIGID_PICK(Mmb, c, q, dq, b, bias);
}
template <int N>
void CholeskyFactor(const double* b, double* l, double* inv_diag) {
  ARMTUNE_RIGID_PICK(CholF, b, l, inv_diag);
}
template <int N>
void CholeskySolve(const double* l, const double* inv_diag, const double* rhs, double* x) {
  ARMTUNE_RIGID_PICK(CholS, l, inv_diag, rhs, x);
}
#undef ARMTUNE_RIGID_PICK

// --- the same Newton-Euler pass over a block of points ---------------------
//
// The metric pass needs the controller's torque at every point of the 1 ms
// grid (10 001 a run): there the states are all known at once, so the pass
// runs over kGridLanes points side by side, each line of the scalar recursion a
// loop over the lanes that the compiler vectorizes (4 doubles with AVX2, 8
// with AVX-512; the cloned variants below are picked when the program loads,
// like the metric kernels of common/batch_kernels.cc). FastSinCos is
// branch-free for this reason.

namespace {
constexpr int kGridLanes = 8;

// out += a x b, on one lane's arrays.
inline void CrossAdd(const double* a, const double* b, double* out) {
  out[0] += a[1] * b[2] - a[2] * b[1];
  out[1] += a[2] * b[0] - a[0] * b[2];
  out[2] += a[0] * b[1] - a[1] * b[0];
}

// The body's rigid inertia on the motion (w; v): (I_o w + h x v; m v - h x w).
inline void ApplyInertia(const Body& b, const double* w, const double* v, double* n, double* f) {
  const double* io = b.i_o.m;
  const double h[3] = {b.h.x, b.h.y, b.h.z};
  for (int j = 0; j < 3; ++j) n[j] = io[3 * j] * w[0] + io[3 * j + 1] * w[1] + io[3 * j + 2] * w[2];
  CrossAdd(h, v, n);
  f[0] = b.m * v[0] - (h[1] * w[2] - h[2] * w[1]);
  f[1] = b.m * v[1] - (h[2] * w[0] - h[0] * w[2]);
  f[2] = b.m * v[2] - (h[0] * w[1] - h[1] * w[0]);
}

template <int N, bool kVel>
inline void RneaLanes(const RigidChain& c, const double (&q)[N][kGridLanes], const double (&dq)[N][kGridLanes],
                      const double (&ddq)[N][kGridLanes], bool gravity, double (&tau)[N][kGridLanes]) {
  const Body* bd = c.packed.data();
  double r[N][9][kGridLanes];
  double n[N][3][kGridLanes], f[N][3][kGridLanes];
  double w[3][kGridLanes] = {}, v[3][kGridLanes] = {}, aw[3][kGridLanes] = {}, av[3][kGridLanes] = {};
  const double g = gravity ? c.g : 0.0;
  for (int k = 0; k < kGridLanes; ++k) av[2][k] = g;
  for (int i = 0; i < N; ++i) {
    const Body& b = bd[i];
    for (int k = 0; k < kGridLanes; ++k) {
      double sn, cs;
      FastSinCos(q[i][k], &sn, &cs);
      double rr[9];  // R0 Rz(q), as Rotation()
      for (int e = 0; e < 3; ++e) {
        const double r0 = b.r0.m[3 * e], r1 = b.r0.m[3 * e + 1];
        rr[3 * e] = cs * r0 + sn * r1;
        rr[3 * e + 1] = cs * r1 - sn * r0;
        rr[3 * e + 2] = b.r0.m[3 * e + 2];
      }
      for (int e = 0; e < 9; ++e) r[i][e][k] = rr[e];
      // R^T x, row-major R: (R^T x)_j = sum_i R(i, j) x_i.
      auto tmul = [&](double x0, double x1, double x2, double* o) {
        o[0] = rr[0] * x0 + rr[3] * x1 + rr[6] * x2;
        o[1] = rr[1] * x0 + rr[4] * x1 + rr[7] * x2;
        o[2] = rr[2] * x0 + rr[5] * x1 + rr[8] * x2;
      };
      const double p[3] = {b.p0.x, b.p0.y, b.p0.z};
      double awo[3] = {aw[0][k], aw[1][k], aw[2][k]};
      double t1[3] = {av[0][k] + awo[1] * p[2] - awo[2] * p[1], av[1][k] + awo[2] * p[0] - awo[0] * p[2],
                      av[2][k] + awo[0] * p[1] - awo[1] * p[0]};
      double avn[3], awn[3];
      tmul(t1[0], t1[1], t1[2], avn);
      tmul(awo[0], awo[1], awo[2], awn);
      awn[2] += ddq[i][k];
      double wn[3] = {0, 0, 0}, vn[3] = {0, 0, 0};
      if constexpr (kVel) {
        const double wo[3] = {w[0][k], w[1][k], w[2][k]};
        const double t2[3] = {v[0][k] + wo[1] * p[2] - wo[2] * p[1], v[1][k] + wo[2] * p[0] - wo[0] * p[2],
                              v[2][k] + wo[0] * p[1] - wo[1] * p[0]};
        tmul(t2[0], t2[1], t2[2], vn);
        tmul(wo[0], wo[1], wo[2], wn);
        const double sd = dq[i][k];
        wn[2] += sd;
        awn[0] += wn[1] * sd;  // += w x (0, 0, dq)
        awn[1] -= wn[0] * sd;
        avn[0] += vn[1] * sd;
        avn[1] -= vn[0] * sd;
      }
      double nn[3], ff[3];
      ApplyInertia(b, awn, avn, nn, ff);  // I a
      if constexpr (kVel) {
        double ln[3], lf[3];
        ApplyInertia(b, wn, vn, ln, lf);  // I v
        nn[0] += wn[1] * ln[2] - wn[2] * ln[1] + vn[1] * lf[2] - vn[2] * lf[1];
        nn[1] += wn[2] * ln[0] - wn[0] * ln[2] + vn[2] * lf[0] - vn[0] * lf[2];
        nn[2] += wn[0] * ln[1] - wn[1] * ln[0] + vn[0] * lf[1] - vn[1] * lf[0];
        CrossAdd(wn, lf, ff);
        for (int j = 0; j < 3; ++j) w[j][k] = wn[j], v[j][k] = vn[j];
      }
      for (int j = 0; j < 3; ++j) aw[j][k] = awn[j], av[j][k] = avn[j], n[i][j][k] = nn[j], f[i][j][k] = ff[j];
    }
  }
  for (int i = N - 1; i >= 0; --i) {
    const Body& b = bd[i];
    const double p[3] = {b.p0.x, b.p0.y, b.p0.z};
    for (int k = 0; k < kGridLanes; ++k) {
      tau[i][k] = n[i][2][k];
      if (i > 0) {
        double fp[3], rn[3];
        for (int j = 0; j < 3; ++j) {
          fp[j] = r[i][3 * j][k] * f[i][0][k] + r[i][3 * j + 1][k] * f[i][1][k] + r[i][3 * j + 2][k] * f[i][2][k];
          rn[j] = r[i][3 * j][k] * n[i][0][k] + r[i][3 * j + 1][k] * n[i][1][k] + r[i][3 * j + 2][k] * n[i][2][k];
        }
        n[i - 1][0][k] += rn[0] + p[1] * fp[2] - p[2] * fp[1];
        n[i - 1][1][k] += rn[1] + p[2] * fp[0] - p[0] * fp[2];
        n[i - 1][2][k] += rn[2] + p[0] * fp[1] - p[1] * fp[0];
        for (int j = 0; j < 3; ++j) f[i - 1][j][k] += fp[j];
      }
    }
  }
  if (c.has_armature)
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < kGridLanes; ++k) tau[i][k] += bd[i].armature * ddq[i][k];
}

template <int N, bool kVel>
inline void RneaBatch(const RigidChain& c, const double* const q[], const double* const dq[],
                      const double* const ddq[], bool gravity, double* const tau[], int npts) {
  for (int off = 0; off < npts; off += kGridLanes) {
    const int cnt = std::min(kGridLanes, npts - off);
    double ql[N][kGridLanes] = {}, dql[N][kGridLanes] = {}, ddql[N][kGridLanes] = {}, tl[N][kGridLanes];
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < cnt; ++k) {
        ql[i][k] = q[i][off + k];
        if constexpr (kVel) dql[i][k] = dq[i][off + k];
        if (ddq) ddql[i][k] = ddq[i][off + k];
      }
    RneaLanes<N, kVel>(c, ql, dql, ddql, gravity, tl);
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < cnt; ++k) tau[i][off + k] = tl[i][k];
  }
}

// Clang accepts target_clones on plain functions only, not on templates, so
// each joint count gets one cloned, flattened entry point (the template is
// inlined into every clone).
#define ARMTUNE_RNEA_BATCH_ENTRY(N)                                                                          \
  ARMTUNE_RIGID_CLONES ARMTUNE_RIGID_FLATTEN void RneaBatch##N(                                              \
      const RigidChain& c, const double* const q[], const double* const dq[], const double* const ddq[],   \
      bool gravity, double* const tau[], int npts) {                                                       \
    if (dq)                                                                                                \
      RneaBatch<N, true>(c, q, dq, ddq, gravity, tau, npts);                                               \
    else                                                                                                   \
      RneaBatch<N, false>(c, q, dq, ddq, gravity, tau, npts);                                              \
  }
ARMTUNE_RNEA_BATCH_ENTRY(1)
ARMTUNE_RNEA_BATCH_ENTRY(2)
ARMTUNE_RNEA_BATCH_ENTRY(3)
ARMTUNE_RNEA_BATCH_ENTRY(4)
ARMTUNE_RNEA_BATCH_ENTRY(5)
ARMTUNE_RNEA_BATCH_ENTRY(6)
ARMTUNE_RNEA_BATCH_ENTRY(7)
#undef ARMTUNE_RNEA_BATCH_ENTRY
}  // namespace

void InverseDynamicsBatch(const RigidChain& c, const double* const q[], const double* const dq[],
                          const double* const ddq[], bool gravity, double* const tau[], int npts) {
  switch (c.n) {
    case 1: return RneaBatch1(c, q, dq, ddq, gravity, tau, npts);
    case 2: return RneaBatch2(c, q, dq, ddq, gravity, tau, npts);
    case 3: return RneaBatch3(c, q, dq, ddq, gravity, tau, npts);
    case 4: return RneaBatch4(c, q, dq, ddq, gravity, tau, npts);
    case 5: return RneaBatch5(c, q, dq, ddq, gravity, tau, npts);
    case 6: return RneaBatch6(c, q, dq, ddq, gravity, tau, npts);
    case 7: return RneaBatch7(c, q, dq, ddq, gravity, tau, npts);
  }
  throw std::logic_error("rigid: unsupported joint count");
}

#define ARMTUNE_RIGID_INSTANTIATE(N)                                                                              \
  template void InverseDynamics<N>(const RigidChain&, const double*, const double*, const double*, bool, double*); \
  template void ForwardDynamics<N>(const RigidChain&, const double*, const double*, const double*, double*);       \
  template void MassMatrix<N>(const RigidChain&, const double*, double*);                                         \
  template void MassMatrixAndBias<N>(const RigidChain&, const double*, const double*, double*, double*);          \
  template void ForwardDynamicsCrba<N>(const RigidChain&, const double*, const double*, const double*, double*); \
  template void ForwardDynamicsAba<N>(const RigidChain&, const double*, const double*, const double*, double*);  \
  template void CholeskyFactor<N>(const double*, double*, double*);                                               \
  template void CholeskySolve<N>(const double*, const double*, const double*, double*);
ARMTUNE_RIGID_INSTANTIATE(1)
ARMTUNE_RIGID_INSTANTIATE(2)
ARMTUNE_RIGID_INSTANTIATE(3)
ARMTUNE_RIGID_INSTANTIATE(4)
ARMTUNE_RIGID_INSTANTIATE(5)
ARMTUNE_RIGID_INSTANTIATE(6)
ARMTUNE_RIGID_INSTANTIATE(7)
#undef ARMTUNE_RIGID_INSTANTIATE

namespace {
template <class F>
void Dispatch(int n, F&& f) {
  switch (n) {
    case 1: return f(std::integral_constant<int, 1>{});
    case 2: return f(std::integral_constant<int, 2>{});
    case 3: return f(std::integral_constant<int, 3>{});
    case 4: return f(std::integral_constant<int, 4>{});
    case 5: return f(std::integral_constant<int, 5>{});
    case 6: return f(std::integral_constant<int, 6>{});
    case 7: return f(std::integral_constant<int, 7>{});
  }
  throw std::logic_error("rigid: unsupported joint count");
}
}  // namespace

void InverseDynamics(const RigidChain& c, const JVec& q, const JVec* dq, const JVec* ddq, bool gravity, JVec* tau) {
  tau->resize(c.n);
  Dispatch(c.n, [&](auto n) {
    InverseDynamics<n()>(c, q.data(), dq ? dq->data() : nullptr, ddq ? ddq->data() : nullptr, gravity, tau->data());
  });
}

void ForwardDynamics(const RigidChain& c, const JVec& q, const JVec& dq, const JVec& tau, JVec* ddq) {
  ddq->resize(c.n);
  Dispatch(c.n, [&](auto n) { ForwardDynamics<n()>(c, q.data(), dq.data(), tau.data(), ddq->data()); });
}

ChainLanes ChainLanes::Of(const RigidChain* const* chains, const JointDrives* const* drives, int count) {
  if (count < 1 || count > kLanes) throw std::logic_error("ChainLanes::Of: 1 to kLanes chains");
  ChainLanes out;
  out.n = chains[0]->n;
  for (int k = 0; k < kLanes; ++k) {
    const RigidChain& c = *chains[k < count ? k : 0];
    if (c.n != out.n || c.g != chains[0]->g) throw std::logic_error("ChainLanes::Of: chains differ in n or g");
    out.g[k] = c.g;
    out.has_armature = out.has_armature || c.has_armature;
    const JointDrives& d = *drives[k < count ? k : 0];
    out.friction[k] = d.has_friction() ? -1 : 0;
    out.any_friction = out.any_friction || d.has_friction();
    out.v_f[k] = d.friction_velocity;
    for (int i = 0; i < c.n; ++i) out.damping[i][k] = d.damping_at(i), out.coulomb[i][k] = d.friction_at(i);
    for (int i = 0; i < c.n; ++i) {
      const PackedBody& b = c.packed[static_cast<size_t>(i)];
      PackedBodyT<Lane4>& l = out.packed[static_cast<size_t>(i)];
      for (int e = 0; e < 9; ++e) l.r0.m[e][k] = b.r0.m[e], l.i_o.m[e][k] = b.i_o.m[e];
      l.p0.x[k] = b.p0.x, l.p0.y[k] = b.p0.y, l.p0.z[k] = b.p0.z;
      l.h.x[k] = b.h.x, l.h.y[k] = b.h.y, l.h.z[k] = b.h.z;
      l.m[k] = b.m;
      l.armature[k] = b.armature;
    }
  }
  return out;
}

void ForwardDynamicsLanes(const ChainLanes& c, const double (*q)[kLanes], const double (*dq)[kLanes],
                          const double (*tau)[kLanes], double (*ddq)[kLanes]) {
  switch (c.n) {
    case 1: return CrbaLanes1(c, q, dq, tau, ddq);
    case 2: return CrbaLanes2(c, q, dq, tau, ddq);
    case 3: return CrbaLanes3(c, q, dq, tau, ddq);
    case 4: return CrbaLanes4(c, q, dq, tau, ddq);
    case 5: return CrbaLanes5(c, q, dq, tau, ddq);
    case 6: return CrbaLanes6(c, q, dq, tau, ddq);
    case 7: return CrbaLanes7(c, q, dq, tau, ddq);
  }
  throw std::logic_error("ForwardDynamicsLanes: unsupported joint count");
}

void ForwardDynamicsAba(const RigidChain& c, const JVec& q, const JVec& dq, const JVec& tau, JVec* ddq) {
  ddq->resize(c.n);
  Dispatch(c.n, [&](auto n) { ForwardDynamicsAba<n()>(c, q.data(), dq.data(), tau.data(), ddq->data()); });
}

void ForwardDynamicsCrba(const RigidChain& c, const JVec& q, const JVec& dq, const JVec& tau, JVec* ddq) {
  ForwardDynamics(c, q, dq, tau, ddq);
}

void SolveSpd(const JMat& b, const JVec& rhs, JVec* x) {
  x->resize(b.rows());
  Dispatch(static_cast<int>(b.rows()), [&](auto nc) {
    constexpr int N = decltype(nc)::value;
    if constexpr (N == 1) {
      (*x)[0] = rhs[0] / b(0, 0);  // (and Eigen's 1 x 1 LLT trips GCC 12's -Warray-bounds)
      return;
    }
    const Eigen::Matrix<double, N, N> m = b;
    const Eigen::Matrix<double, N, 1> r = rhs;
    *x = Eigen::LLT<Eigen::Matrix<double, N, N>>(m).solve(r);
  });
}

void CholeskyFactor(int n, const double* b, double* l, double* inv_diag) {
  Dispatch(n, [&](auto nc) { CholeskyFactor<decltype(nc)::value>(b, l, inv_diag); });
}
void CholeskySolve(int n, const double* l, const double* inv_diag, const double* rhs, double* x) {
  Dispatch(n, [&](auto nc) { CholeskySolve<decltype(nc)::value>(l, inv_diag, rhs, x); });
}

void MassMatrixAndBias(const RigidChain& c, const double* q, const double* dq, double* b, double* bias) {
  Dispatch(c.n, [&](auto n) { MassMatrixAndBias<n()>(c, q, dq, b, bias); });
}

void MassMatrix(const RigidChain& c, const JVec& q, JMat* b) {
  b->resize(c.n, c.n);
  Dispatch(c.n, [&](auto n) { MassMatrix<n()>(c, q.data(), b->data()); });
}

}  // namespace armtune::rigid

namespace armtune {
namespace {
// A rotation A with A e_z = a (a unit): exact signed permutations for the
// coordinate axes, so re-expressing such a body costs no rounding; else the
// shortest rotation from e_z to a.
Eigen::Matrix3d AxisFrame(const Eigen::Vector3d& a) {
  for (int k = 0; k < 3; ++k)
    for (double sign : {1.0, -1.0}) {
      if (a != sign * Eigen::Vector3d::Unit(k)) continue;
      // Columns A e_x, A e_y, A e_z: a right-handed triple ending in a.
      Eigen::Matrix3d m;
      const Eigen::Vector3d z = sign * Eigen::Vector3d::Unit(k);
      const Eigen::Vector3d x = Eigen::Vector3d::Unit((k + 1) % 3);
      m << x, z.cross(x), z;
      return m;
    }
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), a).toRotationMatrix();
}
}  // namespace

void RigidChain::Prepare() {
  has_armature = false;
  // Body i is re-expressed in a frame i' whose z axis is its joint's axis:
  // x_i = A_i x_i', A_i e_z = axis_i. Then R'_i(q) = A_{i-1}^T R0_i A_i Rz(q),
  // p'_i = A_{i-1}^T p0_i, h' = A_i^T h, I' = A_i^T I_o A_i (the base frame,
  // and with it gravity, unchanged). Joint torques and rates are the same
  // numbers, so nothing outside the recursions sees the change.
  Eigen::Matrix3d prev = Eigen::Matrix3d::Identity();
  for (int i = 0; i < n; ++i) {
    RigidBody& b = body[static_cast<size_t>(i)];
    b.axis.normalize();
    const Eigen::Matrix3d a = AxisFrame(b.axis);
    const Eigen::Matrix3d r0 = prev.transpose() * b.r0 * a, io = a.transpose() * b.i_o * a;
    const Eigen::Vector3d p0 = prev.transpose() * b.p0, h = a.transpose() * b.h;
    rigid::PackedBody& p = packed[static_cast<size_t>(i)];
    p = {rigid::Load(r0), rigid::Load(io), rigid::Load(p0), rigid::Load(h), b.m, b.armature};
    has_armature = has_armature || b.armature != 0;
    prev = a;
  }
}
}  // namespace armtune
