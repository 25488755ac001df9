#include "agent_setup.h"

#include "justask/agent/onnx_export.h"
#include "justask/core/error.h"
#include "justask/features/precompute.h"

namespace justask::app {

void addWorldOptions(CLI::App* cmd, WorldOptions& o, bool pixels) {
  cmd->add_option("--graphs", o.graphs, "Connectivity folder (with scans.txt)")->required();
  cmd->add_option("--vocab", o.vocab, "Vocabulary (train_vocab.txt)")->required();
  cmd->add_option("--features", o.features, "Feature store (.tsv / .h5); without it the agent is blind");
  if (!pixels) return;
  cmd->add_option("--pixels", o.pixels,
                  "End to end: render the 36 views of every viewpoint of this dataset folder (scans/<scan>/<scan>.glb) "
                  "and run the CNN on them inside the rollout, instead of --features");
  cmd->add_option("--cnn", o.cnn, "End to end: the CNN (ONNX written by this project; default: the default CNN)");
  cmd->add_option("--image-size", o.imageSize, "End to end: rendered view side, pixels")->capture_default_str();
}

World loadWorld(const WorldOptions& o) {
  if (!o.pixels.empty() && !o.features.empty()) {
    throw InvalidArgument("--pixels and --features exclude each other: the CNN makes the features");
  }
  if (o.pixels.empty() && !o.cnn.empty()) throw InvalidArgument("--cnn " + o.cnn + " needs --pixels (end-to-end input)");
  World w;
  w.world.graphs = std::make_shared<const navgraph::NavGraphSet>(navgraph::NavGraphSet::load(o.graphs));
  w.world.candidates = std::make_shared<const navgraph::CandidateIndex>(w.world.graphs);
  w.vocab = navgraph::Vocab::load(o.vocab);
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

void addTrainOverrides(CLI::App* cmd, TrainOverrides& o) {
  cmd->add_option("--policy", o.policy, "base or asa");
  cmd->add_option("--iterations", o.iterations, "Training iterations");
  cmd->add_option("--batch", o.batchSize, "Batch size");
  cmd->add_option("--eval-every", o.evalEvery, "Iterations between validations and checkpoints");
  cmd->add_option("--eval-episodes", o.evalEpisodes, "Validation episodes (0 = all)");
  cmd->add_option("--threads", o.threads, "Torch and OpenBLAS threads (0 = their own defaults)");
  cmd->add_option("--hidden", o.hidden, "Decoder hidden size (EnvDrop: 512)");
  cmd->add_option("--ask-reward", o.askReward, "ASA: the cost r_ask of one question");
  cmd->add_option("--max-minutes", o.maxMinutes, "Stop after this wall time (checkpointed)");
  cmd->add_option("--ml-weight", o.mlWeight, "Imitation weight (EnvDrop: 0.2)");
  cmd->add_option("--noise", o.noise, "Oracle answer noise C while training");
  cmd->add_option("--seed", o.seed, "Seed");
  cmd->add_flag("--fine-tune-cnn", o.fineTuneCnn, "End to end (--pixels): train the CNN jointly with the agent");
}

train::TrainConfig applyOverrides(train::TrainConfig c, const TrainOverrides& o) {
  nlohmann::json j = nlohmann::json::object();
  if (!o.policy.empty()) j["policy"] = o.policy;
  if (o.fineTuneCnn) j["fine_tune_cnn"] = true;
  if (o.iterations >= 0) j["iterations"] = o.iterations;
  if (o.batchSize >= 0) j["batch_size"] = o.batchSize;
  if (o.evalEvery >= 0) j["eval_every"] = o.evalEvery;
  if (o.evalEpisodes >= 0) j["eval_episodes"] = o.evalEpisodes;
  if (o.threads >= 0) j["threads"] = o.threads;
  if (o.hidden >= 0) j["model"] = {{"hidden", o.hidden}};
  if (o.askReward > -1e299) j["ask_reward"] = o.askReward;
  if (o.maxMinutes >= 0) j["max_minutes"] = o.maxMinutes;
  if (o.mlWeight >= 0) j["ml_weight"] = o.mlWeight;
  if (o.noise >= 0) j["noise"] = o.noise;
  if (o.seed >= 0) j["seed"] = o.seed;
  return train::TrainConfig::fromJson(j, c);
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

}  // namespace justask::app
