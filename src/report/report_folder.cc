#include "report/report_folder.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include <fmt/format.h>

namespace armtune {
namespace fs = std::filesystem;

namespace {
// Removes "<parent>/.<name>.staging-<pid>" and ".<name>.old-<pid>" folders
// whose process is gone.
void RemoveStale(const fs::path& parent, const std::string& name) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string n = e.path().filename().string();
    for (const std::string& prefix : {"." + name + ".staging-", "." + name + ".old-"}) {
      if (n.rfind(prefix, 0) != 0) continue;
      const std::string pid_text = n.substr(prefix.size());
      char* end = nullptr;
      const long pid = std::strtol(pid_text.c_str(), &end, 10);
      if (pid_text.empty() || *end != '\0') continue;
      if (pid == static_cast<long>(getpid()) || (kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH))
        fs::remove_all(e.path(), ec);
    }
  }
}
}  // namespace

ReportFolder::ReportFolder(fs::path target) : target_(std::move(target)) {
  if (target_.filename().empty()) target_ = target_.parent_path();
  parent_ = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
  const fs::path& parent = parent_;
  const std::string name = target_.filename().string();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw OutputError(fmt::format("cannot create the output folder {}: {}", parent.string(), ec.message()));
  if (fs::exists(target_, ec) && !fs::is_directory(target_, ec))
    throw OutputError(fmt::format("the output path {} exists and is not a folder", target_.string()));
  RemoveStale(parent, name);
  staging_ = parent / fmt::format(".{}.staging-{}", name, getpid());
  fs::remove_all(staging_, ec);
  fs::create_directory(staging_, ec);
  if (ec) throw OutputError(fmt::format("cannot write into {}: {}", parent.string(), ec.message()));
}

ReportFolder::~ReportFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void ReportFolder::Write(std::string_view name, std::string_view content) {
  const fs::path p = staging_ / std::string(name);
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  out.close();
  if (!out) throw OutputError(fmt::format("cannot write {}", (target_ / std::string(name)).string()));
}

void ReportFolder::Figure(const GnuplotScript& script) {
  const std::string& png = script.png();
  const std::string gp = png.substr(0, png.rfind('.')) + ".gp";
  Write(gp, script.Text());
  std::string w;
  if (!RunGnuplot(staging_, gp, png, &w)) warnings_.push_back(w);
}

void ReportFolder::Commit() {
  std::error_code ec;
  if (fs::exists(target_, ec)) {
    if (renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
      // No atomic exchange on this file system: move the old set aside first.
      const fs::path old = parent_ / fmt::format(".{}.old-{}", target_.filename().string(), getpid());
      fs::rename(target_, old, ec);
      if (!ec) fs::rename(staging_, target_, ec);
      if (ec) throw OutputError(fmt::format("cannot replace {}: {}", target_.string(), ec.message()));
      fs::remove_all(old, ec);
      committed_ = true;
      return;
    }
    fs::remove_all(staging_, ec);  // now holds the old set
  } else {
    fs::rename(staging_, target_, ec);
    if (ec) throw OutputError(fmt::format("cannot create {}: {}", target_.string(), ec.message()));
  }
  committed_ = true;
}

}  // namespace armtune
