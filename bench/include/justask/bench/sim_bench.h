#pragma once
// `justask bench sim`: simulator steps/s, candidate-view queries/s, graph loading time.

#include <string>

#include "justask/core/bench_table.h"

namespace justask::bench {

struct SimBenchOptions {
  std::string graphs;     ///< connectivity folder (with scans.txt)
  double seconds = 1.0;   ///< measuring time per figure, seconds
  uint64_t seed = 1;
};

/// Runs the simulator benchmark on one thread (graph loading uses all cores).
BenchReport runSimBench(const SimBenchOptions& options);

}  // namespace justask::bench
