#pragma once
// Training of the base and ASA agents as EnvDrop: each iteration is a teacher-forcing
// rollout (imitation, weight mlWeight) plus a sampled rollout with A2C; ASA adds the ask
// cost and the DIS/DEV shaping (docs/CONVENTIONS.md). Checkpoints hold model, optimizer,
// iteration, config and RNG states; `resume` continues a killed run with the same results.

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "justask/agent/model.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/train/evaluate.h"
#include "justask/train/rollout.h"

namespace justask::train {

/// Upper bounds of a train config's sizes (R2R trains with batch 64 and 35 actions): larger
/// values are refused with the key's name, before any tensor is allocated.
constexpr int kMaxBatchSize = 4096;
constexpr int kMaxActions = 1000;

/// A training run: the acting options it shares with its rollouts (ActingOptions: policy,
/// noise, caps, r_ask, shaping, ask imitation, gamma, entropy) and the rest of training.
struct TrainConfig : ActingOptions {
  /// A training run's defaults where they differ from a rollout's: ASA trains with the DIS +
  /// DEV shaping and the ask imitation by confusion (gap 0.1).
  TrainConfig() {
    shaping = true;
    askImitation = true;
    askImitationGap = 0.1;
  }
  agent::ModelConfig model;
  int iterations = 20000;
  int batchSize = 64;
  double learningRate = 1e-4;    ///< RMSprop
  double mlWeight = 0.2;         ///< imitation weight; 0 = no teacher rollout
  bool reinforce = true;         ///< the sampled A2C rollout
  double gradClip = 40;
  bool fineTuneCnn = false;      ///< end to end (AgentWorld::pixels): train the CNN jointly
  double cnnLearningRate = 1e-5; ///< its learning rate (RMSprop, its own parameter group)
  int evalEvery = 500;           ///< iterations between validations (and checkpoints)
  int evalEpisodes = 0;          ///< validation episodes (0 = all)
  uint64_t seed = 1;
  int threads = 0;               ///< torch and OpenBLAS threads (0 = their own defaults)
  double maxMinutes = 0;         ///< stop (with a checkpoint) after this wall time; 0 = no limit

  /// The options of one of this run's rollouts: the acting options (shaping and the ask
  /// imitation only for ASA), with `feedback` and the loss built.
  RolloutOptions rolloutOptions(Feedback feedback) const;

  nlohmann::json toJson() const;
  /// Reads the keys of `j` over `base`; unknown keys and bad values throw InvalidArgument
  /// naming the key. "model" is a nested ModelConfig object.
  static TrainConfig fromJson(const nlohmann::json& j, TrainConfig base);
  static TrainConfig fromJson(const nlohmann::json& j);
  /// A JSON config file (`--config`, a run's config.json) over `base`; every error names the
  /// file (FormatError "<path>: config: <what>").
  static TrainConfig loadFile(const std::string& path, TrainConfig base = {});
};

/// The data of a training run.
struct TrainData {
  AgentWorld world;
  const tasks::TaskSet* trainTasks = nullptr;
  const tasks::TaskSet* valTasks = nullptr;  ///< may be null: no validation
  std::vector<agent::EnvEpisode> train, val;
};

struct TrainSummary {
  int iterations = 0;
  double seconds = 0;
  double bestSuccess = -1;
  int bestIteration = 0;
  tasks::MetricSummary lastVal;
};

/// Trains into `outDir`: config.json, log.jsonl, log.csv, checkpoint.pt (resumable state),
/// best.pt (the agent with the best validation SR), last.pt (the final agent).
/// `resume`: continue from outDir/checkpoint.pt (the stored config is used, except that the run
/// ends at config.iterations and config.maxMinutes apply; the checkpoint must exist).
/// `init`: an agent file whose weights start the run (e.g. ASA from a trained base agent).
/// End to end (data.world.pixels): the CNN runs on the rendered views; with fineTuneCnn its
/// weights are trained too, kept in checkpoint.pt, and written beside best.pt / last.pt as
/// best_cnn.onnx / last_cnn.onnx (with a JSON sidecar), the feature net the agent goes with.
TrainSummary trainAgent(const TrainConfig& config, const TrainData& data, const std::string& outDir, bool resume,
                        const std::string& init = "", bool progress = true);

/// The two rollouts of one iteration.
struct IterationResult {
  RolloutResult teacher;  ///< empty when config.mlWeight is 0
  RolloutResult sample;   ///< empty when config.reinforce is false
};

/// Process settings for training: torch threads (`config.threads`) and, with glibc, an
/// allocator that keeps freed memory (the per-step view tensors, 20 MB each at 2048-d, would
/// otherwise come back as fresh zeroed pages every step).
void setUpTrainingProcess(const TrainConfig& config);

/// One training iteration on `batch` (what trainAgent runs each iteration): one encoding,
/// the teacher rollout (weight mlWeight) and the sampled A2C rollout, backward, gradient
/// clipping and the optimizer step.
IterationResult trainIteration(agent::EnvDropModel& model, torch::optim::Optimizer& optim, const TrainConfig& config,
                               const AgentWorld& world, const std::vector<const agent::EnvEpisode*>& batch,
                               std::mt19937_64& rng);

/// Validation options matching a training config (ASA validates as ASA, base as base).
EvalOptions validationOptions(const TrainConfig& config);

}  // namespace justask::train
