// Arm, the one value every layer above model/ holds for "the arm"
// (model/arm.h): its plant draws against SPEC section 8's rule written out
// here, the operations that must keep what they do not change, and what a
// report names each kind by.
#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "common/error.h"
#include "model/arm.h"
#include "model/chain_arm.h"

namespace armtune {
namespace {

Arm Puma() {
  const std::string path = std::string(ARMTUNE_SOURCE_DIR) + "/problems/arms/puma560.urdf";
  return Arm(std::make_shared<const ChainArm>(ChainArm::FromFile(path, "base", "tool", 9.81)), "arms/puma560.urdf");
}

ArmParams Set2() {
  ArmParams p;
  p.m = {1.0, 1.0};
  p.l = {1.0, 1.0};
  return p;
}

// SPEC section 8 for the built-in arm: m_i x U(1 - tol_m, 1 + tol_m), l_i x
// U(1 - tol_l, 1 + tol_l), then a payload U(0, payload_max) on link 2.
TEST(Arm, ABuiltInDrawFollowsTheSpecsRuleAndIsAPureFunctionOfItsIndex) {
  const Arm nominal(Set2());
  UncertaintySpec u;
  u.mass_tolerance = 0.2;
  u.length_tolerance = 0.1;
  u.payload_max_kg = 0.5;
  const int n = 4000;
  double sum_m1 = 0, sum_l2 = 0, sum_extra = 0;
  for (long k = 0; k < n; ++k) {
    const ArmParams p = nominal.Perturbed(u, 7, PlantStream::kValidation, k).two_link()->params();
    ASSERT_GE(p.m[0], 0.8);
    ASSERT_LE(p.m[0], 1.2);
    ASSERT_GE(p.l[0], 0.9);
    ASSERT_LE(p.l[0], 1.1);
    ASSERT_GE(p.l[1], 0.9);
    ASSERT_LE(p.l[1], 1.1);
    ASSERT_GE(p.m[1], 0.8);        // the smallest mass factor, no payload
    ASSERT_LE(p.m[1], 1.2 + 0.5);  // the largest, with the whole payload
    sum_m1 += (p.m[0] - 1.0) / 0.2;
    sum_l2 += (p.l[1] - 1.0) / 0.1;
    sum_extra += p.m[1] - 1.0;  // mass factor (mean 1) plus payload (mean 0.25)
    // The same index gives the same plant; the training stream another one.
    EXPECT_EQ(nominal.Perturbed(u, 7, PlantStream::kValidation, k).two_link()->params().m, p.m);
    EXPECT_NE(nominal.Perturbed(u, 7, PlantStream::kTraining, k).two_link()->params().m, p.m);
  }
  // Uniform on [-1, 1]: mean 0, standard deviation 1/sqrt(3); 4 standard errors.
  const double se = 1.0 / std::sqrt(3.0 * n);
  EXPECT_NEAR(sum_m1 / n, 0.0, 4 * se);
  EXPECT_NEAR(sum_l2 / n, 0.0, 4 * se);
  EXPECT_NEAR(sum_extra / n, 0.25, 4 * std::sqrt(0.2 * 0.2 / 3 + 0.5 * 0.5 / 12) / std::sqrt(n));
}

TEST(Arm, ThePayloadBoundDefaultsToAFifthOfTheMassTheLastJointMoves) {
  UncertaintySpec u;
  ArmParams p = Set2();
  p.m = {1.0, 3.0};
  EXPECT_DOUBLE_EQ(Arm(p).PayloadMax(u), 0.6);
  const Arm puma = Puma();
  EXPECT_DOUBLE_EQ(puma.PayloadMax(u), 0.2 * puma.chain()->body_mass(5));
  u.payload_max_kg = 2.5;
  EXPECT_EQ(Arm(p).PayloadMax(u), 2.5);
  EXPECT_EQ(puma.PayloadMax(u), 2.5);
}

// A URDF arm's geometry is taken as exact: a draw scales each moving body's
// mass (and inertia) and puts the payload at the tip, never a length.
TEST(Arm, AUrdfDrawScalesEachBodysMassWithinTheToleranceAndAddsThePayloadAtTheTip) {
  const Arm nominal = Puma();
  UncertaintySpec u;
  u.mass_tolerance = 0.2;
  u.payload_max_kg = 1.0;
  EXPECT_EQ(nominal.LengthTolerance(u), 0.0);
  const ChainArm& c0 = *nominal.chain();
  const int last = c0.joints() - 1;
  for (long k = 0; k < 200; ++k) {
    const Arm drawn = nominal.Perturbed(u, 3, PlantStream::kTraining, k);
    ASSERT_NE(drawn.chain(), nullptr);
    ASSERT_EQ(drawn.joint_names(), nominal.joint_names());
    for (int b = 0; b < last; ++b) {
      if (c0.body_mass(b) == 0) {  // a massless link stays massless
        ASSERT_EQ(drawn.chain()->body_mass(b), 0.0);
        continue;
      }
      const double r = drawn.chain()->body_mass(b) / c0.body_mass(b);
      ASSERT_GE(r, 0.8 - 1e-12) << "body " << b << ", plant " << k;
      ASSERT_LE(r, 1.2 + 1e-12) << "body " << b << ", plant " << k;
    }
    ASSERT_GE(drawn.chain()->body_mass(last), 0.8 * c0.body_mass(last) - 1e-12);
    ASSERT_LE(drawn.chain()->body_mass(last), 1.2 * c0.body_mass(last) + 1.0 + 1e-12);
  }
}

TEST(Arm, WithDrivesReplacesTheDrivesAndKeepsTheRigidBody) {
  JointDrives d;
  d.armature = JVec::Constant(2, 0.01);
  d.damping = JVec::Constant(2, 0.5);
  d.friction = JVec::Constant(2, 0.2);
  const Arm plain(Set2());
  const Arm driven = plain.WithDrives(d);
  EXPECT_EQ(driven.two_link()->params().m, plain.two_link()->params().m);
  EXPECT_EQ(driven.two_link()->params().l, plain.two_link()->params().l);
  EXPECT_EQ(driven.drives().damping, d.damping);
  EXPECT_EQ(driven.drives().friction, d.friction);
  EXPECT_FALSE(plain.drives().has_friction());
  const Arm puma = Puma();
  JointDrives pd;
  pd.damping = JVec::Constant(6, 1.5);
  const Arm puma_driven = puma.WithDrives(pd);
  EXPECT_EQ(puma_driven.drives().damping, pd.damping);
  for (int b = 0; b < 6; ++b) EXPECT_EQ(puma_driven.chain()->body_mass(b), puma.chain()->body_mass(b));
}

TEST(Arm, ReportsNameTheBuiltInArmByItsModelAndAUrdfArmByItsFile) {
  const Arm builtin(Set2());
  EXPECT_EQ(builtin.dynamics_name(), "lagrange");
  EXPECT_EQ(builtin.reference_label(), "paper");
  EXPECT_EQ(builtin.urdf_file(), nullptr);
  EXPECT_TRUE(builtin.IdentityKeys(Arm::ReportKeys::kFile).empty());
  EXPECT_EQ(builtin.joint_names(), (std::vector<std::string>{"joint1", "joint2"}));
  const Arm puma = Puma();
  EXPECT_EQ(puma.dynamics_name(), "urdf");
  EXPECT_EQ(puma.reference_label(), "reference");
  ASSERT_NE(puma.urdf_file(), nullptr);
  EXPECT_EQ(*puma.urdf_file(), "arms/puma560.urdf");
  EXPECT_EQ(puma.IdentityKeys(Arm::ReportKeys::kFile)["urdf"], "arms/puma560.urdf");
  EXPECT_EQ(puma.joints(), 6);
}

TEST(Arm, OnlyTheBuiltInArmTakesAnotherCoriolisModel) {
  const Arm printed = Arm(Set2()).WithDynamicsModel(DynamicsModel::kPaperPrinted, "--model");
  EXPECT_EQ(printed.dynamics_name(), "paper-printed");
  try {
    Puma().WithDynamicsModel(DynamicsModel::kPaperPrinted, "compare scenario paper-printed");
    FAIL() << "a URDF arm took the paper's misprinted Coriolis term";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("compare scenario paper-printed"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace armtune
