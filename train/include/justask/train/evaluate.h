#pragma once
// Evaluation of an agent under a policy (base, MC, ASA) with the simulated oracle: greedy
// decoding, every metric of docs/CONVENTIONS.md, R2R trajectory files with the ask events.

#include <vector>

#include "justask/tasks/exploration.h"
#include "justask/tasks/metrics.h"
#include "justask/train/rollout.h"

namespace justask::train {

struct EvalOptions {
  Policy policy = Policy::Base;
  double epsilon = 0.5;   ///< MC
  double noise = 0.0;     ///< oracle answer noise C
  int maxQuestions = 10;
  int maxActions = 35;
  int batchSize = 64;
  uint64_t seed = 1;      ///< oracle noise draws
  Answerer answerer;      ///< who answers (RolloutOptions::answerer); empty = the oracle
};

struct EvalResult {
  std::vector<tasks::Trajectory> trajectories;
  std::vector<tasks::EpisodeScore> scores;
  tasks::MetricSummary summary;
};

/// Runs `model` (put in eval mode) greedily on `episodes` and scores them against `tasks`.
EvalResult evaluateAgent(agent::EnvDropModel& model, const AgentWorld& world,
                         const std::vector<agent::EnvEpisode>& episodes, const tasks::TaskSet& tasks,
                         const EvalOptions& options);

/// evaluateAgent with the episodes' batches shared by the ranks of an mpirun job (core/ranks.h):
/// rank r runs batches r, r + N, ...; every rank then holds every trajectory (in episode
/// order) and the same scores and summary. One process: evaluateAgent itself. Each rank draws
/// its own random stream (seed + rank) for noise and epsilon, so a noisy evaluation over N
/// ranks is another draw than one process's; a greedy one is the same.
EvalResult evaluateAgentSharded(agent::EnvDropModel& model, const AgentWorld& world,
                                const std::vector<agent::EnvEpisode>& episodes, const tasks::TaskSet& tasks,
                                const EvalOptions& options);

/// The run as an interaction log (one record per episode, with whether it reached the goal),
/// e.g. an ASA agent exploring T_a with the oracle: the input of `tasks augment`.
std::vector<tasks::InteractionRecord> interactionLog(const EvalResult& result, const tasks::TaskSet& tasks,
                                                        const std::string& policy);

}  // namespace justask::train
