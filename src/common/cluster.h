// The one place armtune runs across processes (MPI, SPEC section 12).
//
// A command runs the same code on every rank. Three things differ:
//   - inputs: a file is read on rank 0 and its bytes (or the error reading it
//     raised) are broadcast, so every rank parses the same text and fails, if
//     it fails, at the same point with the same message (ReadInputFile in
//     common/input_file.h, the only reader of inputs);
//   - batches: DistributedMap(n, threads, fn) gives index i to rank
//     i mod ranks, runs that rank's share on `threads` threads, and gathers
//     every result to every rank in index order, so what follows (the best
//     restart, the next generation, a summary) is computed from the same
//     vector everywhere, and no result depends on the rank or thread count;
//   - output: only rank 0 writes files and prints (RootOnly makes the report
//     folder there; Root() tells a command whether to print).
// Under one process (no mpirun, or a build without MPI) every call here is
// the plain local code: DistributedMap is ParallelFor, RootOnly makes the
// object. No code above common/ asks whether the job is distributed.
//
// A batch inside a batch (an epsilon-constraint point's own restarts) runs
// locally on the rank that owns the outer item. Only the main thread calls
// into MPI.
#pragma once

#include <atomic>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/error.h"
#include "common/parallel.h"
#include "common/wire.h"

namespace armtune::cluster {

// Joins the MPI job when started by mpirun (Open MPI's or any PMI launcher's
// environment), else stays a single process and never touches MPI. Call once,
// first thing in main; Finalize before returning.
void Init(int* argc, char*** argv);
void Finalize();
// Ends every rank of the job at once (an error that is not the same on every
// rank: a defect, or a failure of one machine), with `code`.
[[noreturn]] void Abort(int code);

// This rank goes on as a single process: no collective from here on (a
// command that runs on rank 0 alone, whose other ranks have ended). Size()
// is 1 afterwards, Rank() unchanged.
void Detach();

int Rank();
int Size();
inline bool Root() { return Rank() == 0; }
bool Distributed();  // Size() > 1 and not already inside a batch

// Bytes on the root, the same bytes on every rank (a collective).
std::string BroadcastBytes(const std::string& on_root);
// Every rank's bytes to every rank, in rank order (a collective). The views
// stay valid until the next call (one process: as long as `mine`).
std::vector<std::string_view> AllGatherBytes(const std::string& mine);

// Stopping early (Ctrl-C, or SIGUSR1 under mpirun, which forwards it to
// every rank). The flag a run reads is StopFlag(). In one process a signal
// sets it at once. Across ranks every decision must be the same, so a
// signal sets it at once only inside a batch (where each rank stops its own
// share); otherwise it waits for the next batch's gather, where the ranks
// exchange what they received and all set the flag together.
std::atomic<bool>* StopFlag();
void SignalStop() noexcept;  // async-signal-safe

// Message traffic of this process since Init (for the scaling model).
struct Traffic {
  long messages = 0;  // collectives entered
  long bytes = 0;     // bytes this rank sent and received
};
Traffic Counted();

namespace detail {
// How an error crosses ranks: its kind and its message.
struct Failure {
  int kind = 0;  // 0 none, 1 InputError, 2 anything else, 3 OutputError
  std::string what;
  template <class Ar>
  friend void Wire(Ar& ar, Failure& f) {
    ar(f.kind, f.what);
  }
};
Failure Capture(std::exception_ptr e);
bool StopSignalled();           // a stop signal arrived at this rank
void AgreeStop(bool any_rank);  // after a gather: the ranks' verdict
[[noreturn]] void Raise(const Failure& f);

// Marks the calling rank as inside a batch, for the batch's lifetime.
class InBatch {
 public:
  InBatch();
  ~InBatch();
  InBatch(const InBatch&) = delete;
  InBatch& operator=(const InBatch&) = delete;
};

// fn() on the root; its value, or the error it raised, on every rank (the
// input rule: common/input_file.cc).
template <class Fn>
auto OnRoot(Fn fn) -> decltype(fn()) {
  using T = decltype(fn());
  if (!Distributed()) return fn();
  std::string msg;
  if (Root()) {
    Failure f;
    std::optional<T> value;
    try {
      value.emplace(fn());
    } catch (...) {
      f = Capture(std::current_exception());
    }
    msg = wire::ToBytes(f);
    if (!f.kind) msg += wire::ToBytes(*value);
  }
  msg = BroadcastBytes(msg);
  wire::Reader r(msg.data(), msg.size());
  Failure f;
  r(f);
  if (f.kind) Raise(f);
  T value{};
  r(value);
  return value;
}
}  // namespace detail

// The output rule: make() on the root only, whose result it returns; nullptr
// on every other rank. An error make() raised is raised on every rank, so a
// bad output folder ends the whole job before any work.
template <class T, class Make>
std::unique_ptr<T> RootOnly(Make make) {
  std::unique_ptr<T> out;
  (void)detail::OnRoot([&] {
    out = make();
    return true;
  });
  return out;
}

// out[i] = fn(i) for i in [0, n), every rank's share gathered to every rank.
// If items throw, the error of the lowest index is raised on every rank
// (ParallelFor's rule), so even a failure does not depend on the rank count.
template <class T, class Fn>
std::vector<T> DistributedMap(long n, int threads, Fn fn) {
  std::vector<T> out(static_cast<size_t>(std::max(0L, n)));
  if (!Distributed()) {
    ParallelFor(n, threads, [&](long i) { out[static_cast<size_t>(i)] = fn(i); });
    return out;
  }
  const int rank = Rank(), size = Size();
  std::vector<long> mine;
  for (long i = rank; i < n; i += size) mine.push_back(i);
  std::vector<detail::Failure> failed(mine.size());
  {
    const detail::InBatch batch;
    ParallelFor(static_cast<long>(mine.size()), threads, [&](long k) {
      try {
        out[static_cast<size_t>(mine[static_cast<size_t>(k)])] = fn(mine[static_cast<size_t>(k)]);
      } catch (...) {
        failed[static_cast<size_t>(k)] = detail::Capture(std::current_exception());
      }
    });
  }
  wire::Writer w;
  w(detail::StopSignalled());
  for (size_t k = 0; k < mine.size(); ++k) {
    w(failed[k]);
    if (!failed[k].kind) w(out[static_cast<size_t>(mine[k])]);
  }
  const std::vector<std::string_view> all = AllGatherBytes(w.bytes());
  detail::Failure first;
  long first_at = n;
  bool stop = false;
  for (int r = 0; r < size; ++r) {
    wire::Reader rd(all[static_cast<size_t>(r)].data(), all[static_cast<size_t>(r)].size());
    bool stopped = false;
    rd(stopped);
    stop = stop || stopped;
    for (long i = r; i < n; i += size) {
      detail::Failure f;
      rd(f);
      if (f.kind) {
        if (i < first_at) first_at = i, first = f;
        continue;
      }
      rd(out[static_cast<size_t>(i)]);
    }
  }
  detail::AgreeStop(stop);
  if (first.kind) detail::Raise(first);
  return out;
}

// fn(0), fn(1), ... up to and including the first result for which done()
// holds (all n when none does). One process, or a single item: in order on
// the calling thread, nothing after that first one run. Across ranks: the
// items spread as by DistributedMap (one thread each), the vector then cut
// at the same point, so the result is the same either way.
// The same, where the process runs alone, by `alone()` instead of item by
// item: it must return what the loop above returns (items 0.. in order, up
// to and including the first done one), by whatever grouping of the work
// is faster on one process (the simulator's SIMD lanes).
template <class T, class Fn, class Done, class Alone>
std::vector<T> DistributedUntil(long n, Fn fn, Done done, Alone alone) {
  if (n <= 1 || !Distributed()) return alone();
  std::vector<T> out = DistributedMap<T>(n, 1, fn);
  for (size_t k = 0; k < out.size(); ++k)
    if (done(out[k])) {
      out.resize(k + 1);
      break;
    }
  return out;
}

template <class T, class Fn, class Done>
std::vector<T> DistributedUntil(long n, Fn fn, Done done) {
  std::vector<T> out;
  if (n <= 1 || !Distributed()) {
    out.reserve(static_cast<size_t>(std::max(0L, n)));
    for (long i = 0; i < n; ++i) {
      out.push_back(fn(i));
      if (done(out.back())) break;
    }
    return out;
  }
  out = DistributedMap<T>(n, 1, fn);
  for (size_t k = 0; k < out.size(); ++k)
    if (done(out[k])) {
      out.resize(k + 1);
      break;
    }
  return out;
}

}  // namespace armtune::cluster
