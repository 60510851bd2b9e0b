// armtune under mpirun (SPEC section 12), on this machine's loopback:
//   - tune --robust, compare and pareto write byte-identical files (timing.json
//     aside) for 1, 2 and 3 ranks and 1 and 2 threads per rank, and the same
//     files as the binary run without mpirun, which never initializes MPI and
//     runs the code a build with ARMTUNE_WITH_MPI=OFF runs;
//   - a rank killed mid-run ends the job with a non-zero exit within 30 s,
//     the earlier output folder stays as it was, and the next run leaves no
//     staging folder;
//   - a bad problem file under 3 ranks is one message and exit 2.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#ifdef ARMTUNE_HAVE_ROS2_BAGS
#include "ident/bag_writer.h"
#endif

#include "support/run_cli.h"

namespace {

namespace fs = std::filesystem;
using armtune::testing::CliResult;
using armtune::testing::RunArmtune;
using armtune::testing::Slurp;

// Open MPI refuses to start as root unless told twice.
const std::string kMpiEnv = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1";

CliResult RunMpi(int ranks, const std::string& args, const fs::path& cwd) {
  const fs::path err_file = cwd / "stderr.txt";
  // Under `timeout`: a job that hangs fails its test instead of blocking the suite.
  const std::string cmd = "cd '" + cwd.string() + "' && " + kMpiEnv + " timeout -k 5 300 '" ARMTUNE_MPIEXEC "' -np " +
                          std::to_string(ranks) + " --oversubscribe '" ARMTUNE_BIN "' " + args + " 2>'" +
                          err_file.string() + "'";
  CliResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  r.err = Slurp(err_file);
  return r;
}

class MpiCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("armtune_mpi_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::string text = Slurp(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set2.toml");
    // Small enough for a test, large enough that every rank gets work.
    text += "\n[tuning.robust]\ndraws = 4\nvalidate_draws = 30\nseed = 5\n"
            "[compare]\ndraws = 20\nseed = 5\n"
            "[pareto]\npop = 16\ngens = 4\neps_points = 3\neps_evals = 50\n";
    std::ofstream(dir_ / "p.toml") << text;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path dir_;
};
fs::path MpiCli::dir_;

// Every file of folder a equals its namesake in b (wall times aside), and
// b has no file a lacks.
void ExpectSameFiles(const fs::path& a, const fs::path& b, const std::string& what) {
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(a)) {
    const std::string name = e.path().filename().string();
    if (name == "timing.json") continue;
    ++files;
    ASSERT_TRUE(fs::exists(b / name)) << what << ": " << name << " missing";
    EXPECT_TRUE(Slurp(e.path()) == Slurp(b / name)) << what << ": " << name << " differs";
  }
  size_t other = 0;
  for (const auto& e : fs::directory_iterator(b)) other += e.path().filename() != "timing.json";
  EXPECT_EQ(files, other) << what;
  EXPECT_GT(files, 3u) << what;
}

void CheckCommand(const fs::path& dir, const std::string& name, const std::string& args) {
  const std::string ref = name + "-alone";
  const CliResult r0 = RunArmtune(args + " --threads 1 --out " + ref, dir);
  ASSERT_EQ(r0.status, 0) << r0.err;
  for (const int ranks : {1, 2, 3})
    for (const int threads : {1, 2}) {
      const std::string out = name + "-" + std::to_string(ranks) + "x" + std::to_string(threads);
      const CliResult r = RunMpi(ranks, args + " --threads " + std::to_string(threads) + " --out " + out, dir);
      ASSERT_EQ(r.status, 0) << out << ": " << r.err;
      ExpectSameFiles(dir / ref, dir / out, out);
      const std::string timing = Slurp(dir / out / "timing.json");
      if (!timing.empty()) EXPECT_NE(timing.find("\"ranks\": " + std::to_string(ranks)), std::string::npos) << timing;
    }
}

TEST_F(MpiCli, RobustTuneIsByteIdenticalForAnyRanksAndThreads) {
  CheckCommand(dir_, "tune", "tune --problem p.toml --robust --max-evals 150");
}

TEST_F(MpiCli, CompareIsByteIdenticalForAnyRanksAndThreads) {
  CheckCommand(dir_, "compare", "compare --problem p.toml");
}

TEST_F(MpiCli, ParetoIsByteIdenticalForAnyRanksAndThreads) {
  CheckCommand(dir_, "pareto", "pareto --problem p.toml");
}

// Ranks on other machines need no copy of the inputs: here every rank but 0
// starts in an empty folder, where the relative paths of the problem file,
// its URDF and a tuning report lead nowhere, and the output is still that
// of the binary run alone.
TEST_F(MpiCli, OtherRanksReadNoInputFile) {
  const fs::path dir = dir_ / "inputs";
  fs::create_directories(dir / "arms");
  fs::create_directories(dir_ / "empty");
  fs::copy_file(std::string(ARMTUNE_SOURCE_DIR) + "/problems/arms/planar-3link.urdf", dir / "arms" / "planar-3link.urdf");
  std::ofstream(dir / "planar3.toml") << Slurp(std::string(ARMTUNE_SOURCE_DIR) + "/problems/planar3.toml")
                                      << "\n[compare]\ndraws = 6\nscenarios = [\"nominal\", \"mismatch\"]\n";
  std::ofstream(dir / "rank.sh") << "#!/bin/sh\n[ \"$OMPI_COMM_WORLD_RANK\" = 0 ] || cd '" << (dir_ / "empty").string()
                                 << "'\nexec '" ARMTUNE_BIN "' \"$@\"\n";
  fs::permissions(dir / "rank.sh", fs::perms::owner_all);
  ASSERT_EQ(RunArmtune("tune --problem planar3.toml --max-evals 30 --threads 1 --out t-alone", dir).status, 0);
  ASSERT_EQ(RunArmtune("compare --problem planar3.toml --tuned t-alone/report.json --threads 1 --out c-alone", dir).status, 0);
  auto run = [&](const std::string& args) {
    const std::string cmd = "cd '" + dir.string() + "' && " + kMpiEnv + " '" ARMTUNE_MPIEXEC
                            "' -np 3 --oversubscribe ./rank.sh " + args + " >/dev/null 2>'" + (dir / "err.txt").string() + "'";
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(run("tune --problem planar3.toml --max-evals 30 --threads 1 --out t-mpi"), 0) << Slurp(dir / "err.txt");
  ExpectSameFiles(dir / "t-alone", dir / "t-mpi", "tune");
  ASSERT_EQ(run("compare --problem planar3.toml --tuned t-alone/report.json --threads 1 --out c-mpi"), 0)
      << Slurp(dir / "err.txt");
  ExpectSameFiles(dir / "c-alone", dir / "c-mpi", "compare");
  EXPECT_TRUE(fs::is_empty(dir_ / "empty")) << "a rank other than 0 wrote a file";
}

#ifdef ARMTUNE_HAVE_ROS2_BAGS
// A ROS 2 bag is read on rank 0 only: the other ranks run in an empty
// folder, and the identification equals the plain run's.
TEST_F(MpiCli, ABagIsReadOnRankZeroOnly) {
  const fs::path dir = dir_ / "bag";
  fs::create_directories(dir);
  fs::create_directories(dir_ / "empty-bag");
  const std::string src = ARMTUNE_SOURCE_DIR;
  std::string text = Slurp(src + "/problems/puma560-drives.toml");
  for (size_t at = 0; (at = text.find("\"arms/", at)) != std::string::npos; at += 6) text.replace(at, 6, "\"" + src + "/problems/arms/");
  std::ofstream(dir / "puma.toml") << text;
  // The committed PUMA run as JointStates, joints in reverse order.
  std::ifstream in(src + "/results/identification-puma560/run1.csv");
  std::string line;
  std::getline(in, line);
  armtune::testing::BagTopic topic;
  const char* names[] = {"joint6", "joint5", "joint4", "joint3", "joint2", "joint1"};
  for (long k = 0; std::getline(in, line); ++k) {
    std::vector<double> v;
    for (size_t a = 0, b; a <= line.size(); a = b + 1) {
      b = std::min(line.find(',', a), line.size());
      v.push_back(std::stod(line.substr(a, b - a)));
    }
    armtune::ident::JointStateMessage m;
    m.sec = 1700000000 + k / 1000;
    m.nanosec = static_cast<std::uint32_t>((k % 1000) * 1000000);
    for (int j = 5; j >= 0; --j) {
      m.name.push_back(names[5 - j]);
      m.position.push_back(v[static_cast<size_t>(1 + j)]);
      m.effort.push_back(v[static_cast<size_t>(7 + j)]);
    }
    topic.messages.push_back(std::move(m));
  }
  armtune::testing::WriteRos2Bag(dir / "run1", {topic});
  std::ofstream(dir / "rank.sh") << "#!/bin/sh\n[ \"$OMPI_COMM_WORLD_RANK\" = 0 ] || cd '" << (dir_ / "empty-bag").string()
                                 << "'\nexec '" ARMTUNE_BIN "' \"$@\"\n";
  fs::permissions(dir / "rank.sh", fs::perms::owner_all);
  ASSERT_EQ(RunArmtune("identify --problem puma.toml --log run1 --no-figures --out alone", dir).status, 0);
  const std::string cmd = "cd '" + dir.string() + "' && " + kMpiEnv + " timeout -k 5 300 '" ARMTUNE_MPIEXEC
                          "' -np 2 --oversubscribe ./rank.sh identify --problem puma.toml --log run1 --no-figures --out mpi"
                          " >/dev/null 2>'" + (dir / "err.txt").string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << Slurp(dir / "err.txt");
  EXPECT_TRUE(Slurp(dir / "alone/report.json") == Slurp(dir / "mpi/report.json"));
  EXPECT_TRUE(fs::is_empty(dir_ / "empty-bag")) << "a rank other than 0 wrote a file";
}
#endif

TEST_F(MpiCli, ABadProblemFileIsOneMessageAndExitTwo) {
  std::ofstream(dir_ / "bad.toml") << Slurp(dir_ / "p.toml") << "\n[simulation]\nduration = -1\n";
  const CliResult r = RunMpi(3, "tune --problem bad.toml --robust --out never", dir_);
  EXPECT_EQ(r.status, 2) << r.err;
  size_t count = 0;
  for (size_t at = 0; (at = r.err.find("armtune: error:", at)) != std::string::npos; ++at) ++count;
  EXPECT_EQ(count, 1u) << r.err;
  EXPECT_NE(r.err.find("bad.toml"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "never"));
}

TEST_F(MpiCli, OnlyRankZeroRunsASimulation) {
  const CliResult r = RunMpi(3, "simulate --problem p.toml --out sim", dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  size_t wrote = 0;
  for (size_t at = 0; (at = r.err.find("armtune: wrote", at)) != std::string::npos; ++at) ++wrote;
  EXPECT_EQ(wrote, 1u) << r.err;
}

// The commands that run on rank 0 alone (simulate, simulate --gains, verify,
// export) with inputs far above Open MPI's eager limit (each over 64 KB):
// under 2 and 3 ranks every one finishes (mpirun under `timeout`, so a hang
// fails rather than blocks) and prints exactly what the plain run prints.
TEST_F(MpiCli, RootOnlyCommandsWithLargeInputsFinishAndEqualThePlainRun) {
  const fs::path d = dir_ / "large";
  fs::create_directories(d);
  const std::string src = ARMTUNE_SOURCE_DIR;
  const std::string pad(70000, ' ');
  std::string padding_comment = "\n";
  for (int i = 0; i < 2000; ++i) padding_comment += "# padding line " + std::to_string(i) + " to pass Open MPI's eager limit\n";
  for (const char* arm : {"puma560", "panda"}) {
    std::string text = Slurp(src + "/problems/" + arm + ".toml");
    // The URDF relative to the copy: the shipped arms' folder.
    for (size_t at = 0; (at = text.find("\"arms/", at)) != std::string::npos; at += 6) text.replace(at, 6, "\"" + src + "/problems/arms/");
    std::ofstream(d / (std::string(arm) + ".toml")) << text << padding_comment;
    ASSERT_GT(fs::file_size(d / (std::string(arm) + ".toml")), 65536u);
  }
  const std::string report = Slurp(src + "/results/puma560/tune-pid-smc/report.json");
  std::ofstream(d / "report.json") << report << pad;  // JSON allows trailing white space
  std::ofstream(d / "drives.json") << Slurp(src + "/results/puma560-drives/tune-pid/report.json") << pad;
  std::ofstream(d / "panda.json") << Slurp(src + "/results/panda/tune-pid-smc/report.json") << pad;
  std::ofstream(d / "gains.json") << "{\"gains\": {\"tuned\": " << [&] {
    // the tuned gains object of the committed report, with padding inside the JSON
    const size_t at = report.find("\"tuned\"", report.find("\"gains\""));
    const size_t open = report.find('{', at);
    int depth = 0;
    size_t end = open;
    for (; end < report.size(); ++end) {
      if (report[end] == '{') ++depth;
      if (report[end] == '}' && --depth == 0) break;
    }
    return report.substr(open, end - open + 1);
  }() << pad << "}}";
  // A robot log (t, q, tau) cut from a simulated run, 1.7 MB, and a problem
  // whose exciting trajectory takes a short search.
  {
    ASSERT_EQ(RunArmtune("simulate --problem puma560.toml --no-figures --out run", d).status, 0);
    std::ifstream in(d / "run/trajectory-pid-smc.csv");
    std::ofstream log(d / "log.csv");
    std::string line;
    for (bool head = true; std::getline(in, line); head = false) {
      std::vector<std::string> f;
      for (size_t a = 0, b; a <= line.size(); a = b + 1) {
        b = line.find(',', a);
        if (b == std::string::npos) b = line.size();
        f.push_back(line.substr(a, b - a));
      }
      // t, x1..6, q1..6, dq1..6, tau1..6, ...: keep t, q and tau
      std::string out = f[0];
      for (int k = 7; k < 13; ++k) out += "," + f[static_cast<size_t>(k)];
      for (int k = 19; k < 25; ++k) out += "," + f[static_cast<size_t>(k)];
      log << out << "\n";
      (void)head;
    }
    ASSERT_GT(fs::file_size(d / "log.csv"), 65536u);
    std::ofstream(d / "excite.toml") << Slurp(d / "puma560.toml") << "\n[excitation]\nmax_evals = 40\n";
  }
  const std::vector<std::string> commands = {
      "identify --problem puma560.toml --log log.csv --no-figures --out i1",
      "excite --problem excite.toml --no-figures --out x1",
      "simulate --problem puma560.toml --json --no-figures --out s1",
      "simulate --problem panda.toml --json --no-figures --out s2",
      "simulate --problem puma560.toml --gains gains.json --json --no-figures --out s3",
      "verify report.json",
      "export drives.json --format ros2_control",
      "export report.json --format yaml",
      "verify panda.json",
      "export panda.json --format yaml",
  };
  for (const std::string& c : commands) {
    const CliResult plain = RunArmtune(c, d);
    ASSERT_EQ(plain.status, 0) << c << "\n" << plain.err;
    const fs::path report = c.rfind("identify", 0) == 0 ? d / "i1/report.json" : c.rfind("excite", 0) == 0 ? d / "x1/trajectory.csv" : fs::path();
    const std::string plain_file = report.empty() ? "" : Slurp(report);
    for (int ranks : {2, 3}) {
      const CliResult r = RunMpi(ranks, c, d);
      EXPECT_EQ(r.status, 0) << ranks << " ranks: " << c << "\n" << r.err;
      EXPECT_TRUE(r.out == plain.out) << ranks << " ranks: " << c << " printed another output";
      if (!report.empty()) EXPECT_TRUE(Slurp(report) == plain_file) << ranks << " ranks: " << c << " wrote another " << report;
    }
  }
}

// Starts a robust tune under 2 ranks long enough to be stopped in the middle
// of its search, and returns mpirun's pid once the search has begun (the
// tune announces its training runs once the problem is read and the output
// folder staged); *rank1 is rank 1's pid.
// The distributed commands (tune, compare, pareto) on the six- and
// seven-joint arms, with budgets small enough for a test: under 2 and 3
// ranks each finishes and writes the files (timing.json aside) the plain
// run writes.
TEST_F(MpiCli, DistributedCommandsOnThePumaAndThePandaEqualThePlainRun) {
  const fs::path d = dir_ / "arms";
  fs::create_directories(d);
  const std::string src = ARMTUNE_SOURCE_DIR;
  for (const char* arm : {"puma560", "panda"}) {
    std::string text = Slurp(src + "/problems/" + arm + ".toml");
    for (size_t at = 0; (at = text.find("\"arms/", at)) != std::string::npos; at += 6) text.replace(at, 6, "\"" + src + "/problems/arms/");
    text += "\n[compare]\ndraws = 4\nscenarios = [\"nominal\", \"mismatch\"]\n[pareto]\npop = 8\ngens = 1\n";
    std::ofstream(d / (std::string(arm) + ".toml")) << text;
  }
  std::vector<std::pair<std::string, std::string>> runs;
  for (const std::string arm : {"puma560", "panda"}) {
    runs.emplace_back("tune --problem " + arm + ".toml --max-evals 24 --threads 1 --no-figures --out", "tune-" + arm);
    runs.emplace_back("compare --problem " + arm + ".toml --threads 1 --no-figures --out", "compare-" + arm);
    runs.emplace_back("pareto --problem " + arm + ".toml --no-check --threads 1 --no-figures --out", "pareto-" + arm);
  }
  for (const auto& [args, name] : runs) {
    const CliResult plain = RunArmtune(args + " " + name + "-plain", d);
    ASSERT_EQ(plain.status, 0) << args << "\n" << plain.err;
    for (int ranks : {2, 3}) {
      const std::string out = name + "-" + std::to_string(ranks);
      const CliResult r = RunMpi(ranks, args + " " + out, d);
      ASSERT_EQ(r.status, 0) << ranks << " ranks: " << args << "\n" << r.err;
      ExpectSameFiles(d / (name + "-plain"), d / out, args + " under " + std::to_string(ranks) + " ranks");
    }
  }
}

// Starts `mpirun -np 2 armtune <args>` in dir without waiting, its stderr
// into `err`; returns mpirun's pid.
pid_t SpawnMpirun(const fs::path& dir, const std::string& args, const fs::path& err) {
  const pid_t mpirun = fork();
  if (mpirun == 0) {
    const std::string cmd = "cd '" + dir.string() + "' && exec env " + kMpiEnv + " '" ARMTUNE_MPIEXEC
                            "' -np 2 --oversubscribe '" ARMTUNE_BIN "' " + args + " >/dev/null 2>'" + err.string() + "'";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return mpirun;
}

pid_t StartLongTune(const fs::path& dir, pid_t* rank1) {
  const fs::path err = dir / "long.err";
  fs::remove(err);
  const pid_t mpirun = SpawnMpirun(dir, "tune --problem p.toml --robust --max-evals 100000 --threads 1 --out k", err);
  *rank1 = -1;
  bool begun = false;
  for (int i = 0; i < 1200 && *rank1 < 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (!begun && Slurp(err).find("robust tuning on") != std::string::npos) {
      begun = true;
      std::this_thread::sleep_for(std::chrono::seconds(1));  // into the search
    }
    if (!begun) continue;
    for (const auto& e : fs::directory_iterator("/proc")) {
      const std::string pid = e.path().filename().string();
      if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
      const std::string stat = Slurp(e.path() / "stat");
      const size_t close = stat.rfind(')');
      if (close == std::string::npos) continue;
      int ppid = 0;
      if (sscanf(stat.c_str() + close + 2, "%*c %d", &ppid) != 1 || ppid != mpirun) continue;
      const std::string env = Slurp(e.path() / "environ");
      if (env.find(std::string("OMPI_COMM_WORLD_RANK=1") + '\0') != std::string::npos) *rank1 = std::stoi(pid);
    }
  }
  return mpirun;
}

// Waits up to 60 s for pid; returns the seconds it took (-1: still running, killed now).
double WaitFor(pid_t pid, int* status) {
  const auto t0 = std::chrono::steady_clock::now();
  pid_t done = 0;
  while ((done = waitpid(pid, status, WNOHANG)) == 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (done == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, status, 0);
    return -1;
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A folder `dir` (under the suite's folder) holding the problem and a complete earlier report in k/;
// returns that report.
std::string EarlierReport(const fs::path& dir) {
  fs::create_directories(dir);
  fs::copy_file(dir.parent_path() / "p.toml", dir / "p.toml");
  if (RunMpi(2, "tune --problem p.toml --robust --max-evals 150 --threads 1 --out k", dir).status != 0) return {};
  return Slurp(dir / "k" / "report.json");
}

TEST_F(MpiCli, AKilledRankEndsTheJobAndLeavesTheEarlierFolder) {
  const fs::path dir = dir_ / "kill";
  const std::string before = EarlierReport(dir);
  ASSERT_FALSE(before.empty());
  pid_t rank1 = -1;
  const pid_t mpirun = StartLongTune(dir, &rank1);
  if (rank1 <= 0) kill(mpirun, SIGKILL);
  ASSERT_GT(rank1, 0) << "rank 1 not found; stderr: " << Slurp(dir / "long.err");
  kill(rank1, SIGKILL);
  int status = 0;
  const double secs = WaitFor(mpirun, &status);
  ASSERT_GE(secs, 0) << "mpirun still running 60 s after the kill";
  EXPECT_LE(secs, 30.0);
  EXPECT_FALSE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "a killed rank must fail the job";
  EXPECT_EQ(Slurp(dir / "k" / "report.json"), before) << "the earlier report must stay";
  // The next run completes and removes the staging folder the killed one left.
  ASSERT_EQ(RunMpi(2, "tune --problem p.toml --robust --max-evals 150 --threads 1 --seed 9 --out k", dir).status, 0);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".k.staging-"), std::string::npos) << e.path();
}

// Open MPI's mpirun ends the job on Ctrl-C and forwards SIGUSR1: every rank
// stops, and rank 0 writes the best so far beside the complete report, as
// Ctrl-C does without MPI.
TEST_F(MpiCli, SigusrToMpirunStopsLikeCtrlC) {
  const fs::path dir = dir_ / "stop";
  const std::string before = EarlierReport(dir);
  ASSERT_FALSE(before.empty());
  pid_t rank1 = -1;
  const pid_t mpirun = StartLongTune(dir, &rank1);
  kill(mpirun, SIGUSR1);
  int status = 0;
  const double secs = WaitFor(mpirun, &status);
  ASSERT_GE(secs, 0) << "mpirun still running 60 s after SIGUSR1";
  EXPECT_LE(secs, 30.0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << Slurp(dir / "long.err");
  EXPECT_EQ(Slurp(dir / "k" / "report.json"), before) << "the complete report must stay";
  const std::string stopped = Slurp(dir / "k.interrupted" / "report.json");
  EXPECT_NE(stopped.find("\"interrupted\": true"), std::string::npos) << Slurp(dir / "long.err");
}

// SIGUSR1 the moment a robust validation of about a minute begins (the
// signal may reach a rank just before it enters the validation's batch, or
// inside it): the job ends within seconds, the best so far interrupted.
TEST_F(MpiCli, SigusrAsValidationBeginsStopsWithinSeconds) {
  const fs::path dir = dir_ / "validation";
  fs::create_directories(dir);
  std::string text = Slurp(std::string(ARMTUNE_SOURCE_DIR) + "/problems/set2.toml");
  text += "\n[tuning.robust]\ndraws = 2\nvalidate_draws = 100000\nseed = 5\n";
  std::ofstream(dir / "v.toml") << text;
  const fs::path err = dir / "v.err";
  const pid_t mpirun = SpawnMpirun(dir, "tune --problem v.toml --robust --max-evals 30 --threads 1 --no-figures --out v", err);
  bool begun = false;
  for (int i = 0; i < 6000 && !begun; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    begun = Slurp(err).find("validating") != std::string::npos;
  }
  ASSERT_TRUE(begun) << Slurp(err);
  kill(mpirun, SIGUSR1);
  int status = 0;
  const double secs = WaitFor(mpirun, &status);
  ASSERT_GE(secs, 0) << "mpirun still running 60 s after SIGUSR1";
  EXPECT_LE(secs, 15.0) << Slurp(err);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << Slurp(err);
  EXPECT_NE(Slurp(dir / "v.interrupted" / "report.json").find("\"interrupted\": true"), std::string::npos) << Slurp(err);
}

TEST_F(MpiCli, AWallClockBudgetIsRefusedAcrossRanks) {
  const CliResult r = RunMpi(2, "pareto --problem p.toml --time-budget 5 --out tb", dir_);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--time-budget"), std::string::npos) << r.err;
}

}  // namespace
