// docs/usage.md cannot drift from the command line: the synopsis of every
// command lists exactly the flags its `--help` (CLI11's own listing of the
// definitions) shows, no more and no fewer.
#include <filesystem>
#include <map>
#include <regex>
#include <iostream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "support/run_cli.h"

namespace {

namespace fs = std::filesystem;
using armtune::testing::RunArmtune;
using armtune::testing::Slurp;

// The synopsis block of docs/usage.md: command -> the flags its lines name.
std::map<std::string, std::set<std::string>> Synopsis() {
  const std::string doc = Slurp(fs::path(ARMTUNE_SOURCE_DIR) / "docs/usage.md");
  const size_t start = doc.find("```\narmtune "), end = doc.find("```", start + 4);
  std::istringstream block(doc.substr(start + 4, end - start - 4));
  std::map<std::string, std::set<std::string>> out;
  std::string line, command;
  const std::regex flag("--[a-z][a-z-]*");
  while (std::getline(block, line)) {
    if (line.rfind("armtune ", 0) == 0) {
      std::istringstream words(line);
      std::string armtune;
      words >> armtune >> command;
      out[command];
    }
    for (auto it = std::sregex_iterator(line.begin(), line.end(), flag); it != std::sregex_iterator(); ++it)
      out[command].insert(it->str());
  }
  return out;
}

// The flags `armtune <command> --help` lists (without --help itself).
std::set<std::string> HelpFlags(const std::string& command) {
  const auto r = RunArmtune(command + " --help", fs::temp_directory_path());
  EXPECT_EQ(r.status, 0) << r.err;
  std::set<std::string> out;
  std::istringstream lines(r.out);
  std::string line;
  const std::regex flag("^\\s+(?:-[a-zA-Z],)?(--[a-z][a-z-]*)");
  std::smatch m;
  while (std::getline(lines, line))
    if (std::regex_search(line, m, flag) && m[1] != "--help") out.insert(m[1]);
  return out;
}

TEST(UsageDoc, EverySynopsisListsExactlyTheFlagsTheCommandDefines) {
  const auto synopsis = Synopsis();
  ASSERT_EQ(synopsis.size(), 9u) << "commands in docs/usage.md's synopsis";
  for (const auto& [command, documented] : synopsis) {
    // A command this build leaves out (its option off) has no flags to compare.
    if (RunArmtune(command + " --help", fs::temp_directory_path()).err.find("was built without") != std::string::npos) {
      std::cout << command << ": not in this build, skipped\n";
      continue;
    }
    const std::set<std::string> defined = HelpFlags(command);
    for (const std::string& f : defined) EXPECT_TRUE(documented.count(f)) << command << " " << f << " is not in docs/usage.md";
    for (const std::string& f : documented) EXPECT_TRUE(defined.count(f)) << command << " " << f << " is documented but not defined";
  }
}

}  // namespace
