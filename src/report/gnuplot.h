// Figures: armtune writes a gnuplot script beside the CSV data it plots, then
// runs gnuplot (pngcairo) on it. The script is kept, so a user can restyle a
// figure without rerunning anything. Without gnuplot, data and script are
// still written and one warning is printed.
//
// Every string a script embeds (titles, labels, legend entries, file names)
// goes through GnuplotScript::Str, which writes it as a gnuplot single-quoted
// string: the one form in which gnuplot substitutes nothing (no `command`,
// no @macro, no escapes). The terminal is `noenhanced`, so no character of a
// problem's name is markup either, and gnuplot is started without a shell.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "cost/metrics.h"

namespace armtune {

class GnuplotScript {
 public:
  // A script that draws `png` (written as "<png>.tmp" and renamed by
  // RunGnuplot) at width x height pixels, reading comma-separated data.
  GnuplotScript(const std::string& png, int width, int height);

  // A gnuplot string literal of s that gnuplot takes literally: '...' with
  // ' doubled and control characters (a line break would end the command)
  // written as spaces.
  static std::string Str(std::string_view s);

  // Appends gnuplot code; user text in it must come from Str().
  GnuplotScript& operator<<(std::string_view code) {
    text_ += code;
    return *this;
  }
  // The whole script, closed with `set output`.
  std::string Text() const { return text_ + "set output\n"; }
  const std::string& png() const { return png_; }

 private:
  std::string png_;
  std::string text_;
};

struct PlotSeries {
  std::string csv;    // file name inside the output folder (columns of TrajectoryRecorder)
  std::string title;  // legend entry
};

// A 2x2 figure in the layout of the paper's Figs. 2-5: error of q1 (a) and
// q2 (b), torque of joint 1 (c) and joint 2 (d), all series overlaid.
// tracking: a reference trajectory was followed; the figure then shows q next to
// q_d (from the first series), the tracking errors and the torques. For an
// arm of N != 2 joints: one row of panels per joint.
GnuplotScript ResponseFigure(const std::vector<PlotSeries>& series, const std::string& png, const std::string& title,
                             bool tracking = false, int joints = 2);

// Box plots of ISE, settling time, peak torque and chattering TV, one box per
// group: `csv` has the columns group (0-based), ise, settling_time,
// peak_torque, chattering_tv (see BoxPlotRows). has_final = false (a sine
// reference, nothing to settle to): rms_error in place of settling time.
GnuplotScript BoxPlotFigure(const std::string& png, const std::string& csv, const std::vector<std::string>& groups,
                            const std::string& title, bool has_final = true);
// The header and rows of such a csv.
std::string BoxPlotHeader(bool has_final = true);
std::string BoxPlotRow(size_t group, const Metrics& m);

// `gnuplot <script>` inside dir, started by StartGnuplot and finished by
// FinishGnuplot, so that a command's figures draw while it goes on (and
// side by side with each other). The script must write "<png>.tmp", which
// FinishGnuplot renames to <png> on success. Both return false (and set
// *warning) if gnuplot is missing or fails.
struct GnuplotRun {
  std::string script, png;
  int pid = -1;
};
bool StartGnuplot(const std::filesystem::path& dir, const std::string& script, const std::string& png,
                  GnuplotRun* run, std::string* warning);
bool FinishGnuplot(const std::filesystem::path& dir, const GnuplotRun& run, std::string* warning);

}  // namespace armtune
