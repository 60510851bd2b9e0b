#include "report/report_folder.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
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
// A process that has ended: gone, or a zombie nobody reaped yet (under
// mpirun a killed job's ranks are re-parented, and a container's init may
// never reap them). A zombie holds no file and no lock.
bool Ended(long pid) {
  if (kill(static_cast<pid_t>(pid), 0) != 0) return errno == ESRCH;
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), {});
  const size_t close = stat.rfind(')');
  return close != std::string::npos && close + 2 < stat.size() && stat[close + 2] == 'Z';
}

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
      if (pid == static_cast<long>(getpid()) || Ended(pid))
        fs::remove_all(e.path(), ec);
    }
  }
}

// Why armtune may not replace `dir` (empty: it may). The folder must be
// empty, or hold a manifest of armtune's and nothing it does not list.
std::string WhyNotReplaceable(const fs::path& dir) {
  std::error_code ec;
  std::vector<std::string> entries;
  for (const auto& e : fs::directory_iterator(dir, ec)) entries.push_back(e.path().filename().string());
  if (ec) return fmt::format("cannot list it ({})", ec.message());
  if (entries.empty()) return {};
  std::set<std::string> listed;
  bool has_manifest = false;
  {
    std::ifstream in(dir / ReportFolder::kManifest);
    has_manifest = static_cast<bool>(in);
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#') listed.insert(line);
  }
  // The lock file a run into a subfolder left (".<sub>.lock", kept after
  // the run, see the header) is armtune's too once that subfolder is gone
  // and no run holds it (one still writing would also have its staging
  // folder beside it).
  auto stale_lock = [&](const std::string& n) {
    if (n.size() <= 6 || n[0] != '.' || !n.ends_with(".lock")) return false;
    const std::string sub = n.substr(1, n.size() - 6);
    if (std::any_of(entries.begin(), entries.end(), [&](const std::string& e) {
          return e == sub || e.starts_with("." + sub + ".staging-") || e.starts_with("." + sub + ".old-");
        }))
      return false;
    const int fd = ::open((dir / n).c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) return false;
    const bool free = flock(fd, LOCK_SH | LOCK_NB) == 0;
    ::close(fd);  // releases it
    return free;
  };
  std::vector<std::string> foreign;
  for (const std::string& n : entries)
    if (n != ReportFolder::kManifest && !listed.count(n) && !stale_lock(n)) foreign.push_back(n);
  if (foreign.empty()) return {};
  std::sort(foreign.begin(), foreign.end());
  const size_t shown = std::min<size_t>(foreign.size(), 5);
  const std::string names = fmt::format("{}{}", fmt::join(foreign.begin(), foreign.begin() + static_cast<long>(shown), ", "),
                                        foreign.size() > shown ? fmt::format(" and {} more", foreign.size() - shown) : "");
  return has_manifest ? fmt::format("it holds files that armtune did not write there ({})", names)
                      : fmt::format("it is not empty and armtune did not write it (no {}; it holds {})",
                                    ReportFolder::kManifest, names);
}

// Throws the InputError for a folder that WhyNotReplaceable refuses.
void RefuseForeign(const fs::path& real, const fs::path& given) {
  std::error_code ec;
  if (!fs::is_directory(real, ec)) return;
  if (const std::string why = WhyNotReplaceable(real); !why.empty())
    throw InputError(fmt::format("--out {}: armtune replaces the whole output folder, and will not replace this one: {}. "
                                 "Choose another --out (a new or empty folder), or remove that folder first",
                                 given.string(), why));
}
}  // namespace

ReportFolder::ReportFolder(fs::path target) : target_(std::move(target)) {
  std::error_code ec;
  if (target_.empty()) throw InputError("--out \"\": give a folder");
  // Resolve the path once: symlinks, "." and ".." included.
  real_ = fs::weakly_canonical(fs::absolute(target_, ec), ec);
  if (ec) throw OutputError(fmt::format("cannot resolve the output folder {}: {}", target_.string(), ec.message()));
  if (real_.filename().empty() || real_ == real_.root_path())
    throw InputError(fmt::format("--out {}: the file system's root cannot be an output folder", target_.string()));
  parent_ = real_.parent_path();
  const fs::path& parent = parent_;
  const std::string name = real_.filename().string();
  if (fs::is_symlink(fs::symlink_status(real_, ec)))
    throw InputError(fmt::format("--out {}: a symbolic link to a missing path; give a folder", target_.string()));
  fs::create_directories(parent, ec);
  if (ec) throw OutputError(fmt::format("cannot create the output folder {}: {}", parent.string(), ec.message()));
  if (fs::exists(real_, ec) && !fs::is_directory(real_, ec))
    throw OutputError(fmt::format("the output path {} exists and is not a folder", target_.string()));
  RefuseForeign(real_, target_);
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
  RefuseForeign(real_, target_);  // again under the lock
  RemoveStale(parent, name);
  staging_ = parent / fmt::format(".{}.staging-{}", name, getpid());
  fs::remove_all(staging_, ec);
  fs::create_directory(staging_, ec);
  if (ec) throw OutputError(fmt::format("cannot write into {}: {}", parent.string(), ec.message()));
  // The folder must be writable now, not after an hour of search.
  const fs::path probe = staging_ / kManifest;
  {
    std::ofstream out(probe, std::ios::binary);
    out << "#\n";
    if (!out) throw OutputError(fmt::format("cannot write into {}: {}", parent.string(), std::strerror(errno)));
  }
}

ReportFolder::~ReportFolder() {
  // An error or Ctrl-C before Commit: the figures being drawn are not wanted.
  for (const GnuplotRun& run : drawing_) {
    kill(static_cast<pid_t>(run.pid), SIGTERM);
    int status = 0;
    while (waitpid(static_cast<pid_t>(run.pid), &status, 0) < 0 && errno == EINTR) {
    }
  }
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
  written_.emplace(name);
}

namespace {
std::atomic<bool> g_draw_figures{true};
}  // namespace

void ReportFolder::SetDrawFigures(bool draw) { g_draw_figures.store(draw); }

void ReportFolder::Figure(const GnuplotScript& script) {
  const std::string& png = script.png();
  const std::string gp = png.substr(0, png.rfind('.')) + ".gp";
  Write(gp, script.Text());
  if (!g_draw_figures.load()) {
    missing_figures_.emplace_back(png, "figures were turned off (--no-figures)");
    return;
  }
  std::string w;
  GnuplotRun run;
  if (StartGnuplot(staging_, gp, png, &run, &w)) {
    drawing_.push_back(run);
  } else {
    warnings_.push_back(w);
    missing_figures_.emplace_back(png, w);
  }
}

void ReportFolder::FinishFigures() {
  for (const GnuplotRun& run : drawing_) {
    std::string w;
    if (FinishGnuplot(staging_, run, &w)) {
      written_.insert(run.png);
    } else {
      warnings_.push_back(w);
      missing_figures_.emplace_back(run.png, w);
    }
  }
  drawing_.clear();
}

std::string ReportFolder::WithFigureNotes(std::string md) {
  FinishFigures();
  for (const auto& [png, why] : missing_figures_) {
    const std::string tail = "](" + png + ")";
    for (size_t at = md.find(tail); at != std::string::npos; at = md.find(tail)) {
      const size_t open = md.rfind("![", at);
      if (open == std::string::npos) break;
      const std::string alt = md.substr(open + 2, at - open - 2);
      const std::string note = fmt::format("*(figure \"{}\" was not drawn: {}; its data and script {} are in this folder)*",
                                           alt, why, png.substr(0, png.rfind('.')) + ".gp");
      md.replace(open, at + tail.size() - open, note);
    }
  }
  return md;
}

void ReportFolder::Commit() {
  FinishFigures();
  std::error_code ec;
  {
    std::string manifest =
        "# armtune wrote this folder: these files. The next armtune run with this folder as --out replaces it,\n"
        "# and refuses to if the folder holds anything not listed here.\n";
    for (const std::string& n : written_) manifest += n + "\n";
    std::ofstream out(staging_ / kManifest, std::ios::binary | std::ios::trunc);
    out << manifest;
    out.close();
    if (!out) throw OutputError(fmt::format("cannot write {}", (target_ / kManifest).string()));
  }
  if (fs::exists(real_, ec)) {
    RefuseForeign(real_, target_);  // a file may have been added during the run
    if (renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, real_.c_str(), RENAME_EXCHANGE) != 0) {
      // No atomic exchange on this file system: move the old set aside first.
      const fs::path old = parent_ / fmt::format(".{}.old-{}", real_.filename().string(), getpid());
      fs::rename(real_, old, ec);
      if (!ec) fs::rename(staging_, real_, ec);
      if (ec) throw OutputError(fmt::format("cannot replace {}: {}", target_.string(), ec.message()));
      fs::remove_all(old, ec);
      committed_ = true;
      return;
    }
    fs::remove_all(staging_, ec);  // now holds the old set
  } else {
    fs::rename(staging_, real_, ec);
    if (ec) throw OutputError(fmt::format("cannot create {}: {}", target_.string(), ec.message()));
  }
  committed_ = true;
}

}  // namespace armtune
