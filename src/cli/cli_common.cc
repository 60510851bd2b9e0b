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
    std::error_code ec;
    if (!std::filesystem::exists(args.problem, ec))
      throw InputError(fmt::format("--problem {}: no such file{}", Shorten(args.problem),
                                   ec ? " (" + ec.message() + ")" : std::string()));
    return LoadProblemFile(args.problem);
  }
  const std::string rel = fmt::format("problems/set{}.toml", args.set);
  std::vector<std::filesystem::path> looked;
  for (const std::filesystem::path& dir : DataFolders()) {
    const std::filesystem::path p = dir == "." ? std::filesystem::path(rel) : dir / rel;  // reports name it as given
    std::error_code ec;
    if (std::filesystem::exists(p, ec)) return LoadProblemFile(p);
    looked.push_back(dir / "problems");
  }
  std::vector<std::string> names;
  for (const auto& p : looked) names.push_back(p.string());
  throw InputError(fmt::format("--set {}: no problem file {} (looked in {})", args.set, rel, fmt::join(names, ", ")));
}

std::vector<std::filesystem::path> DataFolders() {
  std::vector<std::filesystem::path> dirs{"."};
  if (const char* env = std::getenv("ARMTUNE_DATA_DIR"); env && *env) dirs.emplace_back(env);
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path().parent_path() / "share" / "armtune");  // installed: <prefix>/bin/armtune
    dirs.push_back(exe.parent_path() / "share" / "armtune");                // a build tree
  }
  return dirs;
}

std::filesystem::path DefaultOutDir(const ProblemSpec& spec, std::string_view command) {
  return std::filesystem::path("results") / spec.stem / std::string(command);
}

std::string TuneFolder(ControllerKind kind, bool robust) {
  return fmt::format("tune-{}{}", ToString(kind), robust ? "-robust" : "");
}

int ResolveThreads(int flag, int from_file) {
  if (flag > 0) return flag;
  if (from_file > 0) return from_file;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void PrintWarnings(const ReportFolder& out) {
  for (const std::string& w : out.warnings()) std::cerr << "armtune: warning: " << w << "\n";
}

namespace {
std::atomic<bool> g_stop{false};
extern "C" void OnSigint(int) {
  if (g_stop.exchange(true)) _exit(130);
}
}  // namespace

const std::atomic<bool>* CatchInterrupt() {
  std::signal(SIGINT, OnSigint);
  return &g_stop;
}

bool Interrupted() { return g_stop.load(); }

}  // namespace armtune::cli
