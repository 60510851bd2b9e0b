#include "cli/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

namespace armtune::cli {

void PrintStepProgress(int k, int n, const std::string& line) {
  static const bool tty = isatty(STDERR_FILENO) == 1;
  static std::mutex mu;  // callers may report from worker threads
  const std::lock_guard<std::mutex> lock(mu);
  if (tty)
    std::fprintf(stderr, "\r%s\033[K%s", line.c_str(), k == n ? "\n" : "");
  else if (k == 1 || k % std::max(1, n / 10) == 0 || k == n)
    std::fprintf(stderr, "armtune: %s\n", line.c_str());
  std::fflush(stderr);
}

TuneProgressPrinter::TuneProgressPrinter(long budget, std::string what)
    : budget_(std::max(1L, budget)), what_(std::move(what)), tty_(isatty(STDERR_FILENO) == 1),
      next_line_(std::max(1L, budget / 10)), start_(std::chrono::steady_clock::now()), last_(start_) {}

void TuneProgressPrinter::OnEvaluation(const Evaluation& ev) {
  std::lock_guard<std::mutex> lock(mu_);
  ++count_;
  if (ev.feasible && ev.cost < best_) best_ = ev.cost;
  const auto now = std::chrono::steady_clock::now();
  if (tty_ && now - last_ > std::chrono::milliseconds(150)) {
    last_ = now;
    Print(false);
  } else if (!tty_ && count_ >= next_line_) {
    next_line_ += std::max(1L, budget_ / 10);
    Print(false);
  }
}

void TuneProgressPrinter::Print(bool final) {
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frac = std::min(1.0, static_cast<double>(count_) / static_cast<double>(budget_));
  const std::string best = std::isfinite(best_) ? fmt::format("{:.5f}", best_) : std::string("none yet");
  const std::string text = fmt::format("{}: {} evals, {:.0f} evals/s, best feasible cost {}, {:.1f} s", what_, count_,
                                       t > 0 ? static_cast<double>(count_) / t : 0.0, best, t);
  if (tty_) {
    const int width = 24, filled = static_cast<int>(frac * width);
    std::fprintf(stderr, "\r[%s%s] %s\033[K%s", std::string(filled, '#').c_str(),
                 std::string(width - filled, ' ').c_str(), text.c_str(), final ? "\n" : "");
  } else {
    std::fprintf(stderr, "armtune: %s\n", text.c_str());
  }
  std::fflush(stderr);
}

void TuneProgressPrinter::Finish() {
  std::lock_guard<std::mutex> lock(mu_);
  Print(true);
}

}  // namespace armtune::cli
