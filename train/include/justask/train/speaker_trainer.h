#pragma once
// Training and using the speaker (agent/speaker.h): trajectory inputs from the world,
// teacher-forced training with BLEU on validation, and instructions for new paths (the
// pre-exploration baseline labels paths sampled in a new environment with them).

#include <string>
#include <vector>

#include "justask/agent/nav_env.h"
#include "justask/agent/speaker.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/tasks/tokenizer.h"
#include "justask/train/rollout.h"

namespace justask::train {

/// A path to describe: viewpoint indices start to goal and the start heading.
struct SpeakerPath {
  int scan = 0;
  std::vector<int> path;
  double heading = 0;
  std::string id;  ///< named in errors
};

struct SpeakerInputs {
  torch::Tensor views;    ///< [B, T, 36, F]
  torch::Tensor actions;  ///< [B, T, F]: the taken candidate's feature; zeros (STOP) last
  torch::Tensor lengths;  ///< [B] int64: steps (viewpoints on the path)
};
/// The agent's view of walking each path (headings follow the chosen views, as in rollouts).
/// A step that is not a navigable candidate throws InvalidArgument naming the path.
SpeakerInputs speakerInputs(const AgentWorld& world, const std::vector<const SpeakerPath*>& paths);

struct SpeakerTrainOptions {
  agent::SpeakerConfig model;
  int iterations = 2000;
  int batchSize = 64;
  double learningRate = 1e-4;  ///< Adam
  double gradClip = 40;
  int evalEvery = 500;         ///< iterations between BLEU on validation (and best.pt)
  int threads = 1;
  double maxMinutes = 0;       ///< 0 = no limit
  uint64_t seed = 1;
};

struct SpeakerTrainSummary {
  int iterations = 0;
  double seconds = 0;
  double bestBleu = -1;
  int bestIteration = 0;
};

/// Trains on `train` (teacher forcing, cross entropy) into `outDir`: log.csv (iteration,
/// loss, seconds, val_bleu), checkpoint.pt (weights, Adam state, iteration, options, RNG;
/// written at every validation and at the end), best.pt (best validation BLEU; the last
/// weights without validation) and last.pt. `resume` continues from checkpoint.pt with the
/// same batches and RNG as an uninterrupted run (the options come from the checkpoint, except
/// iterations, maxMinutes and threads).
SpeakerTrainSummary trainSpeaker(const SpeakerTrainOptions& options, const AgentWorld& world,
                                 const std::vector<agent::EnvEpisode>& train, const tasks::TaskSet* valTasks,
                                 const tasks::Vocab& vocab, const std::string& outDir, bool progress,
                                 bool resume = false);

/// One generated instruction per task (greedy decoding), in task order.
std::vector<std::string> describePaths(agent::Speaker& speaker, const AgentWorld& world, const tasks::TaskSet& tasks,
                                       const tasks::Vocab& vocab);

/// `tasks` with one instruction each, the speaker's (their own instructions are dropped):
/// pre-exploration's augmented data, `speaker describe`.
tasks::TaskSet describedTasks(agent::Speaker& speaker, const AgentWorld& world, const tasks::TaskSet& tasks,
                                 const tasks::Vocab& vocab);

/// Corpus BLEU-4 of the speaker's instruction for each task against all its instructions.
double speakerBleu(agent::Speaker& speaker, const AgentWorld& world, const tasks::TaskSet& tasks,
                   const tasks::Vocab& vocab);

}  // namespace justask::train
