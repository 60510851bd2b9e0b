// Identification end to end on logs made by armtune's own model
// (tests/support/synthetic_log.h): the "real" arm is the problem's arm with
// its masses, inertias and drives moved by 10-30 %, so the truth is known
// and differs from the problem's (CAD) values; the estimate is checked
// against the truth, its standard errors against its scatter (3 sigma), its
// torque prediction on a second excitation against the noise.
#include <cmath>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "common/error.h"
#include "ident/identify.h"
#include "ident/regressor.h"
#include "problem/problem_file.h"
#include "support/synthetic_log.h"

namespace armtune::ident {
namespace {

using armtune::testing::LogNoise;
using armtune::testing::RandomFourier;
using armtune::testing::SyntheticLog;

std::string Problem(const std::string& name) { return std::string(ARMTUNE_SOURCE_DIR) + "/problems/" + name; }

// The problem's arm with body k's mass and inertia x (1.1 + 0.05 k) and
// the drives' armature x 1.2, damping x 0.8, friction x 1.3 (friction
// present even where the problem has none).
ChainArm RealArm(const ChainArm& cad) {
  const int n = cad.joints();
  std::vector<double> scale;
  for (int k = 0; k < n; ++k) scale.push_back(1.1 + 0.05 * k);
  JointDrives d = cad.drives();
  JointDrives real;
  real.friction_velocity = d.friction_velocity;
  real.armature = JVec(n), real.damping = JVec(n), real.friction = JVec(n);
  for (int k = 0; k < n; ++k) {
    real.armature[k] = 1.2 * d.armature_at(k);
    real.damping[k] = d.damping_at(k) > 0 ? 0.8 * d.damping_at(k) : 0.3;
    real.friction[k] = d.friction_at(k) > 0 ? 1.3 * d.friction_at(k) : 0.5;
  }
  return cad.Perturbed(scale, 0).WithDrives(real);
}

struct Case {
  const char* problem;
  double sigma_tau;  // [N m]
};

class IdentifyArm : public ::testing::TestWithParam<Case> {};

TEST_P(IdentifyArm, FindsTheRealArmWithinItsStandardErrorsAndPredictsASecondExcitationToTheNoise) {
  const ProblemSpec spec = LoadProblemFile(Problem(GetParam().problem));
  const ChainArm& cad = *spec.Plant().chain();
  const ChainArm real = RealArm(cad);
  const int n = cad.joints();
  const double sigma = GetParam().sigma_tau;
  const LogNoise noise{sigma, 2.4e-5, 5};
  const RobotLog log = SyntheticLog(real, RandomFourier(n, 5, 0.1, 1.0, 3), 10, 1000, noise);
  const RobotLog second = SyntheticLog(real, RandomFourier(n, 5, 0.1, 1.0, 4), 10, 1000, {sigma, 2.4e-5, 6});
  const IdentifySpec s;
  const Identification id = Identify(cad, log, &second, s);
  const Eigen::VectorXd truth = id.base.projection * ParametersOf(real.rigid(), real.drives());
  int within = 0;
  std::string outside;
  for (int i = 0; i < id.base.rank(); ++i) {
    const double z = (id.fit.beta[i] - truth[i]) / id.fit.std_error[i];
    within += std::abs(z) <= 3;
    if (!(std::abs(z) <= 3)) outside += fmt::format(" {} (z = {:.2f})", id.base.expressions[static_cast<size_t>(i)], z);
  }
  EXPECT_GE(within, 0.95 * id.base.rank()) << within << " of " << id.base.rank() << " base parameters within 3 sigma;"
                                           << outside;
  for (int j = 0; j < n; ++j) {
    EXPECT_LE(id.validation_rms[j], 1.2 * sigma) << "joint " << j + 1;
    EXPECT_GT(id.prior_validation_rms[j], id.validation_rms[j]) << "joint " << j + 1 << ": the CAD model predicts worse";
    EXPECT_NEAR(id.fit.noise_std[j], sigma, 0.1 * sigma) << "joint " << j + 1;
  }
  EXPECT_EQ(id.validation_source, "synthetic");
  EXPECT_EQ(id.validation_samples, second.samples() - 2 * id.trimmed);
}

INSTANTIATE_TEST_SUITE_P(Shipped, IdentifyArm,
                         ::testing::Values(Case{"puma560-drives.toml", 0.5}, Case{"planar3.toml", 0.05},
                                           Case{"panda.toml", 0.1}),
                         [](const auto& info) {
                           std::string s = info.param.problem;
                           s = s.substr(0, s.find('.'));
                           std::erase(s, '-');
                           return s;
                         });

// Without noise the estimate is the truth up to what the filter and the
// differences do to the trajectory (measured 1.1e-3 at the default cutoff).
TEST(Identify, ANoiseFreeLogGivesTheTruthToTheFiltersAccuracy) {
  const ProblemSpec spec = LoadProblemFile(Problem("puma560-drives.toml"));
  const ChainArm& cad = *spec.Plant().chain();
  const ChainArm real = RealArm(cad);
  const RobotLog log = SyntheticLog(real, RandomFourier(6, 5, 0.1, 1.0, 3), 10, 1000, {});
  const Identification id = Identify(cad, log, nullptr, IdentifySpec{});
  const Eigen::VectorXd truth = id.base.projection * ParametersOf(real.rigid(), real.drives());
  for (int i = 0; i < id.base.rank(); ++i)
    EXPECT_NEAR(id.fit.beta[i], truth[i], 3e-3 * std::max(1.0, std::abs(truth[i]))) << id.base.expressions[static_cast<size_t>(i)];
  // The held-out quarter, and the CAD model on it.
  EXPECT_EQ(id.validation_samples, (log.samples() - 2 * id.trimmed) / 4);
  EXPECT_LT(id.validation_rms.maxCoeff(), 1e-3);
  EXPECT_GT(id.prior_validation_rms.minCoeff(), 0.01);
}

TEST(Identify, TheResultDoesNotDependOnTheThreadCount) {
  const ProblemSpec spec = LoadProblemFile(Problem("panda.toml"));
  const ChainArm& cad = *spec.Plant().chain();
  const RobotLog log = SyntheticLog(RealArm(cad), RandomFourier(7, 5, 0.1, 1.0, 8), 8, 1000, {0.1, 2.4e-5, 2});
  IdentifySpec one, two;
  one.threads = 1;
  two.threads = 2;
  const Identification a = Identify(cad, log, nullptr, one), b = Identify(cad, log, nullptr, two);
  EXPECT_EQ(a.fit.beta, b.fit.beta);
  EXPECT_EQ(a.fit.covariance, b.fit.covariance);
  EXPECT_EQ(a.validation_rms, b.validation_rms);
}

// A log that never moves excites only gravity at one pose: no crash, no
// singular matrix, but a fit that names what it could not see and keeps
// the problem's values there.
TEST(Identify, AConstantLogNamesTheUnidentifiableParameters) {
  const ProblemSpec spec = LoadProblemFile(Problem("puma560-drives.toml"));
  const ChainArm& cad = *spec.Plant().chain();
  ident::FourierTrajectory still = RandomFourier(6, 5, 0.1, 0.0, 3);
  const RobotLog log = SyntheticLog(cad, still, 5, 1000, {0.1, 0, 1});
  const Identification id = Identify(cad, log, nullptr, IdentifySpec{});
  int unidentifiable = 0;
  for (int i = 0; i < id.base.rank(); ++i)
    if (!id.fit.identifiable[static_cast<size_t>(i)]) {
      ++unidentifiable;
      EXPECT_EQ(id.fit.beta[i], id.prior[i]);
      EXPECT_TRUE(std::isinf(id.fit.std_error[i]));
    }
  EXPECT_GT(unidentifiable, id.base.rank() / 2);
  EXPECT_GE(static_cast<int>(id.poorly_excited.size()), unidentifiable);
  EXPECT_TRUE(id.fit.beta.allFinite());
}

std::string ErrorOf(const ChainArm& arm, const RobotLog& log, const IdentifySpec& s = {}) {
  try {
    Identify(arm, log, nullptr, s);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Identify, BadLogsAreInputErrorsNamingTheLog) {
  const ProblemSpec spec = LoadProblemFile(Problem("planar3.toml"));
  const ChainArm& cad = *spec.Plant().chain();
  RobotLog log = SyntheticLog(cad, RandomFourier(3, 5, 0.1, 1.0, 3), 0.15, 1000, {});
  log.source = "short.csv";
  EXPECT_NE(ErrorOf(cad, log).find("short.csv: 151 samples; the filter at [identify] cutoff_hz = 10 Hz trims 100 at each end and needs at least 800"),
            std::string::npos)
      << ErrorOf(cad, log);
  log = SyntheticLog(cad, RandomFourier(3, 5, 0.1, 1.0, 3), 2, 1000, {});
  log.source = "gap.csv";
  log.t[700] += 0.0005;
  EXPECT_NE(ErrorOf(cad, log).find("gap.csv: samples 700 and 701"), std::string::npos) << ErrorOf(cad, log);
  log.t[700] -= 0.0005;
  IdentifySpec s;
  s.cutoff_hz = 600;
  EXPECT_NE(ErrorOf(cad, log, s).find("cutoff_hz = 600 is not below half the log's sample rate 1000 Hz"), std::string::npos);
  const ProblemSpec puma = LoadProblemFile(Problem("puma560.toml"));
  EXPECT_NE(ErrorOf(*puma.Plant().chain(), log).find("the log is for 3 joints, the arm has 6"), std::string::npos);
}

}  // namespace
}  // namespace armtune::ident
