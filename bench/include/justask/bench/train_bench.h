#pragma once
// `justask bench train`: training iterations/s (teacher + sampled rollout, backward, RMSprop
// step; batch 64, EnvDrop sizes) and peak memory with 2048-d, 512-d and blind inputs, on the
// episodes of the training scans with random features for all their viewpoints (a float32
// HDF5 store, memory-mapped as training reads real ones; or held in memory). Each input size
// runs in its own process so that its peak memory is its own.

#include <string>
#include <vector>

#include "justask/core/bench_table.h"

namespace justask::bench {

struct TrainBenchOptions {
  std::string graphs;    ///< connectivity folder
  std::string vocab;     ///< train_vocab.txt
  std::string tasks;     ///< R2R task file whose episodes are trained on
  std::string self;      ///< the justask binary (runs one input size per process)
  std::vector<int> dims{2048, 512, 0};
  int scans = 61;        ///< the episodes of this many scans (random features for their viewpoints)
  bool mapped = true;    ///< features from a float32 HDF5 store (memory-mapped) rather than held
  int batch = 64;
  int warmup = 1;
  int iterations = 4;
  int threads = 1;
  uint64_t seed = 1;
};

/// One input size in this process.
struct TrainBenchRow {
  int dim = 0;
  double secondsPerIteration = 0;  ///< median wall time
  double minSeconds = 0, maxSeconds = 0;  ///< range of the timed iterations' wall times
  double cpuSecondsPerIteration = 0;      ///< median CPU time of the process
  double peakAnonMiB = 0;  ///< peak of the process's anonymous memory (not the mapped store's pages)
  double decoderSteps = 0;   ///< per episode and iteration, teacher + sampled
  double peakMiB = 0;        ///< the process's peak resident memory
  double featureMiB = 0;     ///< of which the random feature store
  double trainingMiB = 0;    ///< peak minus the resident memory before the model was built
};
TrainBenchRow runTrainBenchOne(const TrainBenchOptions& options, int dim);

/// Every input size, each in a child process (`self bench train --only D ...`).
BenchReport runTrainBench(const TrainBenchOptions& options);

/// The line a child prints and the parent parses.
std::string formatRow(const TrainBenchRow& r);
TrainBenchRow parseRow(const std::string& line);

}  // namespace justask::bench
