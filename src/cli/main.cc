// armtune: tune PID and PID-SMC gains for the paper's 2-DOF planar arm or any serial arm from URDF.
// Exit status: 0 ok, 2 bad input (flags, problem or gains files), 1 anything else.
// Under mpirun every rank runs this; rank 0 prints and writes (common/cluster.h).
#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "common/cluster.h"
#include "common/error.h"

namespace {
// Where a rank other than 0 reports an error only it has (its own stderr is
// silenced so that a message is printed once, by rank 0).
int g_rank_stderr = 2;

void RankError(const std::string& text) {
  const std::string line = armtune::cluster::Size() > 1
                               ? "armtune: rank " + std::to_string(armtune::cluster::Rank()) + ": " + text + "\n"
                               : "armtune: " + text + "\n";
  if (write(g_rank_stderr, line.data(), line.size()) < 0) {
  }
}

int Main(int argc, char** argv) {
  CLI::App app{"armtune: measured, reproducible gain tuning for PID and PID-SMC control of robot arms"};
  app.set_version_flag("--version", ARMTUNE_VERSION);
  app.require_subcommand(1);
  using armtune::cli::Command;
  for (const Command& c : armtune::cli::Commands())
    if (c.setup) c.setup(app);
  const Command* command = argc > 1 ? armtune::cli::FindCommand(argv[1]) : nullptr;
  if (command && command->missing) {
    if (!armtune::cluster::Root()) return 2;
    std::cerr << "armtune: " << command->name << ": " << command->missing << "\n";
    return 2;
  }
  if (argc > 1 && argv[1][0] != '-' && !command) {
    std::string names;
    for (const Command& c : armtune::cli::Commands())
      if (c.setup) names += std::string(names.empty() ? "" : ", ") + c.name;
    std::cerr << "armtune: unknown command '" << argv[1] << "' (expected: " << names
              << ")\nRun 'armtune --help' for usage.\n";
    return 2;
  }
  // A root-only command: rank 0 runs it alone, the other ranks end here.
  if (command && !command->distributed) {
    if (!armtune::cluster::Root()) return 0;
    armtune::cluster::Detach();
  }
  // --help and --version print once, from rank 0.
  if (!command && !armtune::cluster::Root()) return 0;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "armtune: " << e.what() << "\nRun 'armtune --help' for usage.\n";
    return 2;
  } catch (const armtune::cli::ExitFailure&) {
    return 1;
  } catch (const armtune::InputError& e) {
    std::cerr << "armtune: error: " << e.what() << "\n";
    return 2;
  } catch (const armtune::OutputError& e) {
    std::cerr << "armtune: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    // Not the same error on every rank, or a defect: end the whole job now
    // rather than leave the other ranks waiting for this one.
    RankError(std::string("internal error: ") + e.what());
    if (armtune::cluster::Size() > 1) armtune::cluster::Abort(1);
    return 1;
  }
  return 0;
}
}  // namespace

// The same bits on every x86-64 CPU, inside the libraries too (docs/design.md,
// "Reproducible bits"). armtune's own arithmetic calls no libm function that
// rounds differently across CPUs (common/fast_math.h), but glibc's libm picks
// its exp, log, pow, sin, cos and expm1 at load time among SSE2, FMA and FMA4
// builds that round differently, and NLopt, pagmo and urdfdom call them (pagmo's
// crossover draws through pow, urdfdom turns a URDF origin's rpy into a
// quaternion through sin and cos). glibc's hwcaps tunable masks the FMA
// builds, so every CPU runs the SSE2 ones; it is read only when a program
// starts, so armtune starts itself once more with it set (the first thing it
// does, before MPI or any thread, keeping the process id and every argument).
// Set ARMTUNE_NATIVE_LIBM=1 to skip this (the numbers may then differ in the
// last bits from a run on another CPU). If the exec fails, armtune goes on as
// it is. The second start costs what loading the program costs: measured
// 85 -> 151 ms for `armtune --version` (most of it the shared libraries, Open
// MPI's among them), 0.3 -> 0.54 s in the sanitizer build.
void PinLibmVariants(char** argv) {
#if defined(__GLIBC__) && defined(__x86_64__)
  static constexpr char kMask[] = "glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4";
  if (std::getenv("ARMTUNE_NATIVE_LIBM")) return;
  // Without FMA (or FMA4) glibc runs its SSE2 builds anyway: nothing to mask.
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("fma") && !__builtin_cpu_supports("fma4")) return;
  const char* now = std::getenv("GLIBC_TUNABLES");
  if (now && std::string_view(now).find(kMask) != std::string_view::npos) return;  // already pinned
  const std::string value = now && *now ? std::string(now) + ":" + kMask : std::string(kMask);
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Still here: the exec failed (no /proc); run with the libm we have.
  if (now) setenv("GLIBC_TUNABLES", now, 1); else unsetenv("GLIBC_TUNABLES");
#else
  (void)argv;
#endif
}

int main(int argc, char** argv) {
  PinLibmVariants(argv);
  armtune::cluster::Init(&argc, &argv);
  if (!armtune::cluster::Root()) {
    g_rank_stderr = dup(2);
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
  }
  const int code = Main(argc, argv);
  armtune::cluster::Finalize();
  return code;
}
