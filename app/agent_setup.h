#pragma once
// Shared set-up of the agent commands: graphs, candidates, vocabulary and features.

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

#include "justask/agent/model_io.h"
#include "justask/agent/speaker.h"
#include "justask/features/feature_store.h"
#include "justask/features/view_images.h"
#include "justask/navgraph/tokenizer.h"
#include "justask/train/trainer.h"

namespace justask::app {

struct WorldOptions {
  std::string graphs;    ///< connectivity folder
  std::string vocab;     ///< train_vocab.txt
  std::string features;  ///< feature store; empty = blind
  std::string pixels;    ///< end to end: dataset folder whose views are rendered; empty = none
  std::string cnn;       ///< end to end: ONNX CNN; empty = the default CNN
  int imageSize = 112;   ///< end to end: square view side, pixels
};

struct World {
  train::AgentWorld world;
  navgraph::Vocab vocab{{"<PAD>", "<UNK>", "<EOS>", "<BOS>"}};
  std::shared_ptr<features::FeatureStore> store;  ///< keeps the features alive
  std::shared_ptr<features::ViewImageSet> images;  ///< keeps the rendered views alive (end to end)
};

/// `pixels`: also the end-to-end options (--pixels, --cnn, --image-size).
void addWorldOptions(CLI::App* cmd, WorldOptions& o, bool pixels = true);
World loadWorld(const WorldOptions& o);
/// Refuses an agent whose vocabulary size or feature size differs from the world's.
void checkAgentMatches(const agent::LoadedAgent& a, const World& w, const std::string& file);
/// Loads a speaker file; refuses one whose vocabulary or feature size differs from the world's.
agent::LoadedSpeaker loadMatchingSpeaker(const std::string& file, const World& w);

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
