// A gtest fixture for command-line tests: a fresh folder per test (named
// after the suite's prefix and the test), the text of problems/set2.toml,
// and the check every hostile-input test makes.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "support/run_cli.h"

namespace armtune::testing {

class CliFixture : public ::testing::Test {
 protected:
  explicit CliFixture(const std::string& prefix) : prefix_(prefix) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           (prefix_ + std::to_string(getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    set2_ = Slurp(std::filesystem::path(ARMTUNE_SOURCE_DIR) / "problems/set2.toml");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }
  // Exit 2, `mention` in the message, no "internal error", a short message.
  void ExpectInputError(const std::string& cmd, const std::string& mention) {
    const auto r = RunArmtune(cmd, dir_);
    const std::string args = cmd.substr(0, 120), err = r.err.substr(0, 600);
    EXPECT_EQ(r.status, 2) << args << ": " << err;
    EXPECT_NE(r.err.find(mention), std::string::npos) << args << ": " << err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << args << ": " << err;
    EXPECT_LT(r.err.size(), 2000u) << "values echoed in messages are truncated";
  }
  std::string prefix_;
  std::filesystem::path dir_;
  std::string set2_;
};

}  // namespace armtune::testing
