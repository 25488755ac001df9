#pragma once
// Timing of training iterations (teacher + sampled rollout, backward, optimizer step) for
// `justask bench train`, without the logging and checkpoints of trainAgent.

#include "justask/train/trainer.h"

namespace justask::train {

struct TrainTiming {
  int iterations = 0;
  double secondsPerIteration = 0;  ///< mean wall time
  double meanDecoderSteps = 0;  ///< teacher + sampled steps per iteration
  std::vector<double> wallSeconds, cpuSeconds;  ///< each timed iteration's (CPU: the whole process's)
};

/// Runs `warmup` untimed and then `iterations` timed training iterations from a fresh model.
TrainTiming timeTrainingIterations(const TrainConfig& config, const TrainData& data, int warmup, int iterations);

}  // namespace justask::train
