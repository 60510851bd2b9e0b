// The fixed-size recursions (model/rigid_chain.h) against two oracles, on
// every arm shipped in problems/arms/ and on a perturbed copy with a tip
// payload, at 100 random states each:
//   - Orocos KDL's solvers on the same chain (ChainArm::WithKdlSolvers);
//   - the Euler-Lagrange model of tests/support/lagrange_model.h, which
//     shares nothing with either (its own URDF walk, Jacobians, complex-step
//     derivatives).
// B, C + G, G, B f and B f + C + G agree to 1e-12 relative; forward dynamics
// (CRBA + armtune's Cholesky, and the articulated-body algorithm) agrees with
// B^-1 (tau - C - G) solved from the Euler-Lagrange model's B and terms. An
// arm with tilted axes, a workspace shared by plant and controller, and the
// fixed-size Cholesky (against Eigen's LLT) are checked too.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <Eigen/Cholesky>

#include "model/chain_arm.h"
#include "model/rigid_chain.h"
#include "support/lagrange_model.h"
#include "support/scratch_dir.h"

namespace armtune {
namespace {

double RelErr(const JVec& a, const Eigen::VectorXd& b) {
  return (a - JVec(b)).lpNorm<Eigen::Infinity>() / b.lpNorm<Eigen::Infinity>();
}
double RelErr(const JMat& a, const Eigen::MatrixXd& b) {
  return (a - JMat(b)).lpNorm<Eigen::Infinity>() / b.lpNorm<Eigen::Infinity>();
}

std::vector<std::string> ShippedArms() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(std::string(ARMTUNE_SOURCE_DIR) + "/problems/arms"))
    if (e.path().extension() == ".urdf") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

struct Worst {
  double b = 0, bias = 0, g = 0, bf = 0, full = 0, fd = 0, crba = 0;
  void Check(const std::string& what, double tol) const {
    EXPECT_LT(b, tol) << what << ": B";
    EXPECT_LT(bias, tol) << what << ": C + G";
    EXPECT_LT(g, tol) << what << ": G";
    EXPECT_LT(bf, tol) << what << ": B f";
    EXPECT_LT(full, tol) << what << ": B f + C + G";
    EXPECT_LT(fd, tol) << what << ": forward dynamics";
    EXPECT_LT(crba, tol) << what << ": ABA against CRBA";
  }
  std::string Text() const {
    return fmt::format("B {:.1e}  C+G {:.1e}  G {:.1e}  Bf {:.1e}  Bf+C+G {:.1e}  FD {:.1e}  ABA/CRBA {:.1e}", b, bias, g, bf,
                       full, fd, crba);
  }
};

// Checks one URDF arm against both oracles at 100 random states; returns
// the worst errors as text.
std::string CheckAgainstOracles(const std::string& path, const std::string& name) {
  {
    const ChainArm arm = ChainArm::FromFile(path, "base", "tool", 9.81);
    const ChainArm kdl_arm = arm.WithKdlSolvers();
    const testing::LagrangeModel el(path, "base", "tool", 9.81);
    const int n = arm.joints();
    EXPECT_EQ(el.n(), n) << path;
    if (el.n() != n) return "joint counts differ";
    ChainDynamics fast(arm), kdl(kdl_arm);
    std::mt19937_64 rng(static_cast<unsigned long>(n) * 101);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    Worst vs_kdl, vs_el;
    for (int k = 0; k < 100; ++k) {
      JVec q(n), dq(n), f(n), tau(n);
      for (int i = 0; i < n; ++i) q[i] = u(rng), dq[i] = u(rng), f[i] = u(rng), tau[i] = 10 * u(rng);
      const Eigen::VectorXd qx = q, dqx = dq, fx = f;
      Eigen::MatrixXd b_el;
      Eigen::VectorXd g_el;
      el.MassAndGravity(qx, &b_el, &g_el);
      const Eigen::VectorXd bias_el = el.Coriolis(qx, dqx) + g_el;

      JMat b, b_kdl;
      JVec bias, bias_kdl, g, g_kdl, bf, bf_kdl, full, full_kdl, ddq, ddq_crba;
      fast.MassMatrix(q, &b);
      kdl.MassMatrix(q, &b_kdl);
      fast.Bias(q, dq, &bias);
      kdl.Bias(q, dq, &bias_kdl);
      fast.Gravity(q, &g);
      kdl.Gravity(q, &g_kdl);
      fast.ModelTorque(q, dq, f, ChainDynamics::Terms::kMass, &bf);
      kdl.ModelTorque(q, dq, f, ChainDynamics::Terms::kMass, &bf_kdl);
      fast.ModelTorque(q, dq, f, ChainDynamics::Terms::kMassBias, &full);
      kdl.ModelTorque(q, dq, f, ChainDynamics::Terms::kMassBias, &full_kdl);
      fast.ForwardDynamics(q, dq, tau, &ddq);
      rigid::ForwardDynamicsCrba(arm.rigid(), q, dq, tau, &ddq_crba);
      JVec ddq_aba;
      rigid::ForwardDynamicsAba(arm.rigid(), q, dq, tau, &ddq_aba);
      const Eigen::VectorXd ddq_el = b_el.llt().solve(Eigen::VectorXd(tau) - bias_el);
      JVec ddq_kdl;
      kdl.ForwardDynamics(q, dq, tau, &ddq_kdl);

      vs_kdl.b = std::max(vs_kdl.b, RelErr(b, b_kdl));
      vs_kdl.bias = std::max(vs_kdl.bias, RelErr(bias, bias_kdl));
      vs_kdl.g = std::max(vs_kdl.g, RelErr(g, g_kdl));
      vs_kdl.bf = std::max(vs_kdl.bf, RelErr(bf, bf_kdl));
      vs_kdl.full = std::max(vs_kdl.full, RelErr(full, full_kdl));
      vs_kdl.fd = std::max(vs_kdl.fd, RelErr(ddq, ddq_kdl));
      vs_kdl.crba = std::max(vs_kdl.crba, RelErr(ddq_aba, Eigen::VectorXd(ddq_crba)));
      vs_el.b = std::max(vs_el.b, RelErr(b, b_el));
      vs_el.bias = std::max(vs_el.bias, RelErr(bias, bias_el));
      vs_el.g = std::max(vs_el.g, RelErr(g, g_el));
      vs_el.bf = std::max(vs_el.bf, RelErr(bf, b_el * fx));
      vs_el.full = std::max(vs_el.full, RelErr(full, b_el * fx + bias_el));
      vs_el.fd = std::max({vs_el.fd, RelErr(ddq, ddq_el), RelErr(ddq_aba, ddq_el), RelErr(ddq_crba, ddq_el)});
    }
    vs_kdl.Check(name + " against KDL", 1e-12);
    vs_el.Check(name + " against Euler-Lagrange", 1e-12);
    return fmt::format("KDL: {} | EL: {}", vs_kdl.Text(), vs_el.Text());
  }
}

TEST(RigidChain, EveryShippedArmAgreesWithKdlAndWithTheEulerLagrangeModel) {
  const std::vector<std::string> arms = ShippedArms();
  ASSERT_GE(arms.size(), 4u);
  for (const std::string& path : arms) {
    const std::string name = std::filesystem::path(path).filename().string();
    RecordProperty(name, CheckAgainstOracles(path, name));
  }
}

// The recursions re-express every body in a frame whose z axis is its joint
// axis (exactly, by a signed permutation, for the coordinate axes the
// shipped arms use). An arm with tilted axes, rotated joint origins, -x, -z
// and oblique axes, and full inertia tensors takes the general rotation.
TEST(RigidChain, AnArmWithTiltedAxesAgreesWithKdlAndWithTheEulerLagrangeModel) {
  struct J {
    const char* xyz;
    const char* rpy;
    const char* axis;
  };
  const J joints[] = {{"0 0 0.1", "0 0 0", "0.3 -0.5 0.81"},  {"0.05 0 0.4", "0.4 -0.2 0.7", "-1 0 0"},
                      {"0 0.1 0.3", "-1.1 0.3 0", "0 0 -1"},  {"0.02 0.03 0.25", "0 1.2 0.5", "0.6 0.8 0"},
                      {"0 0 0.2", "0.3 0.3 0.3", "-0.2 0.7 -0.4"}};
  std::string xml = "<?xml version=\"1.0\"?>\n<robot name=\"tilted\">\n  <link name=\"base\"/>\n";
  std::string parent = "base";
  int k = 0;
  for (const J& j : joints) {
    const std::string link = fmt::format("link{}", ++k);
    xml += fmt::format(
        "  <joint name=\"j{0}\" type=\"revolute\"><parent link=\"{1}\"/><child link=\"{2}\"/>"
        "<origin xyz=\"{3}\" rpy=\"{4}\"/><axis xyz=\"{5}\"/>"
        "<limit lower=\"-3\" upper=\"3\" effort=\"0\" velocity=\"1\"/></joint>\n"
        "  <link name=\"{2}\"><inertial><origin xyz=\"0.01 -0.02 {6}\" rpy=\"0.1 0.2 0.3\"/><mass value=\"{7}\"/>"
        "<inertia ixx=\"0.03\" ixy=\"0.002\" ixz=\"-0.001\" iyy=\"0.025\" iyz=\"0.003\" izz=\"0.01\"/></inertial></link>\n",
        k, parent, link, j.xyz, j.rpy, j.axis, 0.05 * k, 3.0 - 0.4 * k);
    parent = link;
  }
  xml += "  <link name=\"tool\"/>\n  <joint name=\"flange\" type=\"fixed\"><parent link=\"" + parent +
         "\"/><child link=\"tool\"/><origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/></joint>\n</robot>\n";
  const armtune::testing::ScratchDir scratch("tilted_arm");
  const std::filesystem::path path = scratch / "tilted.urdf";
  {
    std::ofstream out(path);
    out << xml;
  }
  RecordProperty("tilted", CheckAgainstOracles(path.string(), "tilted"));
}

// A workspace shared by the plant and the controller's model (what the
// simulator uses when they are the same arm) forms B, its Cholesky factor
// and C + G once per state: the controller's torques and the forward
// dynamics through it agree with KDL's, as the right-hand side asks for
// them (the model torque, then the forward dynamics at the same state, then
// a new state), and the forward dynamics with B^-1 (tau - C - G) from Eigen.
TEST(RigidChain, ASharedWorkspaceAgreesWithKdlAtEveryStateItIsAskedFor) {
  for (const std::string& path : ShippedArms()) {
    const ChainArm arm = ChainArm::FromFile(path, "base", "tool", 9.81);
    ChainDynamics shared(arm), kdl(arm.WithKdlSolvers()), plain(arm);
    shared.share_mass(true);
    const int n = arm.joints();
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    double worst = 0;
    for (int k = 0; k < 100; ++k) {
      JVec q(n), dq(n), f(n), tau(n);
      for (int i = 0; i < n; ++i) q[i] = u(rng), dq[i] = u(rng), f[i] = u(rng), tau[i] = 10 * u(rng);
      for (auto terms : {ChainDynamics::Terms::kMass, ChainDynamics::Terms::kMassGravity, ChainDynamics::Terms::kMassBias}) {
        JVec t, tk, a, ak;
        shared.ModelTorque(q, dq, f, terms, &t);
        kdl.ModelTorque(q, dq, f, terms, &tk);
        shared.ForwardDynamics(q, dq, tau, &a);
        kdl.ForwardDynamics(q, dq, tau, &ak);
        worst = std::max({worst, RelErr(t, Eigen::VectorXd(tk)), RelErr(a, Eigen::VectorXd(ak))});
      }
      JMat b;
      JVec bias;
      plain.MassMatrix(q, &b);
      plain.Bias(q, dq, &bias);
      const Eigen::VectorXd want = Eigen::MatrixXd(b).llt().solve(Eigen::VectorXd(tau - bias));
      JVec a;
      shared.ForwardDynamics(q, dq, tau, &a);
      worst = std::max(worst, RelErr(a, want));
    }
    EXPECT_LT(worst, 1e-12) << path;
  }
}

// armtune's fixed-size Cholesky against Eigen's LLT on random symmetric
// positive definite matrices of every size, well and badly conditioned; a
// matrix that is not positive definite gives NaN, never a number.
TEST(RigidChain, TheFixedSizeCholeskyAgreesWithEigensLlt) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 1; n <= kMaxJoints; ++n)
    for (double spread : {1.0, 1e3, 1e6}) {
      for (int trial = 0; trial < 50; ++trial) {
        Eigen::MatrixXd m(n, n);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) m(i, j) = u(rng);
        Eigen::VectorXd d(n);
        for (int i = 0; i < n; ++i) d[i] = std::pow(spread, (i + 1.0) / n);
        const Eigen::MatrixXd a = m * m.transpose() + d.asDiagonal().toDenseMatrix();
        const Eigen::VectorXd rhs = Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
        double l[kMaxJoints * kMaxJoints], inv[kMaxJoints], x[kMaxJoints];
        rigid::CholeskyFactor(n, a.data(), l, inv);
        rigid::CholeskySolve(n, l, inv, rhs.data(), x);
        const Eigen::LLT<Eigen::MatrixXd> llt(a);
        const Eigen::MatrixXd lref = llt.matrixL();
        for (int i = 0; i < n; ++i) {
          EXPECT_NEAR(inv[i], 1.0 / lref(i, i), 1e-13 * std::abs(1.0 / lref(i, i)));
          for (int j = 0; j <= i; ++j) EXPECT_NEAR(l[i + n * j], lref(i, j), 1e-13 * lref.cwiseAbs().maxCoeff());
        }
        const Eigen::VectorXd xref = llt.solve(rhs);
        const double cond = spread;  // the solve's error grows with the conditioning
        for (int i = 0; i < n; ++i)
          EXPECT_NEAR(x[i], xref[i], 1e-14 * cond * xref.cwiseAbs().maxCoeff()) << "n " << n << " spread " << spread;
      }
      if (n >= 2) {  // indefinite: diag(1, -1, 1, ...)
        Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n, n);
        a(1, 1) = -1;
        double l[kMaxJoints * kMaxJoints], inv[kMaxJoints], x[kMaxJoints];
        const Eigen::VectorXd rhs = Eigen::VectorXd::Ones(n);
        rigid::CholeskyFactor(n, a.data(), l, inv);
        rigid::CholeskySolve(n, l, inv, rhs.data(), x);
        EXPECT_TRUE(std::isnan(x[0]) && std::isnan(x[1])) << n;
      }
    }
}

// A perturbed arm (scaled bodies, a payload at the tip) goes through the
// same rigid-body data: it must still agree with KDL's solvers on it.
TEST(RigidChain, APerturbedArmWithAPayloadAgreesWithKdl) {
  for (const std::string& path : ShippedArms()) {
    const ChainArm nominal = ChainArm::FromFile(path, "base", "tool", 9.81);
    std::vector<double> scale;
    for (int i = 0; i < nominal.joints(); ++i) scale.push_back(0.8 + 0.05 * i);
    const ChainArm arm = nominal.Perturbed(scale, 1.5);
    ChainDynamics fast(arm), kdl(arm.WithKdlSolvers());
    const int n = arm.joints();
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (int k = 0; k < 100; ++k) {
      JVec q(n), dq(n), tau(n);
      for (int i = 0; i < n; ++i) q[i] = u(rng), dq[i] = u(rng), tau[i] = 10 * u(rng);
      JMat b, bk;
      JVec c, ck, a, ak;
      fast.MassMatrix(q, &b);
      kdl.MassMatrix(q, &bk);
      fast.Bias(q, dq, &c);
      kdl.Bias(q, dq, &ck);
      fast.ForwardDynamics(q, dq, tau, &a);
      kdl.ForwardDynamics(q, dq, tau, &ak);
      EXPECT_LT(RelErr(b, Eigen::MatrixXd(bk)), 1e-12) << path;
      EXPECT_LT(RelErr(c, Eigen::VectorXd(ck)), 1e-12) << path;
      EXPECT_LT(RelErr(a, Eigen::VectorXd(ak)), 1e-12) << path;
    }
  }
}

}  // namespace
}  // namespace armtune
