#pragma once
// Shared flags of the agent commands: the world's files (train/world.h) and the training
// config overrides.

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

#include "justask/train/trainer.h"
#include "justask/train/world.h"

namespace justask::app {

using train::World;
using train::WorldOptions;

/// `pixels`: also the end-to-end options (--pixels, --cnn, --image-size).
void addWorldOptions(CLI::App* cmd, WorldOptions& o, bool pixels = true);

/// Training flags that override the JSON config when given.
struct TrainOverrides {
  std::string policy;
  int iterations = -1, batchSize = -1, evalEvery = -1, evalEpisodes = -1, threads = -1, hidden = -1;
  double askReward = -1e300, maxMinutes = -1, mlWeight = -1, noise = -1;
  bool fineTuneCnn = false;
  long long seed = -1;
};
void addTrainOverrides(CLI::App* cmd, TrainOverrides& o);
train::TrainConfig applyOverrides(train::TrainConfig c, const TrainOverrides& o);

}  // namespace justask::app
