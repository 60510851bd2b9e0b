// armtune export REPORT.json --format ros2_control|yaml [--out FILE]
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "cli/commands.h"
#include "common/error.h"
#include "report/export.h"
#include "runs/requests.h"

namespace armtune::cli {

void SetupExport(CLI::App& app) {
  struct Options {
    std::string report, format, out;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("export", "Write a tuning report's gains for another tool (ros2_control, YAML)");
  cmd->add_option("report", o->report, "report.json written by armtune tune")->required();
  cmd->add_option("--format", o->format,
                  "ros2_control: a pid_controller parameter file (joint law, PID, sampled mode only); yaml: armtune's "
                  "own YAML of any tuned gains")
      ->required();
  cmd->add_option("--out", o->out, "file to write (default: standard output)");
  cmd->callback([o] {
    const ExportFormat format = ParseExportFormat(o->format);
    const std::string text = RunExport(o->report, format);
    if (o->out.empty()) {
      std::cout << text << std::flush;
      if (!std::cout) throw OutputError("export: cannot write to standard output");
      return;
    }
    WriteExportFile(o->out, text, "export --out");
    std::cerr << "armtune: wrote " << o->out << "\n";
  });
}

}  // namespace armtune::cli
