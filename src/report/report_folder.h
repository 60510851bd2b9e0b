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
//
// The target is resolved once, symlinks and all (weakly_canonical): the lock,
// the staging folder and the swap all act on the real folder, so two aliases
// of one folder share one lock, and a symlinked --out stays a symlink to the
// new set.
//
// armtune replaces only what it wrote. Every set carries a manifest,
// ".armtune-output", listing the files of the set. An existing target is
// replaced only if it is empty, or if it holds a manifest and nothing that
// the manifest does not list; anything else (a folder of the user's, the
// current folder, a file added to a report folder) is an InputError before
// any work is done, and again at Commit if it appeared meanwhile.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "common/error.h"
#include "report/gnuplot.h"

namespace armtune {

class ReportFolder {
 public:
  // Creates the staging folder (and the target's parents); throws
  // OutputError naming the path if that is not possible, so a bad --out is
  // found before any long computation.
  explicit ReportFolder(std::filesystem::path target);
  ~ReportFolder();
  ReportFolder(const ReportFolder&) = delete;
  ReportFolder& operator=(const ReportFolder&) = delete;

  // The path as given (for messages); real_target() is what it resolves to.
  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& real_target() const { return real_; }
  const std::filesystem::path& staging() const { return staging_; }
  static constexpr const char* kManifest = ".armtune-output";

  // Writes one file of the set (a plain name, no folders).
  void Write(std::string_view name, std::string_view content);
  // Writes the script as <png stem>.gp and starts gnuplot on it, which
  // draws while the command goes on; WithFigureNotes and Commit wait for
  // every figure started. A missing or failing gnuplot is a warning. With
  // figures off (SetDrawFigures(false), the commands' --no-figures) only the
  // script and its data are written, and the report says so.
  void Figure(const GnuplotScript& script);
  static void SetDrawFigures(bool draw);
  // Complete once Commit or WithFigureNotes has run.
  const std::vector<std::string>& warnings() const { return warnings_; }
  // Markdown of a report that links its figures as ![alt](name.png): each
  // link to a figure that was not drawn becomes a note saying why. Waits for
  // the figures started so far.
  std::string WithFigureNotes(std::string markdown);

  // Swaps the staged set in. Throws OutputError on failure.
  void Commit();

 private:
  std::filesystem::path target_, real_, parent_, staging_;
  std::set<std::string> written_;  // file names of the set, for the manifest
  int lock_fd_ = -1;
  std::vector<std::string> warnings_;
  std::vector<std::pair<std::string, std::string>> missing_figures_;  // png, why
  std::vector<GnuplotRun> drawing_;                                   // started, not yet finished
  void FinishFigures();
  bool committed_ = false;
};

}  // namespace armtune
