#include "justask/train/world.h"

#include "justask/agent/onnx_export.h"
#include "justask/core/error.h"
#include "justask/features/precompute.h"

namespace justask::train {

World loadWorld(const WorldOptions& o) {
  if (!o.pixels.empty() && !o.features.empty()) {
    throw InvalidArgument("--pixels and --features exclude each other: the CNN makes the features");
  }
  if (o.pixels.empty() && !o.cnn.empty()) throw InvalidArgument("--cnn " + o.cnn + " needs --pixels (end-to-end input)");
  World w;
  w.options = o;
  w.world.graphs = std::make_shared<const navgraph::NavGraphSet>(navgraph::NavGraphSet::load(o.graphs));
  w.world.candidates = std::make_shared<const navgraph::CandidateIndex>(w.world.graphs);
  w.vocab = tasks::Vocab::load(o.vocab);
  if (!o.features.empty()) {
    w.store = std::make_shared<features::FeatureStore>(features::loadFeatureStore(o.features));
    if (w.store->empty()) throw InvalidArgument("feature store " + o.features + " is empty");
    w.world.features = agent::ViewFeatureTable(*w.store, *w.world.graphs);
  }
  if (!o.pixels.empty()) {
    const std::string model = o.cnn.empty() ? features::defaultCnnPath() : o.cnn;
    const agent::NetSpec spec = agent::readOnnx(model);
    features::ViewImageOptions vo;
    vo.dataset = o.pixels;
    vo.size = o.imageSize;
    for (int s = 0; s < w.world.graphs->size(); ++s) vo.scans.push_back(w.world.graphs->at(s).scan());
    w.images = std::make_shared<features::ViewImageSet>(features::renderViewImages(vo));
    w.world.pixels = std::make_shared<agent::PixelInput>(*w.images, *w.world.graphs, spec,
                                                         features::modelExtractorOptions(model).pre);
  }
  return w;
}

void checkAgentMatches(const agent::LoadedAgent& a, const World& w, const std::string& file) {
  const auto& c = a.model->config();
  if (c.vocabSize != w.vocab.size()) {
    throw InvalidArgument(file + ": the agent has a vocabulary of " + std::to_string(c.vocabSize) +
                          " words but --vocab has " + std::to_string(w.vocab.size()));
  }
  if (c.featureSize != w.world.imageDim()) {
    throw InvalidArgument(file + ": the agent expects image features of size " + std::to_string(c.featureSize) +
                          (c.featureSize == 0 ? " (blind)" : "") + " but " + (w.world.pixels ? "--cnn" : "--features") +
                          " gives " + std::to_string(w.world.imageDim()));
  }
}

agent::LoadedSpeaker loadMatchingSpeaker(const std::string& file, const World& w) {
  auto s = agent::loadSpeaker(file);
  const auto& c = s.speaker->config();
  if (c.vocabSize != w.vocab.size() || c.featureSize != w.world.features.dim()) {
    throw InvalidArgument("speaker " + file + " was trained with vocabulary size " + std::to_string(c.vocabSize) +
                          " and feature size " + std::to_string(c.featureSize) + ", but --vocab gives " +
                          std::to_string(w.vocab.size()) + " and the features " + std::to_string(w.world.features.dim()));
  }
  return s;
}

}  // namespace justask::train
