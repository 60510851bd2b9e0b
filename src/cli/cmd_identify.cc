#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "cli/cli_common.h"
#include "cli/commands.h"
#include "common/parallel.h"
#include "report/identify_report.h"
#include "runs/requests.h"
#include "tune/versions.h"

namespace armtune::cli {
namespace {

struct IdentifyOptions {
  ProblemArgs problem;
  IdentifyRequest request;
  std::string out;
};

void Run(const IdentifyOptions& o) {
  const ProblemSpec spec = LoadProblem(o.problem);
  const ident::Identification id = RunIdentify(spec, o.request);
  ReportFolder out(o.out.empty() ? DefaultOutDir(spec, "identify") : std::filesystem::path(o.out));
  WriteIdentifyReport(out, spec, id, LibraryVersions());
  out.Commit();
  PrintWarnings(out);
  std::cout << IdentifySummary(spec, id);
  std::cerr << "armtune: wrote " << out.target().string() << "/\n";
}

}  // namespace

void SetupIdentify(CLI::App& app) {
  auto o = std::make_shared<IdentifyOptions>();
  CLI::App* cmd = app.add_subcommand("identify", "Identify the arm's dynamic parameters from a log of q and tau");
  AddProblemOptions(cmd, &o->problem);
  AddFigureOption(cmd);
  cmd->add_option("--log", o->request.log,
                  "The log: a CSV (t, q1..qN, tau1..tauN [, dq1..dqN], or q_<joint> ...), a ROS 2 bag folder "
                  "(sqlite3) or a ROS 1 .bag")
      ->required();
  cmd->add_option("--validate", o->request.validate,
                  "A second log to validate on (default: the last [identify] validation_fraction of --log)");
  cmd->add_option("--topic", o->request.topic, "A bag's sensor_msgs/JointState topic")->capture_default_str();
  cmd->add_option("--threads", o->request.threads, "Threads (default: [identify] threads, else all cores)")
      ->check(InRange(1, kMaxThreads));
  cmd->add_option("--out", o->out, "Output folder (default results/<problem>/identify)");
  cmd->callback([o] { Run(*o); });
}

}  // namespace armtune::cli
