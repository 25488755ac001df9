#include "justask/train/train_bench.h"

#include <time.h>

#include "justask/core/error.h"
#include "justask/core/timer.h"

namespace justask::train {

namespace {
double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}
}  // namespace

TrainTiming timeTrainingIterations(const TrainConfig& config, const TrainData& data, int warmup, int iterations) {
  if (data.train.empty()) throw InvalidArgument("bench train: no episodes");
  torch::manual_seed(config.seed);
  setUpTrainingProcess(config);
  agent::EnvDropModel model(config.model);
  model->train();
  torch::optim::RMSprop optim(model->parameters(), torch::optim::RMSpropOptions(config.learningRate));
  std::mt19937_64 rng(config.seed);
  TrainTiming t;
  Stopwatch clock;
  size_t next = 0;
  double steps = 0;
  for (int it = 0; it < warmup + iterations; ++it) {
    if (it == warmup) clock.reset();
    Stopwatch wall;
    const double cpu = processCpuSeconds();
    std::vector<const agent::EnvEpisode*> batch;
    for (int b = 0; b < config.batchSize; ++b) batch.push_back(&data.train[next++ % data.train.size()]);
    const auto step = trainIteration(model, optim, config, data.world, batch, rng);
    if (it >= warmup) {
      t.wallSeconds.push_back(wall.seconds());
      t.cpuSeconds.push_back(processCpuSeconds() - cpu);
      for (const auto* r : {&step.teacher, &step.sample}) {
        for (const auto& tr : r->trajectories) steps += double(tr.path.size());
      }
    }
  }
  t.iterations = iterations;
  t.secondsPerIteration = iterations > 0 ? clock.seconds() / iterations : 0;
  t.meanDecoderSteps = iterations > 0 ? steps / iterations / config.batchSize : 0;
  return t;
}

}  // namespace justask::train
