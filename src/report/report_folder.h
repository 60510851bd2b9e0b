// ReportFolder: a command's output folder, written as one transaction.
//
// Every file goes into a fresh staging folder beside the target
// ("<parent>/.<name>.staging-<pid>"); Commit() swaps it in with one
// renameat2(RENAME_EXCHANGE) (or a rename when the target does not exist
// yet), then deletes the old set. A reader therefore sees the complete old
// set or the complete new set, never a mix. A folder that is never committed
// (an error, Ctrl-C) is removed by the destructor; staging folders left by a
// killed process are removed by the next run on the same target.
//
// One run at a time per target: the constructor takes an exclusive flock on
// "<parent>/.<name>.lock" (released when the process ends, however it ends)
// and a second run on the same target fails at once with an InputError
// naming the lock and the process that holds it.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "report/gnuplot.h"

namespace armtune {

// The output cannot be written (exit status 1, the message names the path).
class OutputError : public std::runtime_error {
 public:
  explicit OutputError(const std::string& what) : std::runtime_error(what) {}
};

class ReportFolder {
 public:
  // Creates the staging folder (and the target's parents); throws
  // OutputError naming the path if that is not possible, so a bad --out is
  // found before any long computation.
  explicit ReportFolder(std::filesystem::path target);
  ~ReportFolder();
  ReportFolder(const ReportFolder&) = delete;
  ReportFolder& operator=(const ReportFolder&) = delete;

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& staging() const { return staging_; }

  // Writes one file of the set (a plain name, no folders).
  void Write(std::string_view name, std::string_view content);
  // Writes the script as <png stem>.gp and runs gnuplot on it; a missing or
  // failing gnuplot is a warning.
  void Figure(const GnuplotScript& script);
  const std::vector<std::string>& warnings() const { return warnings_; }

  // Swaps the staged set in. Throws OutputError on failure.
  void Commit();

 private:
  std::filesystem::path target_, parent_, staging_;
  int lock_fd_ = -1;
  std::vector<std::string> warnings_;
  bool committed_ = false;
};

}  // namespace armtune
