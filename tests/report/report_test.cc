// The report layer: transactional output folders and figures whose titles
// hold characters that gnuplot and shells treat specially.
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "common/error.h"
#include "report/gnuplot.h"
#include "report/report_folder.h"
#include "support/run_cli.h"
#include "support/scratch_dir.h"

namespace armtune {
namespace {

namespace fs = std::filesystem;


std::string Read(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::vector<std::string> Entries(const fs::path& d) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(d)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

bool HaveGnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

TEST(ReportFolder, CommitReplacesTheWholeSetAndLeavesNoStaging) {
  const testing::ScratchDir scratch("report_commit");
  const fs::path& d = scratch.path();
  {
    ReportFolder a(d / "out");
    a.Write("one.txt", "1");
    a.Write("old-only.txt", "x");
    a.Commit();
  }
  {
    ReportFolder b(d / "out");
    b.Write("one.txt", "2");
    EXPECT_EQ(Read(d / "out" / "one.txt"), "1");  // nothing is visible before the commit
    b.Commit();
  }
  EXPECT_EQ(Read(d / "out" / "one.txt"), "2");
  EXPECT_FALSE(fs::exists(d / "out" / "old-only.txt")) << "the old set is replaced, not merged";
  EXPECT_EQ(Entries(d), std::vector<std::string>({".out.lock", "out"})) << "only out/ (and its lock file) remain";
}

TEST(ReportFolder, AnUncommittedFolderChangesNothing) {
  const testing::ScratchDir scratch("report_uncommitted");
  const fs::path& d = scratch.path();
  {
    ReportFolder a(d / "out");
    a.Write("f.txt", "complete");
    a.Commit();
  }
  {
    ReportFolder b(d / "out");
    b.Write("f.txt", "half");
  }  // an error or Ctrl-C before Commit
  EXPECT_EQ(Read(d / "out" / "f.txt"), "complete");
  EXPECT_EQ(Entries(d), std::vector<std::string>({".out.lock", "out"}));
}

TEST(ReportFolder, ASecondWriterOfTheSameTargetIsRefusedNamingTheLock) {
  const testing::ScratchDir scratch("report_lock");
  const fs::path& d = scratch.path();
  ReportFolder a(d / "out");
  try {
    ReportFolder b(d / "out");
    ADD_FAILURE() << "two writers";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(".out.lock"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::to_string(getpid())), std::string::npos) << e.what();
  }
  ReportFolder other(d / "elsewhere");  // another target is free
}

TEST(ReportFolder, TheLockOfARunIntoASubfolderDoesNotStopTheNextRunOnceTheSubfolderIsGone) {
  const testing::ScratchDir scratch("report_sublock");
  const fs::path& d = scratch.path();
  {
    ReportFolder a(d / "out");
    a.Write("report.json", "{}");
    a.Commit();
  }
  {
    ReportFolder sim(d / "out" / "sim");  // say simulate --out out/sim
    sim.Write("f.txt", "x");
    sim.Commit();
  }
  ASSERT_TRUE(fs::exists(d / "out" / ".sim.lock"));
  EXPECT_THROW(ReportFolder(d / "out"), InputError) << "out/sim is the user's now";
  fs::remove_all(d / "out" / "sim");
  {
    ReportFolder running(d / "out" / "sim");  // a run into out/sim holds its lock
    EXPECT_THROW(ReportFolder(d / "out"), InputError) << "the lock of a run in progress";
  }
  fs::remove_all(d / "out" / "sim");
  ReportFolder again(d / "out");  // the lock file alone no longer stops it
  again.Write("report.json", "{}");
  again.Commit();
  EXPECT_EQ(Entries(d / "out"), std::vector<std::string>({".armtune-output", "report.json"}));
}

TEST(ReportFolder, StagingLeftByADeadProcessIsRemovedByTheNextRun) {
  const testing::ScratchDir scratch("report_stale");
  const fs::path& d = scratch.path();
  fs::create_directories(d / ".out.staging-999999999");  // no such process
  ReportFolder a(d / "out");
  EXPECT_FALSE(fs::exists(d / ".out.staging-999999999"));
}

TEST(ReportFolder, AnUnwritableTargetIsAnOutputErrorNamingThePath) {
  const testing::ScratchDir scratch("report_unwritable");
  const fs::path& d = scratch.path();
  std::ofstream(d / "file") << "x";
  try {
    ReportFolder a(d / "file");
    ADD_FAILURE();
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find((d / "file").string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReportFolder(d / "file" / "below"), OutputError);
}

// Single quotes: the one gnuplot string form with no substitution at all.
TEST(Gnuplot, StringsAreSingleQuotedForGnuplot) {
  EXPECT_EQ(GnuplotScript::Str("O'Brien \"arm\" \\ x"), "'O''Brien \"arm\" \\ x'");
  EXPECT_EQ(GnuplotScript::Str("a\nb"), "'a b'");
  EXPECT_EQ(GnuplotScript::Str("`id` @m $(x)"), "'`id` @m $(x)'");
}

// A problem name with ', " and \ gives a figure (gnuplot parses the script).
TEST(Gnuplot, SimulateDrawsItsFigureWhateverTheProblemName) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const testing::ScratchDir scratch("report_name");
  const fs::path& d = scratch.path();
  std::ifstream in(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set2.toml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(0, text.find('\n'), R"(name = "O'Brien \"arm\" \\ 'test'")");
  std::ofstream(d / "p.toml") << text;
  const auto r = testing::RunArmtune("simulate --problem p.toml --out out", d);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "out" / "response.png")) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace armtune
