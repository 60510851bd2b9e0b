// Output folders are transactions: `tune` killed with SIGKILL or SIGINT at
// 30 moments spread over the search and the writing phase, into a folder
// that holds an earlier report. After each kill the folder holds exactly one
// complete, verifiable set; the staging folders a SIGKILL leaves are gone
// after the next run.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_cli.h"

namespace {

namespace fs = std::filesystem;
using armtune::testing::RunArmtune;
using armtune::testing::Slurp;

// Starts `armtune tune ...` in dir with its output discarded; returns the pid.
pid_t Start(const fs::path& dir, int seed) {
  return armtune::testing::SpawnArmtune(
      dir, {"tune", "--set", "2", "--max-evals", "500", "--threads", "2", "--seed", std::to_string(seed), "--out", "k"});
}

// One complete set: report.json verifies, and history.csv and report.md
// belong to the same run as report.json.
void ExpectOneCompleteSet(const fs::path& dir, const std::string& when) {
  const fs::path k = dir / "k";
  ASSERT_TRUE(fs::exists(k / "report.json")) << when;
  const auto j = nlohmann::json::parse(Slurp(k / "report.json"));
  const std::string hist = Slurp(k / "history.csv");
  EXPECT_EQ(static_cast<long>(std::count(hist.begin(), hist.end(), '\n')) - 1, j["evaluations"].get<long>()) << when;
  EXPECT_NE(Slurp(k / "report.md").find("seed " + std::to_string(j["seed"].get<long>()) + ","), std::string::npos) << when;
  EXPECT_FALSE(j["interrupted"].get<bool>()) << when << ": an interrupted report must not replace a complete one";
  for (const char* f : {"response.png", "convergence.png", "trajectory-paper.csv", "trajectory-tuned.csv", "timing.json"})
    EXPECT_TRUE(fs::exists(k / f)) << when << ": " << f;
  const auto v = RunArmtune("verify k/report.json", dir);
  EXPECT_EQ(v.status, 0) << when << ": " << v.out;
}

TEST(Kill, EveryMomentLeavesOneCompleteVerifiableSet) {
  const fs::path dir = fs::temp_directory_path() / ("armtune_kill_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // The earlier report, and how long a whole run takes here.
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(RunArmtune("tune --set 2 --max-evals 500 --threads 2 --seed 100 --out k", dir).status, 0);
  const double full = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ExpectOneCompleteSet(dir, "the first run");
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> when(0.0, 1.15 * full);  // search, writing, and just after
  for (int i = 0; i < 30; ++i) {
    const int sig = i % 2 == 0 ? SIGKILL : SIGINT;
    const double at = when(rng);
    const pid_t pid = Start(dir, 101 + i);
    std::this_thread::sleep_for(std::chrono::duration<double>(at));
    kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    ExpectOneCompleteSet(dir, std::string(sig == SIGKILL ? "SIGKILL" : "SIGINT") + " at " + std::to_string(at) + " s");
  }
  // The next complete run removes what the SIGKILLs left behind.
  ASSERT_EQ(RunArmtune("tune --set 2 --max-evals 500 --threads 2 --seed 200 --out k", dir).status, 0);
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".k.staging-"), std::string::npos) << name;
    EXPECT_EQ(name.find(".k.old-"), std::string::npos) << name;
  }
  ExpectOneCompleteSet(dir, "the last run");
  fs::remove_all(dir);
}

}  // namespace
