// ParallelFor: fn(i) for i in [0, n) on `threads` threads, pulling indices
// from a shared counter. Callers store results by index, so the thread count
// changes only the wall time, never a result. If tasks throw, every task
// still runs and the exception of the lowest index is rethrown after the
// join, so even the error reported does not depend on the thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace armtune {

// The most threads any command starts (--threads, [tuning|compare|pareto] threads).
inline constexpr int kMaxThreads = 1024;

// The thread count a run uses: the flag (or argument) if > 0, else the
// problem file's key if > 0, else every core.
inline int ResolveThreads(int flag, int from_file) {
  if (flag > 0) return flag;
  if (from_file > 0) return from_file;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

template <class Fn>
void ParallelFor(long n, int threads, Fn fn) {
  std::atomic<long> next{0};
  std::mutex mu;
  long failed_at = n;
  std::exception_ptr failure;
  auto work = [&] {
    for (long i; (i = next.fetch_add(1)) < n;) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (i < failed_at) failed_at = i, failure = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min<long>(std::max(1, threads), std::max(1L, n)); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace armtune
