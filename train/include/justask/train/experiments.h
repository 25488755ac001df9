#pragma once
// The Just Ask experiments (the paper's Tables 1 and 3, Figure 4), each producing a results
// JSON: {"experiment", "split", "agents", "rows": [{policy, epsilon, ask_reward, noise, sr,
// spl, ne, osr, tl, ndtw, questions, move_steps, ask_percentage, episodes}, ...]}.

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

#include "justask/agent/model_io.h"
#include "justask/tasks/tokenizer.h"
#include "justask/train/evaluate.h"
#include "justask/train/trainer.h"

namespace justask::train {

/// One row of a results table: the options it ran with and its metrics.
nlohmann::json resultRow(const EvalOptions& options, double askReward, const tasks::MetricSummary& s);

/// MC's default epsilons (`experiment mc`, the demo): the paper's 0.1 to 0.5 and, finer below
/// 0.1, where a base less sure of itself than the paper's asks about twice an episode or less.
inline constexpr const char* kMcEpsilons = "0.02,0.04,0.06,0.08,0.1,0.15,0.2,0.3,0.4,0.5";

/// The base agent, then MC at every epsilon (noise 0).
nlohmann::json mcSweep(agent::EnvDropModel& base, const AgentWorld& world, const std::vector<agent::EnvEpisode>& eps,
                       const tasks::TaskSet& tasks, const std::vector<double>& epsilons, uint64_t seed = 1);

/// An ASA agent evaluated (noise 0) for each (r_ask, agent) pair.
nlohmann::json asaSweep(std::vector<std::pair<double, agent::EnvDropModel>>& agents, const AgentWorld& world,
                        const std::vector<agent::EnvEpisode>& eps, const tasks::TaskSet& tasks, uint64_t seed = 1);

/// An ASA agent of the noise sweep with its r_ask and the answer noise C it was trained under
/// (its train_config's "noise").
struct NoiseSweepAsa {
  double askReward = 0.1;
  double trainedNoise = 0;
  agent::EnvDropModel model;
  /// r_ask and noise from the agent file's train_config.
  static NoiseSweepAsa of(const agent::LoadedAgent& a);
};

/// Answer noise (Table 3), for every C: MC (at `epsilon`, with the base agent), the ASA agent
/// `asa`, and the agents of `underNoise` trained under C itself (each runs only at the C of its
/// training: the paper's ASA learns from the noisy oracle to ask more). ASA rows carry
/// "trained_noise"; the rows of `underNoise` also "under_noise": true.
nlohmann::json noiseSweep(agent::EnvDropModel& base, double epsilon, NoiseSweepAsa& asa,
                          std::vector<NoiseSweepAsa>& underNoise, const AgentWorld& world,
                          const std::vector<agent::EnvEpisode>& eps, const tasks::TaskSet& tasks,
                          const std::vector<double>& noises, uint64_t seed = 1);

/// The training config of an ASA agent started from a base agent: the base's stored
/// train_config (`baseTrainConfig`, from its agent file) with policy ASA, and the ASA's own
/// training (the ask imitation and its gap) at TrainConfig's defaults whatever the base's
/// config says about them (a base never asks; bases trained before the ask imitation became
/// the default carry "ask_imitation": false).
TrainConfig asaConfigFromBase(const nlohmann::json& baseTrainConfig);

/// Trains the ASA agent of one experiment run in folder `run` from the base agent file `base`
/// (asaConfigFromBase, then `iterations`, `minutes` and what `setup` sets: what the
/// experiment varies) on `tasks`; resumed when the run has a checkpoint, nothing done when it
/// is finished. Returns the run's agent file (<run>/last.pt).
std::string trainExperimentAsa(const AgentWorld& world, const tasks::Vocab& vocab, const tasks::TaskSet& tasks,
                               const std::string& base, const std::string& run, int iterations, double minutes,
                               const std::function<void(TrainConfig&)>& setup);

/// Parses "0.1,0.2,0.3" (InvalidArgument naming `what` on a bad list).
std::vector<double> parseNumberList(const std::string& text, const std::string& what);

}  // namespace justask::train
