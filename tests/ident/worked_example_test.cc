// The committed worked example (results/identification-puma560, written by
// examples/identification/puma560.py): its identification against the
// "real" arm that made its logs, which the example writes beside it
// (real/real.toml). The truth enters here only, as it does in the example.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "ident/consistent.h"
#include "ident/regressor.h"
#include "model/chain_arm.h"
#include "problem/problem_file.h"
#include "support/run_cli.h"
#include "support/scratch_dir.h"

namespace armtune::ident {
namespace {

namespace fs = std::filesystem;

const fs::path kExample = fs::path(ARMTUNE_SOURCE_DIR) / "results/identification-puma560";

nlohmann::json Report() {
  std::ifstream in(kExample / "identify/report.json");
  return nlohmann::json::parse(in);
}

TEST(WorkedExample, TheBaseParametersLieWithinThreeStandardErrorsOfTheRealArm) {
  const nlohmann::json j = Report();
  const ProblemSpec real = LoadProblemFile(kExample / "real/real.toml");
  const std::vector<std::string> names = j["standard_parameters"].get<std::vector<std::string>>();
  const Eigen::VectorXd truth_pi = ParametersOf(real.Plant().chain()->rigid(), real.Plant().drives());
  ASSERT_EQ(static_cast<size_t>(truth_pi.size()), names.size());
  int within = 0, count = 0;
  std::string outside;
  for (size_t i = 0; i < j["base_parameters"].size(); ++i) {
    double truth = 0;
    for (const auto& [name, c] : j["projection"][i].items())
      truth += c.get<double>() * truth_pi[std::find(names.begin(), names.end(), name) - names.begin()];
    const auto& b = j["base_parameters"][i];
    const double z = (b["value"].get<double>() - truth) / b["std_error"].get<double>();
    ++count;
    within += std::abs(z) <= 3;
    if (!(std::abs(z) <= 3)) outside += " " + b["name"].get<std::string>() + " (z = " + std::to_string(z) + ")";
  }
  EXPECT_EQ(count, 52);
  EXPECT_GE(within, 0.95 * count) << within << " of " << count << ";" << outside;
}

TEST(WorkedExample, TheSecondExcitationIsPredictedToTheNoiseAndEveryLinkIsConsistent) {
  const nlohmann::json j = Report();
  constexpr double kSigma = 0.5;  // the example's torque sensor noise [N m]
  for (const auto& [joint, rms] : j["validation_rms"]["fit"].items()) {
    EXPECT_LE(rms.get<double>(), 1.2 * kSigma) << joint;
    EXPECT_GT(j["validation_rms"]["problem_model"][joint].get<double>(), rms.get<double>()) << joint;
  }
  const nlohmann::json& p = j["consistent"]["parameters"];
  ASSERT_EQ(p.size(), 78u);
  for (int link = 0; link < 6; ++link) {
    double pi[10];
    for (int i = 0; i < 10; ++i) pi[i] = p[static_cast<size_t>(10 * link + i)]["value"].get<double>();
    EXPECT_TRUE(PhysicallyConsistent(pi)) << "link " << link + 1;
  }
  for (size_t i = 60; i < 78; ++i) EXPECT_GE(p[i]["value"].get<double>(), 0) << p[i]["name"];
}

// The loop closed: PID gains tuned on the identified arm, run on the real
// arm (simulated again here), give an ISE within 5 % of gains tuned on the
// real arm itself.
TEST(WorkedExample, GainsTunedOnTheIdentifiedArmDoOnTheRealArmWhatGainsTunedOnItDo) {
  auto ise = [](const std::string& gains) {
    const armtune::testing::ScratchDir out("worked_" + gains);
    const auto r = armtune::testing::RunArmtune(
        "simulate --problem results/identification-puma560/real/real.toml --controller pid --gains "
        "results/identification-puma560/" + gains + "/report.json --json --no-figures --out " +
            (out / "sim").string(),
        ARMTUNE_SOURCE_DIR);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out)["metrics"]["ise"].get<double>();
  };
  const double identified = ise("tune-identified"), real = ise("tune-real");
  EXPECT_LE(std::abs(identified / real - 1), 0.05) << identified << " against " << real;
}

}  // namespace
}  // namespace armtune::ident
