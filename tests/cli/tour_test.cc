// The README's tour: every example command of its table, run on a copy of the
// checkout, writes only what the checkout already holds, byte for byte (the
// committed results are what these commands make), or files git ignores. So
// a new user who tries the tour in a fresh clone keeps a clean `git status`.
// Skipped where the source tree is not a git checkout.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/run_cli.h"

namespace {

namespace fs = std::filesystem;
using armtune::testing::RunArmtune;
using armtune::testing::Slurp;

const fs::path kSrc = ARMTUNE_SOURCE_DIR;

std::string Shell(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

// The example column of README.md's tour table.
std::vector<std::string> TourCommands() {
  std::vector<std::string> out;
  std::istringstream readme(Slurp(kSrc / "README.md"));
  std::string line;
  while (std::getline(readme, line)) {
    if (line.rfind("| `", 0) != 0) continue;
    const size_t cell = line.rfind("| `armtune ");
    if (cell == std::string::npos) continue;
    const size_t start = cell + 3, end = line.find('`', start);
    out.push_back(line.substr(start + 8, end - start - 8));  // after "armtune "
  }
  return out;
}

TEST(ReadmeTour, TheExamplesRewriteTheCommittedResultsByteForByte) {
  if (Shell("git -C '" + kSrc.string() + "' rev-parse --is-inside-work-tree 2>/dev/null").rfind("true", 0) != 0)
    GTEST_SKIP() << "not a git checkout";
  const std::vector<std::string> commands = TourCommands();
  ASSERT_GE(commands.size(), 6u);
  const fs::path dir = fs::temp_directory_path() / ("armtune_tour_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::create_directory_symlink(kSrc / "problems", dir / "problems");
  fs::copy(kSrc / "results", dir / "results", fs::copy_options::recursive);
  for (const std::string& c : commands) {
    const auto r = RunArmtune(c, dir);
    EXPECT_EQ(r.status, 0) << c << "\n" << r.err;
  }
  // Every file now under results/ is the checkout's tracked file, byte for
  // byte, or one git ignores.
  std::set<std::string> tracked;
  std::istringstream ls(Shell("git -C '" + kSrc.string() + "' ls-files -z results"));
  for (std::string f; std::getline(ls, f, '\0');) tracked.insert(f);
  size_t compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir / "results")) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).string();
    if (tracked.count(rel)) {
      ++compared;
      EXPECT_TRUE(Slurp(e.path()) == Slurp(kSrc / rel)) << rel << " differs from the committed file";
    } else {
      const std::string ignored = Shell("git -C '" + kSrc.string() + "' check-ignore --no-index '" + rel + "'");
      EXPECT_FALSE(ignored.empty()) << rel << " is neither committed nor ignored: it would show in git status";
    }
  }
  EXPECT_GT(compared, 20u);
  fs::remove_all(dir);
}

}  // namespace
