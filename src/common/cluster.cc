#include "common/cluster.h"

#include <atomic>
#include <cstdlib>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <thread>

#ifdef ARMTUNE_HAVE_MPI
#include <mpi.h>
#endif

namespace armtune::cluster {
namespace {
int g_rank = 0;
int g_size = 1;
[[maybe_unused]] bool g_mpi = false;  // MPI_Init was called
std::atomic<int> g_batch{0};    // > 0 while this rank runs its share of a batch
std::thread::id g_main;         // the thread that called Init: the only one that calls MPI
Traffic g_traffic;
std::atomic<bool> g_stop_signalled{false};  // a signal arrived here
std::atomic<bool> g_stop{false};            // what the run reads

// Started by a launcher: Open MPI's mpirun, or a PMI/PMIx one (Slurm's srun).
bool Launched() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

#ifdef ARMTUNE_HAVE_MPI
// A message above 2 GiB would need MPI's large-count calls; armtune's
// largest (a problem file, a URDF, a batch of metrics) is far below.
int Count(size_t n) {
  if (n > static_cast<size_t>(std::numeric_limits<int>::max())) throw std::logic_error("cluster: a message above 2 GiB");
  return static_cast<int>(n);
}
#endif
}  // namespace

void Init(int* argc, char*** argv) {
  g_main = std::this_thread::get_id();
#ifdef ARMTUNE_HAVE_MPI
  if (!Launched()) return;
  int provided = 0;
  // Worker threads never call MPI; only the main thread does.
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  g_mpi = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  // A failed call ends the job (the default), rather than returning a code
  // no caller could act on differently.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_ARE_FATAL);
#else
  (void)argc;
  (void)argv;
  if (Launched() && std::getenv("OMPI_COMM_WORLD_RANK") && std::string(std::getenv("OMPI_COMM_WORLD_SIZE")) != "1") {
    // Every rank would run the whole job alone and write the same files.
    if (std::string(std::getenv("OMPI_COMM_WORLD_RANK")) == "0")
      std::fprintf(stderr, "armtune: this armtune was built without MPI (rebuild with -DARMTUNE_WITH_MPI=ON) and "
                         "cannot run under mpirun with more than one process\n");
    std::exit(2);
  }
#endif
}

void Finalize() {
#ifdef ARMTUNE_HAVE_MPI
  if (g_mpi) MPI_Finalize();
  g_mpi = false;
#endif
}

void Abort(int code) {
#ifdef ARMTUNE_HAVE_MPI
  if (g_mpi) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

void Detach() { g_size = 1; }

int Rank() { return g_rank; }
int Size() { return g_size; }
bool Distributed() {
  if (g_size == 1 || g_batch.load() > 0) return false;
  // A batch started from a worker thread outside a batch would make that
  // thread call MPI while the main thread may be in another collective.
  if (std::this_thread::get_id() != g_main) throw std::logic_error("cluster: a batch started from a worker thread");
  return true;
}
Traffic Counted() { return g_traffic; }

std::atomic<bool>* StopFlag() { return &g_stop; }
void SignalStop() noexcept {
  g_stop_signalled.store(true);
  if (g_size == 1 || g_batch.load() > 0) g_stop.store(true);
}

std::string BroadcastBytes(const std::string& on_root) {
#ifdef ARMTUNE_HAVE_MPI
  if (g_mpi && g_size > 1) {
    unsigned long long n = on_root.size();
    MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
    std::string out = g_rank == 0 ? on_root : std::string(static_cast<size_t>(n), '\0');
    MPI_Bcast(out.data(), Count(out.size()), MPI_CHAR, 0, MPI_COMM_WORLD);
    g_traffic.messages += 2;
    g_traffic.bytes += static_cast<long>(sizeof n + out.size());
    return out;
  }
#endif
  return on_root;
}

std::vector<std::string_view> AllGatherBytes(const std::string& mine) {
#ifdef ARMTUNE_HAVE_MPI
  if (g_mpi && g_size > 1) {
    const int size = g_size;
    const int count = Count(mine.size());
    std::vector<int> counts(static_cast<size_t>(size)), offsets(static_cast<size_t>(size));
    MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
    size_t total = 0;
    for (int r = 0; r < size; ++r) {
      offsets[static_cast<size_t>(r)] = Count(total);
      total += static_cast<size_t>(counts[static_cast<size_t>(r)]);
    }
    // One receive buffer for the whole run, and views into it rather than
    // copies: fresh large buffers are fresh pages (glibc maps and unmaps
    // them) on every call, which Open MPI's transports pay for. Measured with
    // armtune_bench_collectives, 2 ranks x 1 MiB: 17.7 ms per call with
    // fresh buffers, 0.2 ms like this.
    static std::string all;
    if (all.size() < total) all.resize(total);
    MPI_Allgatherv(mine.data(), count, MPI_CHAR, all.data(), counts.data(), offsets.data(), MPI_CHAR, MPI_COMM_WORLD);
    std::vector<std::string_view> out;
    for (int r = 0; r < size; ++r)
      out.emplace_back(all.data() + offsets[static_cast<size_t>(r)], static_cast<size_t>(counts[static_cast<size_t>(r)]));
    g_traffic.messages += 2;
    g_traffic.bytes += static_cast<long>(sizeof(int) * static_cast<size_t>(size + 1) + mine.size() + total);
    return out;
  }
#endif
  return {std::string_view(mine)};
}

namespace detail {
Failure Capture(std::exception_ptr e) {
  try {
    std::rethrow_exception(e);
  } catch (const InputError& x) {
    return {1, x.what()};
  } catch (const OutputError& x) {
    return {3, x.what()};
  } catch (const std::exception& x) {
    return {2, x.what()};
  } catch (...) {
    return {2, "an unknown exception"};
  }
}

void Raise(const Failure& f) {
  if (f.kind == 1) throw InputError(f.what);
  if (f.kind == 3) throw OutputError(f.what);
  throw std::runtime_error(f.what);
}

bool StopSignalled() { return g_stop_signalled.load(); }
void AgreeStop(bool any_rank) {
  if (any_rank) g_stop.store(true);
}

// A signal that came between two batches acts as soon as this rank enters
// the next one, as one that comes inside a batch does: else a batch that
// starts right after it (a robust validation's 1000 plants) would run to its
// end before the ranks exchange the stop at its gather.
InBatch::InBatch() {
  ++g_batch;
  if (g_stop_signalled.load()) g_stop.store(true);
}
InBatch::~InBatch() { --g_batch; }
}  // namespace detail

}  // namespace armtune::cluster
