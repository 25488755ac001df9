#pragma once
// What every agent command loads first, from files: the graphs, their candidates, the
// vocabulary and the agent's image input (a feature store, rendered views with a CNN for end
// to end runs, or nothing for a blind agent). The command line, the Python module and the web
// app load it the same way.

#include <memory>
#include <string>

#include "justask/agent/model_io.h"
#include "justask/agent/speaker.h"
#include "justask/features/feature_store.h"
#include "justask/features/view_images.h"
#include "justask/tasks/tokenizer.h"
#include "justask/train/rollout.h"

namespace justask::train {

/// The files of a world (the command line's --graphs, --vocab, --features, --pixels, --cnn,
/// --image-size).
struct WorldOptions {
  std::string graphs;    ///< connectivity folder (with scans.txt)
  std::string vocab;     ///< train_vocab.txt
  std::string features;  ///< feature store; empty = blind
  std::string pixels;    ///< end to end: dataset folder whose views are rendered; empty = none
  std::string cnn;       ///< end to end: ONNX CNN; empty = the default CNN
  int imageSize = 112;   ///< end to end: square view side, pixels
};

/// A loaded world: what the agents run in, and the data it keeps alive.
struct World {
  WorldOptions options;  ///< the files it was loaded from
  AgentWorld world;
  tasks::Vocab vocab{{"<PAD>", "<UNK>", "<EOS>", "<BOS>"}};
  std::shared_ptr<features::FeatureStore> store;   ///< keeps the features alive
  std::shared_ptr<features::ViewImageSet> images;  ///< keeps the rendered views alive (end to end)
};

/// Loads the world. Throws InvalidArgument for features and pixels together, a CNN without
/// pixels or an empty feature store, and the loaders' errors naming the file.
World loadWorld(const WorldOptions& options);
/// Refuses (InvalidArgument naming `file`) an agent whose vocabulary size or feature size
/// differs from the world's.
void checkAgentMatches(const agent::LoadedAgent& a, const World& w, const std::string& file);
/// Loads a speaker file; refuses one whose vocabulary or feature size differs from the world's.
agent::LoadedSpeaker loadMatchingSpeaker(const std::string& file, const World& w);

}  // namespace justask::train
