#include "agent_setup.h"

#include "justask/core/error.h"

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
  auto set = [&](const char* key, auto value, auto unset) {
    if (value != unset) j[key] = value;
  };
  set("iterations", o.iterations, TrainOverrides::kUnset);
  set("batch_size", o.batchSize, TrainOverrides::kUnset);
  set("eval_every", o.evalEvery, TrainOverrides::kUnset);
  set("eval_episodes", o.evalEpisodes, TrainOverrides::kUnset);
  set("threads", o.threads, TrainOverrides::kUnset);
  if (o.hidden != TrainOverrides::kUnset) j["model"] = {{"hidden", o.hidden}};
  set("ask_reward", o.askReward, TrainOverrides::kUnsetNumber);
  set("max_minutes", o.maxMinutes, TrainOverrides::kUnsetNumber);
  set("ml_weight", o.mlWeight, TrainOverrides::kUnsetNumber);
  set("noise", o.noise, TrainOverrides::kUnsetNumber);
  set("seed", o.seed, std::numeric_limits<long long>::min());
  return train::TrainConfig::fromJson(j, c);
}

}  // namespace justask::app
