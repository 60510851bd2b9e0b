// The layering rule of docs/design.md "Layout", checked on the sources: a file may
// include its own folder and the folders of lower layers only. In particular
// io/ includes nothing but common/ (it knows no armtune type), and no folder
// of the core (common io model control cost sim) reaches up into tuning,
// compare, pareto, the problem file, reports or the CLI.
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;

// Lower rank = lower layer. Folders of equal rank may not include each other.
const std::map<std::string, int> kRank = {
    {"common", 0}, {"io", 1},      {"model", 2},   {"control", 3}, {"cost", 4},   {"sim", 5},
    {"tune", 6},   {"compare", 6}, {"ident", 6}, {"pareto", 7},  {"problem", 8}, {"report", 9}, {"runs", 10}, {"cli", 11},
};

TEST(Layering, NoFileIncludesAFolderAboveItsOwn) {
  const fs::path src = fs::path(ARMTUNE_SOURCE_DIR) / "src";
  const std::regex include(R"re(^\s*#\s*include\s+"([a-z_]+)/[^"]+")re");
  int files = 0, edges = 0;
  for (const auto& e : fs::recursive_directory_iterator(src)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = e.path().extension().string();
    if (ext != ".h" && ext != ".cc") continue;
    const std::string folder = fs::relative(e.path(), src).begin()->string();
    ASSERT_TRUE(kRank.count(folder)) << "src/" << folder << " has no layer: add it to kRank and the layout in docs/design.md";
    ++files;
    std::ifstream in(e.path());
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      std::smatch m;
      if (!std::regex_search(line, m, include)) continue;
      const std::string to = m[1];
      ++edges;
      ASSERT_TRUE(kRank.count(to)) << e.path() << ":" << n << " includes unknown folder " << to;
      EXPECT_TRUE(to == folder || kRank.at(to) < kRank.at(folder))
          << fs::relative(e.path(), src).string() << ":" << n << " (layer " << folder << ") includes " << to
          << "/, which is not below it";
    }
  }
  EXPECT_GT(files, 50);  // the scan saw the tree
  EXPECT_GT(edges, 100);
}

}  // namespace

namespace {

// Reports only render: no file in src/report/ runs a simulation, a search or
// a comparison; the command layer and src/runs/ hand reports their results.
TEST(Layering, ReportsCallNothingThatSimulates) {
  const fs::path dir = fs::path(ARMTUNE_SOURCE_DIR) / "src" / "report";
  const std::regex call(R"re(\b(Simulate|SimulateCase|SimulatePair|RunCompare|RunPareto|Tune|CheckRobust|Evaluate|EvaluateGains|PerPlant|TrainingPlantSet)\s*\()re");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path());
    std::string line;
    ++files;
    for (int n = 1; std::getline(in, line); ++n) {
      if (line.find("//") != std::string::npos) line.erase(line.find("//"));
      std::smatch m;
      EXPECT_FALSE(std::regex_search(line, m, call))
          << "src/report/" << e.path().filename().string() << ":" << n << " calls " << m[1] << ", which simulates";
    }
  }
  EXPECT_GT(files, 8);
}

// One cluster seam (docs/design.md, "One distribution layer over MPI"): no
// file above common/ asks whether the job is distributed or runs something
// on the root by itself; inputs, output and batches go through common/.
// And main.cc walks the table of commands in cli/commands.cc, naming none.
TEST(Layering, OnlyCommonDecidesWhatRunsWhereAndMainNamesNoCommand) {
  const std::regex cluster_call(R"re(\b(Distributed\s*\(\s*\)|OnRoot\w*))re");
  int files = 0;
  for (const fs::path top : {fs::path(ARMTUNE_SOURCE_DIR) / "src", fs::path(ARMTUNE_SOURCE_DIR) / "python"})
    for (const auto& e : fs::recursive_directory_iterator(top)) {
      const std::string ext = e.path().extension().string();
      if (!e.is_regular_file() || (ext != ".cc" && ext != ".h")) continue;
      const std::string rel = fs::relative(e.path(), ARMTUNE_SOURCE_DIR).string();
      if (rel.rfind("src/common/", 0) == 0) continue;
      ++files;
      std::ifstream in(e.path());
      std::string line;
      for (int n = 1; std::getline(in, line); ++n) {
        if (line.find("//") != std::string::npos) line.erase(line.find("//"));
        std::smatch m;
        EXPECT_FALSE(std::regex_search(line, m, cluster_call)) << rel << ":" << n << " calls " << m[1];
      }
    }
  EXPECT_GT(files, 50);
  std::ifstream in(fs::path(ARMTUNE_SOURCE_DIR) / "src" / "cli" / "main.cc");
  const std::regex name("\"(simulate|tune|verify|compare|pareto|export)\"");
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) EXPECT_FALSE(std::regex_search(line, name)) << "src/cli/main.cc:" << n << " names a command";
}

}  // namespace
