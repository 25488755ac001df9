#pragma once
// Shared flags of the agent commands: the world's files (train/world.h) and the training
// config overrides.

#include <CLI/CLI.hpp>

#include <limits>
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
/// Flags over the train config. Unset values are sentinels no user types, so that every
/// value given (-1 included) reaches TrainConfig::fromJson and its range checks.
struct TrainOverrides {
  static constexpr int kUnset = std::numeric_limits<int>::min();
  static constexpr double kUnsetNumber = -std::numeric_limits<double>::infinity();
  std::string policy;
  int iterations = kUnset, batchSize = kUnset, evalEvery = kUnset, evalEpisodes = kUnset, threads = kUnset,
      hidden = kUnset;
  double askReward = kUnsetNumber, maxMinutes = kUnsetNumber, mlWeight = kUnsetNumber, noise = kUnsetNumber;
  bool fineTuneCnn = false;
  long long seed = std::numeric_limits<long long>::min();
};
void addTrainOverrides(CLI::App* cmd, TrainOverrides& o);
train::TrainConfig applyOverrides(train::TrainConfig c, const TrainOverrides& o);

}  // namespace justask::app
