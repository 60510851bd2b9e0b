// The one input reader and the output rule, in one process (their MPI side:
// tests/cli/mpi_cli_test.cc, where other ranks read no file and a bad --out
// ends every rank with one message).
//   - each way a read fails raises the InputError its caller named, and a
//     readable file comes back byte for byte (the oracle: the bytes written);
//   - RootOnly makes the object on rank 0 and raises what making it raised;
//   - DistributedUntil stops at the first result done() accepts and runs
//     nothing after it, which is what the objective's loop over plants did.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "common/cluster.h"
#include "common/error.h"
#include "common/input_file.h"

namespace armtune {
namespace {

std::string MessageOf(const std::filesystem::path& p, std::uintmax_t limit) {
  try {
    ReadInputFile(p, limit, {"missing", "not regular", "too large", "unreadable"});
  } catch (const InputError& e) {
    return e.what();
  }
  return "read";
}

TEST(InputFile, EachFailureRaisesItsOwnMessageAndAFileComesBackWhole) {
  const auto dir = std::filesystem::path(testing::TempDir()) / "armtune_input_file";
  std::filesystem::create_directories(dir);
  const std::string bytes = std::string("a\0b\r\n\xff", 6) + std::string(5000, 'x');
  { std::ofstream(dir / "f.bin", std::ios::binary) << bytes; }
  EXPECT_EQ(ReadInputFile(dir / "f.bin", bytes.size(), InputFileMessages::For("w", bytes.size())), bytes);
  EXPECT_EQ(MessageOf(dir / "none", 100), "missing");
  EXPECT_EQ(MessageOf(dir, 100), "not regular");
  EXPECT_EQ(MessageOf(dir / "f.bin", bytes.size() - 1), "too large");
  std::filesystem::permissions(dir / "f.bin", std::filesystem::perms::none);
  if (!std::ifstream(dir / "f.bin")) EXPECT_EQ(MessageOf(dir / "f.bin", bytes.size()), "unreadable");  // not as root
  std::filesystem::permissions(dir / "f.bin", std::filesystem::perms::owner_all);
  const InputFileMessages m = InputFileMessages::For("--gains g.json", 7);
  EXPECT_EQ(m.missing, "--gains g.json: no such file");
  EXPECT_EQ(m.too_large, "--gains g.json: larger than 7 bytes");
  std::string why = "stale";
  EXPECT_TRUE(InputFileExists(dir / "f.bin", &why));
  EXPECT_FALSE(InputFileExists(dir / "none", &why));
  EXPECT_EQ(why, "");
  std::filesystem::remove_all(dir);
}

TEST(Cluster, RootOnlyMakesTheObjectOnRankZeroAndRaisesItsError) {
  const std::unique_ptr<std::string> made = cluster::RootOnly<std::string>([] { return std::make_unique<std::string>("x"); });
  ASSERT_TRUE(made);
  EXPECT_EQ(*made, "x");
  EXPECT_THROW(cluster::RootOnly<std::string>([]() -> std::unique_ptr<std::string> { throw OutputError("bad --out"); }),
               OutputError);
}

TEST(Cluster, DistributedUntilStopsAtTheFirstDoneResult) {
  int ran = 0;
  const std::vector<int> got = cluster::DistributedUntil<int>(10, [&](long i) { return ++ran, static_cast<int>(i * i); },
                                                              [](int v) { return v > 10; });
  EXPECT_EQ(got, (std::vector<int>{0, 1, 4, 9, 16}));
  EXPECT_EQ(ran, 5);
  EXPECT_EQ((cluster::DistributedUntil<int>(3, [](long i) { return static_cast<int>(i); }, [](int) { return false; })),
            (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE((cluster::DistributedUntil<int>(0, [](long) { return 1; }, [](int) { return true; })).empty());
}

}  // namespace
}  // namespace armtune
