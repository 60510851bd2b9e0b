#include "report/report_folder.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include <fmt/format.h>

#include "common/error.h"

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
  const fs::path lock = parent / fmt::format(".{}.lock", name);
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) throw OutputError(fmt::format("cannot create the lock {}: {}", lock.string(), std::strerror(errno)));
  if (flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    char buf[32] = {};
    const ssize_t n = pread(lock_fd_, buf, sizeof buf - 1, 0);
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw InputError(fmt::format("{}: another armtune run{} is writing this output folder (lock {}); wait for it or "
                                 "choose another --out",
                                 target_.string(), n > 0 ? fmt::format(" (pid {})", std::string(buf, static_cast<size_t>(n))) : "",
                                 lock.string()));
  }
  const std::string pid = std::to_string(getpid());
  if (ftruncate(lock_fd_, 0) != 0 || pwrite(lock_fd_, pid.data(), pid.size(), 0) < 0) {
    // The pid is only for the message of a second run; the lock itself holds.
  }
  RemoveStale(parent, name);
  staging_ = parent / fmt::format(".{}.staging-{}", name, getpid());
  fs::remove_all(staging_, ec);
  fs::create_directory(staging_, ec);
  if (ec) throw OutputError(fmt::format("cannot write into {}: {}", parent.string(), ec.message()));
}

ReportFolder::~ReportFolder() {
  std::error_code ec;
  if (!committed_) fs::remove_all(staging_, ec);
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock; the file stays (see the header)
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
