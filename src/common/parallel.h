// ParallelFor: fn(i) for i in [0, n) on `threads` threads, pulling indices
// from a shared counter. Callers store results by index, so the thread count
// changes only the wall time, never a result.
#pragma once

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace armtune {

template <class Fn>
void ParallelFor(long n, int threads, Fn fn) {
  std::atomic<long> next{0};
  auto work = [&] {
    for (long i; (i = next.fetch_add(1)) < n;) fn(i);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(1, threads); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
}

}  // namespace armtune
