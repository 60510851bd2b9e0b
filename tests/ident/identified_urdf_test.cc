// UrdfWithDynamics (model/chain_arm.h): a URDF rewritten with a body's
// parameters reads back as an arm with exactly those parameters; links fixed
// to a body lose their own inertial, so nothing is counted twice.
#include <gtest/gtest.h>

#include "ident/regressor.h"
#include "model/chain_arm.h"
#include "problem/problem_file.h"
#include "support/run_cli.h"

namespace armtune::ident {
namespace {

using armtune::testing::Slurp;

std::vector<std::array<double, 10>> Bodies(const Eigen::VectorXd& pi, int n) {
  std::vector<std::array<double, 10>> out(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < 10; ++i) out[static_cast<size_t>(k)][static_cast<size_t>(i)] = pi[10 * k + i];
  return out;
}

class IdentifiedUrdf : public ::testing::TestWithParam<const char*> {};

TEST_P(IdentifiedUrdf, ReadsBackWithTheParametersItWasWrittenWith) {
  const std::string path = std::string(ARMTUNE_SOURCE_DIR) + "/problems/arms/" + GetParam();
  const std::string xml = Slurp(path);
  const ChainArm arm = ChainArm::FromText(xml, path, "base", "tool", 9.81);
  const int n = arm.joints();
  // Other parameters than the file's: each body heavier and shifted.
  std::vector<double> scale;
  for (int k = 0; k < n; ++k) scale.push_back(1.2 + 0.1 * k);
  const ChainArm other = arm.Perturbed(scale, 0.3);
  JointDrives d;
  d.damping = JVec::LinSpaced(n, 0.5, 1.5);
  d.friction = JVec::LinSpaced(n, 2.0, 1.0);
  const Eigen::VectorXd pi = ParametersOf(other.rigid(), d);
  const std::string out = UrdfWithDynamics(xml, path, "base", "tool", Bodies(pi, n), d.damping, d.friction);
  const ChainArm back = ChainArm::FromText(out, "identified.urdf", "base", "tool", 9.81);
  const Eigen::VectorXd got = ParametersOf(back.rigid(), back.drives());
  for (int i = 0; i < pi.size(); ++i) EXPECT_NEAR(got[i], pi[i], 1e-9 * std::max(1.0, std::abs(pi[i]))) << i;
}

INSTANTIATE_TEST_SUITE_P(Shipped, IdentifiedUrdf, ::testing::Values("puma560.urdf", "panda.urdf", "planar-3link.urdf", "paper-set2.urdf"));

}  // namespace
}  // namespace armtune::ident
