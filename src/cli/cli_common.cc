#include "cli/cli_common.h"

#include <cmath>
#include <cstdlib>
#include <csignal>
#include <fstream>
#include <iostream>
#include <unistd.h>
#include <thread>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "common/cluster.h"
#include "common/input_file.h"
#include "common/error.h"

namespace armtune::cli {

CLI::Validator InRange(double lo, double hi) {
  const std::string range = fmt::format("[{:g}, {:g}]", lo, hi);
  return CLI::Validator(
      [lo, hi, range](const std::string& text) {
        double v = 0;
        if (CLI::detail::lexical_cast(text, v) && std::isfinite(v) && v >= lo && v <= hi) return std::string();
        return fmt::format("{} is not a number in {}", text.substr(0, 60), range);
      },
      "in " + range);
}

void AddProblemOptions(CLI::App* cmd, ProblemArgs* args) {
  auto* set = cmd->add_option("--set", args->set, "Paper parameter set N: problems/setN.toml")->check(InRange(1, 1000));
  auto* prob = cmd->add_option("--problem", args->problem, "Problem file (TOML)");
  set->excludes(prob);
}

namespace {
// A value echoed in a message, cut to a readable length.
std::string Shorten(const std::string& s) { return s.size() > 200 ? s.substr(0, 200) + "..." : s; }
}  // namespace

ProblemSpec LoadProblem(const ProblemArgs& args) {
  if (args.set == 0 && args.problem.empty())
    throw InputError("give the problem: --set N (problems/setN.toml) or --problem FILE");
  if (!args.problem.empty()) {
    // Read on rank 0 under MPI (common/cluster.h): the other ranks need no file system of their own.
    if (std::string why; !InputFileExists(args.problem, &why))
      throw InputError(fmt::format("--problem {}: no such file{}", Shorten(args.problem), why.empty() ? why : " (" + why + ")"));
    return LoadProblemFile(args.problem);
  }
  // Beside the binary: <prefix>/bin/armtune once installed, <build>/armtune in a build tree.
  std::vector<std::filesystem::path> roots;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) roots = {exe.parent_path().parent_path(), exe.parent_path()};
  return LoadPaperSet(args.set, roots, fmt::format("--set {}", args.set));
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(item);
  return out;
}

void AddFigureOption(CLI::App* cmd) {
  cmd->add_flag_callback("--no-figures", [] { ReportFolder::SetDrawFigures(false); },
                         "Write the figures' gnuplot scripts and data but do not draw them");
}

void PrintWarnings(const ReportFolder& out) {
  for (const std::string& w : out.warnings()) std::cerr << "armtune: warning: " << w << "\n";
}

namespace {
std::atomic<bool> g_seen{false};
extern "C" void OnSigint(int) {
  if (g_seen.exchange(true)) _exit(130);  // the second Ctrl-C ends the process now
  cluster::SignalStop();
}
}  // namespace

// Under mpirun, Open MPI's mpirun does not pass Ctrl-C on to the ranks (it
// ends the job); it does forward SIGUSR1, which stops the run as Ctrl-C
// does alone. Slurm's srun passes SIGINT to every task.
const std::atomic<bool>* CatchInterrupt() {
  std::signal(SIGINT, OnSigint);
  if (cluster::Size() > 1) std::signal(SIGUSR1, OnSigint);
  return cluster::StopFlag();
}

bool Interrupted() { return cluster::StopFlag()->load(); }

}  // namespace armtune::cli
