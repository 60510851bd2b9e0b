// armtune export REPORT.json --format ros2_control|yaml [--out FILE]
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "cli/commands.h"
#include "common/error.h"
#include "report/export.h"
#include "runs/requests.h"

namespace armtune::cli {
namespace {

constexpr std::string_view kMarker = "# Written by armtune export";

// Writes `text` to `path` through a temporary file and a rename, so that a
// failed write leaves what was there. An existing file is replaced only if
// armtune export wrote it (its first line says so): nothing else the user
// has is overwritten.
void WriteExport(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::symlink_status(path, ec);
  if (fs::exists(status)) {
    if (!fs::is_regular_file(status))
      throw InputError(fmt::format("export --out {}: exists and is not a regular file; name a new file", path));
    std::ifstream in(path, std::ios::binary);
    std::string first(kMarker.size(), '\0');
    in.read(first.data(), static_cast<std::streamsize>(first.size()));
    if (!in || first != kMarker)
      throw InputError(fmt::format("export --out {}: the file exists and armtune export did not write it; it is left "
                                   "as it is (name a new file, or remove it yourself)",
                                   path));
  }
  // A temporary file of this run's own beside the target: a fresh name that
  // mkostemp creates with O_EXCL (so it never opens an existing file, nor
  // follows a symlink planted under that name), renamed over the target.
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string tmp = (dir / ("." + target.filename().string() + ".armtune-XXXXXX")).string();
  const int fd = mkostemp(tmp.data(), O_CLOEXEC);
  if (fd < 0)
    throw OutputError(fmt::format("export --out {}: cannot create a file in {} ({})", path, dir.string(), std::strerror(errno)));
  const mode_t mask = umask(0);
  umask(mask);
  bool ok = fchmod(fd, 0666 & ~mask) == 0;
  for (size_t done = 0; ok && done < text.size();) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<size_t>(n);
  }
  ok = (fsync(fd) == 0 || errno == EINVAL) && ok;
  ok = close(fd) == 0 && ok;
  if (!ok) {
    fs::remove(tmp, ec);
    throw OutputError(fmt::format("export --out {}: cannot write the file", path));
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw OutputError(fmt::format("export --out {}: cannot write the file ({})", path, ec.message()));
  }
}

}  // namespace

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
    WriteExport(o->out, text);
    std::cerr << "armtune: wrote " << o->out << "\n";
  });
}

}  // namespace armtune::cli
