#include <iostream>
#include <memory>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "common/parallel.h"
#include "report/excite_report.h"
#include "runs/requests.h"

namespace armtune::cli {
namespace {

struct ExciteOptions {
  ProblemArgs problem;
  std::string out;
  int threads = 0;
};

void Run(const ExciteOptions& o) {
  const ProblemSpec spec = LoadProblem(o.problem);
  const ident::Excitation e = RunExcite(spec, o.threads);
  ReportFolder out(o.out.empty() ? DefaultOutDir(spec, "excite") : std::filesystem::path(o.out));
  WriteExciteReport(out, spec, e);
  out.Commit();
  PrintWarnings(out);
  std::cout << ExcitationSummary(spec, e);
  std::cerr << "armtune: wrote " << out.target().string() << "/\n";
}

}  // namespace

void SetupExcite(CLI::App& app) {
  auto o = std::make_shared<ExciteOptions>();
  CLI::App* cmd = app.add_subcommand("excite", "Write an exciting trajectory for identification ([excitation])");
  AddProblemOptions(cmd, &o->problem);
  AddFigureOption(cmd);
  cmd->add_option("--out", o->out, "Output folder (default results/<problem>/excite)");
  cmd->add_option("--threads", o->threads, "Threads (default: all cores)")->check(InRange(1, kMaxThreads));
  cmd->callback([o] { Run(*o); });
}

}  // namespace armtune::cli
