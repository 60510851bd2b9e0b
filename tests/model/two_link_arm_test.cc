// Physics tests that cannot pass by accident: the closed-form B, C, G are
// checked against an independent Euler-Lagrange evaluation of the Lagrangian
// built from the kinematics of SPEC section 1 (eqs. 3-6) by finite
// differences, and against energy conservation of the unforced arm.
#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "model/two_link_arm.h"
#include "sim/dopri5.h"

namespace armtune {
namespace {

using LD = long double;

ArmParams Set1() { return ArmParams{}; }
ArmParams Set2() {
  ArmParams p;
  p.m = {5, 5};
  p.l = {0.34, 0.34};
  return p;
}
ArmParams Asymmetric() {
  ArmParams p;
  p.m = {1.7, 0.6};
  p.l = {0.8, 1.3};
  p.g = 9.81;
  return p;
}

// L = KE - PE from Cartesian point-mass velocities (chain rule of eqs. 3-6),
// in long double. Shares no formula with TwoLinkArm.
LD Lagrangian(const ArmParams& p, const LD q[2], const LD dq[2]) {
  const LD l1 = p.l[0], l2 = p.l[1], m1 = p.m[0], m2 = p.m[1];
  const LD x1d = l1 * std::cos(q[0]) * dq[0], y1d = -l1 * std::sin(q[0]) * dq[0];
  const LD x2d = x1d + l2 * std::cos(q[0] + q[1]) * (dq[0] + dq[1]);
  const LD y2d = y1d - l2 * std::sin(q[0] + q[1]) * (dq[0] + dq[1]);
  const LD ke = 0.5L * m1 * (x1d * x1d + y1d * y1d) + 0.5L * m2 * (x2d * x2d + y2d * y2d);
  const LD y1 = l1 * std::cos(q[0]), y2 = y1 + l2 * std::cos(q[0] + q[1]);
  const LD pe = p.g * (m1 * y1 + m2 * y2);
  return ke - pe;
}

// d/dt dL/d(dq_i) - dL/dq_i along q(t) = q + dq t + ddq t^2/2, by finite
// differences: central in dq (exact: L is quadratic in dq), 4th-order central
// in t and q.
Vec2 EulerLagrangeTorque(const ArmParams& p, const Vec2& q, const Vec2& dq, const Vec2& ddq) {
  const LD d = 1e-3L, eta = 1e-3L, hq = 1e-3L;
  auto dL_ddq = [&](const LD qq[2], const LD vv[2], int i) {
    LD vp[2] = {vv[0], vv[1]}, vm[2] = {vv[0], vv[1]};
    vp[i] += d;
    vm[i] -= d;
    return (Lagrangian(p, qq, vp) - Lagrangian(p, qq, vm)) / (2 * d);
  };
  auto momentum_at = [&](LD t, int i) {
    LD qq[2], vv[2];
    for (int j = 0; j < 2; ++j) {
      qq[j] = q[j] + dq[j] * t + 0.5L * ddq[j] * t * t;
      vv[j] = dq[j] + ddq[j] * t;
    }
    return dL_ddq(qq, vv, i);
  };
  Vec2 tau;
  for (int i = 0; i < 2; ++i) {
    const LD dpdt = (-momentum_at(2 * eta, i) + 8 * momentum_at(eta, i) - 8 * momentum_at(-eta, i) +
                     momentum_at(-2 * eta, i)) / (12 * eta);
    auto L_at = [&](LD shift) {
      LD qq[2] = {q[0], q[1]}, vv[2] = {dq[0], dq[1]};
      qq[i] += shift;
      return Lagrangian(p, qq, vv);
    };
    const LD dLdq = (-L_at(2 * hq) + 8 * L_at(hq) - 8 * L_at(-hq) + L_at(-2 * hq)) / (12 * hq);
    tau[i] = static_cast<double>(dpdt - dLdq);
  }
  return tau;
}

TEST(TwoLinkArm, MassMatrixIsSymmetricPositiveDefiniteOverAGrid) {
  for (const ArmParams& p : {Set1(), Set2(), Asymmetric()}) {
    const TwoLinkArm arm(p);
    for (int a = 0; a <= 24; ++a) {
      for (int b = 0; b <= 24; ++b) {
        const Vec2 q(-2 * std::numbers::pi + a * std::numbers::pi / 6, -2 * std::numbers::pi + b * std::numbers::pi / 6);
        const Mat2 B = arm.MassMatrix(q);
        EXPECT_EQ(B(0, 1), B(1, 0));
        // Both leading minors positive <=> SPD for a symmetric 2x2 matrix.
        EXPECT_GT(B(0, 0), 0);
        EXPECT_GT(B.determinant(), 1e-6 * B(0, 0) * B(1, 1)) << q.transpose();
      }
    }
  }
}

TEST(TwoLinkArm, EquationsOfMotionMatchFiniteDifferenceEulerLagrange) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ang(-4, 4), vel(-3, 3), acc(-5, 5);
  for (const ArmParams& p : {Set1(), Set2(), Asymmetric()}) {
    const TwoLinkArm arm(p);
    for (int trial = 0; trial < 40; ++trial) {
      const Vec2 q(ang(rng), ang(rng)), dq(vel(rng), vel(rng)), ddq(acc(rng), acc(rng));
      const Vec2 expected = EulerLagrangeTorque(p, q, dq, ddq);
      const Vec2 got = arm.InverseDynamics(q, dq, ddq);
      // Finite-difference error is ~1e-10 here; 1e-6 is the acceptance bound.
      const double scale = std::max(1.0, expected.cwiseAbs().maxCoeff());
      EXPECT_LE((got - expected).cwiseAbs().maxCoeff() / scale, 1e-6)
          << "q=" << q.transpose() << " dq=" << dq.transpose();
    }
  }
}

TEST(TwoLinkArm, PaperPrintedCoriolisFailsTheEulerLagrangeCheck) {
  ArmParams p = Set1();
  p.model = DynamicsModel::kPaperPrinted;
  const TwoLinkArm arm(p);
  const Vec2 q(0.4, 1.1), dq(1.5, -0.7), ddq(0.3, 0.2);
  const Vec2 diff = arm.InverseDynamics(q, dq, ddq) - EulerLagrangeTorque(p, q, dq, ddq);
  EXPECT_NEAR(diff[0], 0.0, 1e-6);  // C1 is printed correctly
  // C2 printed: -m2 l1 l2 sin q2 dq1 dq2 instead of +m2 l1 l2 sin q2 dq1^2.
  const double expected_error = -std::sin(q[1]) * dq[0] * dq[1] - std::sin(q[1]) * dq[0] * dq[0];
  EXPECT_NEAR(diff[1], expected_error, 1e-6);
  EXPECT_GT(std::abs(diff[1]), 0.1);
}

TEST(TwoLinkArm, ForwardDynamicsInvertsInverseDynamics) {
  const TwoLinkArm arm(Asymmetric());
  const Vec2 q(0.3, -2.0), dq(0.5, 1.5), ddq(-1.0, 4.0);
  const Vec2 tau = arm.InverseDynamics(q, dq, ddq);
  EXPECT_LE((arm.ForwardDynamics(q, dq, tau) - ddq).norm(), 1e-12);
}

// Integrates the unforced arm and returns max |E(t) - E0| / |E0| sampled at
// every accepted step's end and midpoint (dense output).
double EnergyDrift(DynamicsModel model) {
  ArmParams p = Set1();
  p.model = model;
  const TwoLinkArm arm(p);
  auto rhs = [&](double, const double* y, double* dy) {
    const Vec2 ddq = arm.ForwardDynamics(Vec2(y[0], y[1]), Vec2(y[2], y[3]), Vec2::Zero());
    dy[0] = y[2];
    dy[1] = y[3];
    dy[2] = ddq[0];
    dy[3] = ddq[1];
  };
  std::array<double, 4> y{std::numbers::pi / 2, -std::numbers::pi / 2, 1.0, -1.0};
  const double e0 = arm.TotalEnergy(Vec2(y[0], y[1]), Vec2(y[2], y[3]));
  double drift = 0;
  auto sink = [&](const DenseStep<4>& s) {
    for (double th : {0.5, 1.0}) {
      const Vec2 q(s.Eval(0, th), s.Eval(1, th)), dq(s.Eval(2, th), s.Eval(3, th));
      drift = std::max(drift, std::abs(arm.TotalEnergy(q, dq) - e0) / std::abs(e0));
    }
    return true;
  };
  Dopri5Options opt;
  opt.rtol = 1e-12;
  opt.atol = 1e-14;
  const auto r = IntegrateDopri5<4>(rhs, y, 0.0, 10.0, opt, sink);
  EXPECT_EQ(r.outcome, Dopri5Outcome::kCompleted);
  return drift;
}

TEST(TwoLinkArm, UnforcedLagrangeArmConservesEnergyPaperPrintedDoesNot) {
  const double lagrange = EnergyDrift(DynamicsModel::kLagrange);
  const double printed = EnergyDrift(DynamicsModel::kPaperPrinted);
  EXPECT_LE(lagrange, 1e-8);
  EXPECT_GE(printed, 1e-3);  // the misprinted C2 does work on the arm
}

TEST(TwoLinkArm, ValidateRejectsNonPhysicalParameters) {
  ArmParams p;
  p.m[0] = -1;
  EXPECT_NE(p.Validate().find("m[1]"), std::string::npos);
  p = ArmParams{};
  p.l[1] = 0;
  EXPECT_NE(p.Validate().find("l[2]"), std::string::npos);
  p = ArmParams{};
  p.g = std::nan("");
  EXPECT_FALSE(p.Validate().empty());
}

}  // namespace
}  // namespace armtune
