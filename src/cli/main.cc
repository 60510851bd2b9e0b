// armtune: tune PID and PID-SMC gains for the paper's 2-DOF planar arm or any serial arm from URDF.
// Exit status: 0 ok, 2 bad input (flags, problem or gains files), 1 anything else.
// Under mpirun every rank runs this; rank 0 prints and writes (common/cluster.h).
#include <fcntl.h>
#include <unistd.h>

#include <iostream>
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
  armtune::cli::SetupSimulate(app);
  armtune::cli::SetupTune(app);
  armtune::cli::SetupVerify(app);
  armtune::cli::SetupCompare(app);
  armtune::cli::SetupExport(app);
#ifdef ARMTUNE_HAVE_PAGMO
  armtune::cli::SetupPareto(app);
#else
  if (argc > 1 && std::string_view(argv[1]) == "pareto") {
    std::cerr << "armtune: pareto: this armtune was built without pagmo (rebuild with -DARMTUNE_WITH_PAGMO=ON)\n";
    return 2;
  }
#endif
  bool known = false;
  for (const CLI::App* sub : app.get_subcommands({}))
    known = known || (argc > 1 && sub->get_name() == argv[1]);
  if (argc > 1 && argv[1][0] != '-' && !known) {
    std::cerr << "armtune: unknown command '" << argv[1] << "' (expected: simulate, tune, verify, compare, pareto, export)\nRun 'armtune --help' for usage.\n";
    return 2;
  }
  // Commands that run one simulation or write one file run on rank 0 alone.
  if (!armtune::cluster::Root() && argc > 1) {
    const std::string_view cmd = argv[1];
    if (cmd != "tune" && cmd != "compare" && cmd != "pareto") return 0;
  }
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

int main(int argc, char** argv) {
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
