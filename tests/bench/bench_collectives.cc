// The distribution layer's collectives, timed under mpirun: what one
// AllGatherBytes (the gather of every batch) and one BroadcastBytes (every
// input file) cost for a given message size, the figures behind the scaling
// model in docs/cluster.md.
//
//   mpirun -np 2 build/tests/armtune_bench_collectives
//
// Each size runs 25 rounds of 40 calls; rank 0 prints the median per call.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "common/cluster.h"

int main(int argc, char** argv) {
  namespace cluster = armtune::cluster;
  cluster::Init(&argc, &argv);
  if (cluster::Root())
    std::printf("ranks %d\n%-12s %16s %16s\n", cluster::Size(), "bytes/rank", "allgather [us]", "broadcast [us]");
  for (const size_t bytes : {size_t{0}, size_t{256}, size_t{4096}, size_t{65536}, size_t{1} << 20}) {
    const std::string mine(bytes, static_cast<char>('a' + cluster::Rank()));
    std::vector<double> gather, bcast;
    for (int round = 0; round < 25; ++round) {
      auto t0 = std::chrono::steady_clock::now();
      size_t got = 0;
      for (int i = 0; i < 40; ++i) got += cluster::AllGatherBytes(mine).size();
      gather.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / 40);
      t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < 40; ++i) got += cluster::BroadcastBytes(mine).size();
      bcast.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / 40);
      if (got == 0) std::printf("%s", "");
    }
    std::sort(gather.begin(), gather.end());
    std::sort(bcast.begin(), bcast.end());
    if (cluster::Root()) std::printf("%-12zu %16.2f %16.2f\n", bytes, gather[gather.size() / 2], bcast[bcast.size() / 2]);
  }
  cluster::Finalize();
  return 0;
}
