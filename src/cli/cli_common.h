// Pieces every subcommand shares: choosing the problem (--set N | --problem
// FILE), the default output folder, reading JSON files given on the command line.
#pragma once

#include <atomic>
#include <filesystem>
#include <string>
#include <vector>
#include <string_view>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "io/json_file.h"
#include "problem/problem_file.h"
#include "report/report_folder.h"
#include "runs/requests.h"

namespace armtune::cli {

struct ProblemArgs {
  int set = 0;          // --set N  -> problems/setN.toml
  std::string problem;  // --problem FILE
};

void AddProblemOptions(CLI::App* cmd, ProblemArgs* args);

// "a,b,c" as {"a", "b", "c"} (a flag's comma-separated list).
std::vector<std::string> SplitList(const std::string& text);

// --no-figures: write each figure's gnuplot script and data but do not draw it
// (scripted runs; the report notes the figures it does not show).
void AddFigureOption(CLI::App* cmd);

// A flag's value must be a finite number in [lo, hi]; the message prints
// both bounds readably (never DBL_MAX) and refuses nan and inf.
CLI::Validator InRange(double lo, double hi);

// --set N looks for problems/setN.toml in the working directory first, then
// in the source tree armtune was built from. Throws InputError naming the flag.
ProblemSpec LoadProblem(const ProblemArgs& args);

// DefaultOutDir and TuneFolder (runs/requests.h) name the default output folders.



// "armtune: warning: ..." on stderr for each warning of the folder (e.g. no gnuplot).
void PrintWarnings(const ReportFolder& out);

// Ctrl-C: the first SIGINT sets the returned flag, which long commands poll
// to stop cleanly; a second one ends the process at once (exit 130).
const std::atomic<bool>* CatchInterrupt();
bool Interrupted();

}  // namespace armtune::cli
