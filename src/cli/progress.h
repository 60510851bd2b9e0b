// Progress of a long run on stderr: a live line when stderr is a terminal,
// a line per 10% of the budget otherwise. Thread-safe.
#pragma once

#include <atomic>
#include <chrono>
#include <limits>
#include <mutex>
#include <string>

#include "tune/optimizer.h"

namespace armtune::cli {

// Step k of n of a long phase: on a terminal one live line (ended at the
// last step), otherwise a line at the first step, every 10% and the last.
void PrintStepProgress(int k, int n, const std::string& line);

class TuneProgressPrinter final : public TuneProgress {
 public:
  TuneProgressPrinter(long budget, std::string what);
  void OnEvaluation(const Evaluation& ev) override;
  void Finish();

 private:
  void Print(bool final);
  long budget_;
  std::string what_;
  bool tty_;
  std::mutex mu_;
  long count_ = 0;
  double best_ = std::numeric_limits<double>::infinity();
  long next_line_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace armtune::cli
