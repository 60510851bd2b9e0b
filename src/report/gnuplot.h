// Figures: armtune writes a gnuplot script beside the CSV data it plots, then
// runs gnuplot (pngcairo) on it. The script is kept, so a user can restyle a
// figure without rerunning anything. Without gnuplot, data and script are
// still written and one warning is printed.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace armtune {

struct PlotSeries {
  std::string csv;    // file name inside the output folder (columns of TrajectoryRecorder)
  std::string title;  // legend entry
};

// A 2x2 figure in the layout of the paper's Figs. 2-5: error of q1 (a) and
// q2 (b), torque of joint 1 (c) and joint 2 (d), all series overlaid.
std::string ResponseFigureScript(const std::vector<PlotSeries>& series, const std::string& png,
                                 const std::string& title);

// Runs `gnuplot <script>` inside dir; the script must write "<png>.tmp",
// which is renamed to <png> on success. Returns false (and sets *warning)
// if gnuplot is missing or fails.
bool RunGnuplot(const std::filesystem::path& dir, const std::string& script, const std::string& png,
                std::string* warning);

}  // namespace armtune
