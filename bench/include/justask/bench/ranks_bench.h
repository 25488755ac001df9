#pragma once
// `justask bench ranks`: the scaling figures of docs/SCALING.md: viewpoints/s of the sharded
// `features` and seconds per iteration of data-parallel `agent train` with 1, 2, ... ranks
// (`mpirun -np N` of this program on a generated procedural dataset), each beside one rank's
// figure as a ratio, and whether the sharded store has one process's bytes.

#include <cstdint>
#include <string>
#include <vector>

#include "justask/core/bench_table.h"

namespace justask::bench {

struct RanksBenchOptions {
  std::vector<int> ranks = {1, 2};  ///< rank counts to time (1 = one process, without mpirun)
  std::string program;              ///< the justask to launch; "" = this program
  std::string dataset;              ///< "" = 6 generated procedural houses (seed 9)
  int width = 640, height = 480;    ///< feature views
  int batch = 32, hidden = 512;     ///< agent training
  int iterations = 25, warmup = 5;  ///< training iterations timed after the warm-up ones
  int cores = 0;                    ///< threads shared by a machine's ranks (0 = this machine's cores)
};

BenchReport runRanksBench(const RanksBenchOptions& options);

}  // namespace justask::bench
