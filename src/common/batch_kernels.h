// The loops of the metric pass, over contiguous per-joint arrays of n points.
//
// On x86-64 Linux each is compiled three times (GCC target_clones: AVX-512,
// AVX2+FMA, and the x86-64 baseline) and the best one for the running CPU is
// chosen when the program loads, so one portable binary runs the 8-wide
// version where it can; elsewhere, and with ARMTUNE_NATIVE, once.
// Measured on the 2-core EPYC build machine for the switching term: 12.6 ns
// a point (baseline SSE2), 4.7 ns (AVX2), 2.3 ns (AVX-512).
// Every variant computes the same bits: the tree is built with
// -ffp-contract=off, so no clone fuses a multiply and an add, and nothing is
// reassociated (docs/design.md, "Reproducible bits"). -DARMTUNE_CLONES=OFF
// compiles each kernel once.
#pragma once

namespace armtune::kernels {

// out[k] = a0 + t (a1 + t (a2 + t (a3 + t a4))),  t = theta[k]
void Quartic(const double* theta, int n, double a0, double a1, double a2, double a3, double a4,
             double* out);

// PID surface s = kp e - kd dq + ki x.
void PidSurface(const double* e, const double* dq, const double* x, int n, double kp, double kd,
                double ki, double* s);

// PID-SMC command f = s + k_sal |s|^sigma sign(s), s the PID surface.
void PidSmcCommand(const double* e, const double* dq, const double* x, int n, double kp, double kd,
                   double ki, double k_sal, double sigma, double* f);

// tau = B^(q2) f for the 2x2 mass matrix B^ = b0 + cos(q2) b1 (b1(1,1) = 0);
// b = {b0_00, b0_01, b0_11, b1_00, b1_01}.
void ComputedTorque(const double* q2, const double* f0, const double* f1, int n, const double* b,
                    double* tau0, double* tau1);

// Sums and extremes of one joint's grid block (see MetricAccumulator).
struct JointBlock {
  double sum_e2 = 0, sum_ae = 0, sum_tae = 0;  // sum e^2, sum |e|, sum t |e|
  double max_over = 0;                         // max (q - qf) dir, seeded by the caller
  double peak = 0;                             // max |tau|, seeded by the caller
  double tv = 0;                               // sum |tau[k] - tau[k-1]|, k >= 1
  double max_ae = 0;                           // max |e|, seeded by the caller
  long last_outside = -1;                      // last k with |d| > band, or -1
};
// d: the distance qf - q the settling band applies to; nullptr when it is e
// itself (a step reference).
void JointBlockSums(const double* e, const double* q, const double* tau, const double* d, int n, double t0,
                    double h, double band, double dir, double qf, JointBlock* out);

// sum tau0^2 + tau1^2
double SumSquares2(const double* a, const double* b, int n);

}  // namespace armtune::kernels
