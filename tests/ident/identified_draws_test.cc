// [uncertainty] identified (SPEC section 14): the plants of robust tuning
// and of compare's mismatch scenario drawn from an identification's fit.
// Checked against the distribution the report states: every drawn arm is
// physically consistent, and the draws' coordinates, recovered from the
// drawn bodies by the inverse map (ident::LogCholeskyOf), have the stated
// mean and covariance to within their sampling error.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "ident/consistent.h"
#include "ident/regressor.h"
#include "model/chain_arm.h"
#include "model/drives.h"
#include "problem/problem_file.h"
#include "support/run_cli.h"
#include "support/synthetic_log.h"

namespace armtune::ident {
namespace {

namespace fs = std::filesystem;
using armtune::testing::RandomFourier;
using armtune::testing::RunArmtune;
using armtune::testing::SyntheticLog;

// One identification of the planar three-link arm, shared by the tests: a
// "real" arm 20 % heavier than the CAD model with friction the model lacks,
// 10 s of 1 kHz log, sigma_tau = 0.05 N m.
class IdentifiedDrawsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / fmt::format("armtune-draws-{}", getpid()));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    fs::create_symlink(fs::path(ARMTUNE_SOURCE_DIR) / "problems", *dir_ / "problems");
    const ProblemSpec cad = LoadProblemFile(fs::path(ARMTUNE_SOURCE_DIR) / "problems/planar3.toml");
    const ChainArm& arm = *cad.Plant().chain();
    JointDrives d;
    d.damping = JVec::Constant(3, 0.3), d.friction = JVec::Constant(3, 0.4);
    const ChainArm real = arm.Perturbed(std::vector<double>{1.2, 1.2, 1.2}, 0).WithDrives(d);
    // The real arm as a problem: planar3.toml on its URDF.
    const Eigen::VectorXd pi = ParametersOf(real.rigid(), real.drives());
    std::vector<std::array<double, 10>> bodies(3);
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 10; ++i) bodies[static_cast<size_t>(k)][static_cast<size_t>(i)] = pi[10 * k + i];
    const fs::path urdf = fs::path(ARMTUNE_SOURCE_DIR) / "problems/arms/planar-3link.urdf";
    std::ofstream(*dir_ / "real.urdf") << UrdfWithDynamics(armtune::testing::Slurp(urdf.string()), urdf.string(), "base",
                                                          "tool", bodies, d.damping, d.friction);
    std::string toml = cad.text;
    const std::string key = "urdf = \"arms/planar-3link.urdf\"";
    toml.replace(toml.find(key), key.size(), "urdf = \"real.urdf\"");
    std::ofstream(*dir_ / "real.toml") << toml;
    std::ofstream(*dir_ / "run.csv") << FormatLogCsv(SyntheticLog(real, RandomFourier(3, 5, 0.1, 1.0, 3), 10, 1000, {0.05, 2.4e-5, 5}));
    const auto r = RunArmtune("identify --problem problems/planar3.toml --log run.csv --out id --no-figures", *dir_);
    status_ = r.status;
    err_ = r.err;
  }
  static void TearDownTestSuite() {
    if (!std::getenv("ARMTUNE_KEEP_TEST_DIR")) fs::remove_all(*dir_);
    delete dir_;
  }
  void SetUp() override { ASSERT_EQ(status_, 0) << err_; }
  static void Write(const std::string& name, const std::string& text) { std::ofstream(*dir_ / name) << text; }
  static fs::path* dir_;
  static int status_;
  static std::string err_;
};
fs::path* IdentifiedDrawsTest::dir_ = nullptr;
int IdentifiedDrawsTest::status_ = -1;
std::string IdentifiedDrawsTest::err_;

// The smallest eigenvalue of a body's pseudo-inertia [Sigma h; h^T m]
// relative to its largest: > 0 is a consistent body. Exactly so for every
// draw (the log-Cholesky map's images are), up to the rounding of forming
// pi from J and J again from pi: a drawn body thin along a direction the
// data cannot see has an eigenvalue down at that rounding.
double SmallestPseudoInertiaEigenvalue(const double* pi) {
  const Eigen::Vector4d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(PseudoInertia(pi)).eigenvalues();
  return e[0] / e[3];
}

TEST_F(IdentifiedDrawsTest, EveryDrawIsConsistentAndTheDrawsHaveTheFitsDistribution) {
  const ProblemSpec spec = LoadProblemFile(*dir_ / "id/identified.toml");
  ASSERT_TRUE(spec.uncertainty.draws);
  EXPECT_EQ(spec.uncertainty.identified, "report.json");
  std::ifstream in(*dir_ / "id/report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  const nlohmann::json& c = report["consistent"];
  const int n = spec.joints(), p = 13 * n, nb = 10 * n;
  Eigen::VectorXd theta(p);
  Eigen::MatrixXd sigma(p, p);
  for (int i = 0; i < p; ++i) {
    theta[i] = c["theta"][static_cast<size_t>(i)].get<double>();
    for (int k = 0; k < p; ++k) sigma(i, k) = c["theta_covariance"][static_cast<size_t>(i)][static_cast<size_t>(k)].get<double>();
  }
  // The problem's arm is the fit itself.
  const Eigen::VectorXd fit_pi = ParametersOf(spec.Plant().chain()->rigid(), spec.Plant().drives());
  for (int i = 0; i < p; ++i) {
    const double v = c["parameters"][static_cast<size_t>(i)]["value"].get<double>();
    EXPECT_NEAR(fit_pi[i], v, 1e-9 * std::max(1.0, std::abs(v))) << i;
  }
  const double k = spec.uncertainty.confidence_k();
  EXPECT_EQ(k, 2.0);
  constexpr int kDraws = 2000;
  Eigen::MatrixXd x(kDraws, p);
  for (int d = 0; d < kDraws; ++d) {
    const Eigen::VectorXd th = IdentifiedCoordinates(*spec.uncertainty.draws, k, 7, PlantStream::kTraining, d);
    x.row(d) = th.transpose();
    const Arm plant = spec.Plant().Perturbed(spec.uncertainty, 7, PlantStream::kTraining, d);
    const Eigen::VectorXd pi = ParametersOf(plant.chain()->rigid(), plant.drives());
    for (int b = 0; b < n; ++b) {
      ASSERT_GT(SmallestPseudoInertiaEigenvalue(pi.data() + 10 * b), -1e-12) << "draw " << d << " link " << b;
      // The drawn body is the image of the drawn coordinates (the map with
      // std::exp here, the portable exponential in the draw).
      double want[10];
      LinkFromLogCholesky(th.data() + 10 * b, want);
      for (int i = 0; i < 10; ++i)
        ASSERT_NEAR(pi[10 * b + i], want[i], 1e-12 * std::max(1.0, std::abs(want[i]))) << "draw " << d << " link " << b;
    }
    for (int j = nb; j < p; ++j) ASSERT_EQ(pi[j], std::max(0.0, th[j])) << "draw " << d << " drive term " << j;
  }
  // Mean within 4 sampling errors, variance within 15 % (its sampling error
  // is sqrt(2 / 2000) = 3.2 %), on every coordinate.
  for (int i = 0; i < p; ++i) {
    const double sd = k * std::sqrt(sigma(i, i));
    const double mean = x.col(i).mean();
    const double var = (x.col(i).array() - mean).square().sum() / (kDraws - 1);
    EXPECT_NEAR(mean, theta[i], 4 * sd / std::sqrt(kDraws)) << "coordinate " << i;
    EXPECT_NEAR(var / (sd * sd), 1.0, 0.15) << "coordinate " << i;
  }
  // One correlation the fit makes strong: the largest off-diagonal one.
  int bi = 0, bk = 1;
  double best = 0;
  for (int i = 0; i < p; ++i)
    for (int l = 0; l < i; ++l) {
      const double rho = sigma(i, l) / std::sqrt(sigma(i, i) * sigma(l, l));
      if (std::abs(rho) > std::abs(best)) best = rho, bi = i, bk = l;
    }
  const Eigen::ArrayXd a = x.col(bi).array() - x.col(bi).mean(), b = x.col(bk).array() - x.col(bk).mean();
  const double rho = (a * b).sum() / std::sqrt(a.square().sum() * b.square().sum());
  EXPECT_NEAR(rho, best, 0.05) << "coordinates " << bi << ", " << bk;
  EXPECT_GT(std::abs(best), 0.3);
}

TEST_F(IdentifiedDrawsTest, ADrawIsAPureFunctionOfItsIndex) {
  const ProblemSpec spec = LoadProblemFile(*dir_ / "id/identified.toml");
  auto pi = [&](long k, PlantStream s) {
    const Arm plant = spec.Plant().Perturbed(spec.uncertainty, 3, s, k);
    return ParametersOf(plant.chain()->rigid(), plant.drives());
  };
  const Eigen::VectorXd a = pi(5, PlantStream::kValidation);
  pi(6, PlantStream::kValidation);
  EXPECT_EQ(a, pi(5, PlantStream::kValidation));
  EXPECT_NE(a, pi(6, PlantStream::kValidation));
  EXPECT_NE(a, pi(5, PlantStream::kTraining));
}

TEST_F(IdentifiedDrawsTest, CompareAndRobustTuningRunOnTheIdentifiedArm) {
  auto r = RunArmtune("compare --problem id/identified.toml --scenarios mismatch --out cmp --no-figures --json", *dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("drawn from the identification"), std::string::npos) << r.out.substr(0, 2000);
  // A small robust set (4 training and 16 validation draws), beside identified.toml so that its paths hold.
  std::string text = armtune::testing::Slurp((*dir_ / "id/identified.toml").string());
  text = std::regex_replace(text, std::regex("\ndraws = \\d+"), "\ndraws = 4");
  text = std::regex_replace(text, std::regex("\nvalidate_draws = \\d+"), "\nvalidate_draws = 16");
  ASSERT_NE(text.find("\nvalidate_draws = 16"), std::string::npos);
  Write("id/robust.toml", text);
  r = RunArmtune("tune --problem id/robust.toml --controller pid --robust --max-evals 12 --out tune --no-figures", *dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(*dir_ / "tune/report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["problem"].contains("identified_draws"));
  // verify recomputes the run from the report alone.
  fs::rename(*dir_ / "id", *dir_ / "id-moved");
  r = RunArmtune("verify tune/report.json", *dir_);
  fs::rename(*dir_ / "id-moved", *dir_ / "id");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
}

// The loop closed (SPEC section 14): gains tuned on the identified arm,
// run on the real arm, against gains tuned on the real arm itself, and
// gains tuned on the CAD model (lighter, no friction) beside them.
//
// Disabled: what it measures is the tuner's search as much as the model.
// Measured (docs/identification.md): the same gains give an ISE within
// 4-12 % on the identified and on the real arm, but the default tuner
// (COBYLA, 8 restarts, 3000 evaluations, the peak torque limit binding)
// lands in local optima whose ISE differs by -20 % to +680 % between two
// arms that close; the 5 % criterion then passes or fails with the start
// points, not with the identification. Run it with
// --gtest_also_run_disabled_tests.
TEST_F(IdentifiedDrawsTest, DISABLED_GainsTunedOnTheIdentifiedArmDoOnTheRealArmWhatGainsTunedOnItDo) {
  auto ise_on_real = [&](const std::string& problem, const std::string& out) {
    auto r = RunArmtune(fmt::format("tune --problem {} --controller pid --out {} --no-figures", problem, out), *dir_);
    EXPECT_EQ(r.status, 0) << r.err;
    r = RunArmtune(fmt::format("simulate --problem real.toml --controller pid --gains {}/report.json --json --no-figures "
                               "--out sim-{}",
                               out, out),
                   *dir_);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out)["metrics"]["ise"].get<double>();
  };
  const double truth = ise_on_real("real.toml", "truth");
  const double identified = ise_on_real("id/identified.toml", "identified");
  const double cad = ise_on_real("problems/planar3.toml", "cad");
  std::cout << fmt::format("ISE on the real arm: tuned on it {:.6g}, on the identified arm {:.6g} ({:+.2f} %), on the CAD "
                           "model {:.6g} ({:+.2f} %)\n",
                           truth, identified, 100 * (identified / truth - 1), cad, 100 * (cad / truth - 1));
  EXPECT_LE(std::abs(identified / truth - 1), 0.05);
}

TEST_F(IdentifiedDrawsTest, AReportThatCannotBeDrawnFromIsAnInputErrorNamingTheKey) {
  const std::string arm = "name = \"bad\"\n[robot]\nurdf = \"problems/arms/planar-3link.urdf\"\nbase = \"base\"\ntip = \"tool\"\n"
                          "[task]\nq0 = [0, 0, 0]\nqf = [0.5, 0.5, 0.5]\nduration = 2.0\n"
                          "[gains.pid]\nkp = [50, 50, 50]\nkd = [12, 12, 12]\nki = [40, 40, 40]\n";
  struct Bad {
    std::string uncertainty, message;
  };
  Write("tune-like.json", R"({"kind": "tune"})");
  const std::string puma = "name = \"puma\"\n[robot]\nurdf = \"problems/arms/puma560.urdf\"\nbase = \"base\"\ntip = \"tool\"\n"
                           "[task]\nq0 = [0, 0, 0, 0, 0, 0]\nqf = [0.5, 0.5, 0.5, 0, 0, 0]\nduration = 2.0\n"
                           "[uncertainty]\nidentified = \"id/report.json\"\n";
  Write("puma.toml", puma);
  for (const Bad& b : {Bad{"identified = \"nowhere.json\"", "no such file"},
                       Bad{"identified = \"tune-like.json\"", "not an identification report"},
                       Bad{"identified = \"id/report.json\"\nconfidence = 0", "confidence = 0 must lie in (0, 10]"}}) {
    Write("bad.toml", arm + "[uncertainty]\n" + b.uncertainty + "\n");
    const auto r = RunArmtune("simulate --problem bad.toml --no-figures --out sim", *dir_);
    EXPECT_EQ(r.status, 2) << b.uncertainty;
    EXPECT_NE(r.err.find("bad.toml"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(b.message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(*dir_ / "sim"));
  }
  const auto r = RunArmtune("simulate --problem puma.toml --no-figures --out sim", *dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("[uncertainty] identified = \"id/report.json\": the report identified the joints"), std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace armtune::ident
