#pragma once
// Runs from files: what the agent, speaker and experiment commands do, for any caller (the
// command line, the Python module, the web app). Each takes a loaded World (train/world.h)
// and file names; errors name the file, and the flag a setting comes from where the command
// line gives one.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "justask/train/evaluate.h"
#include "justask/train/experiments.h"
#include "justask/train/speaker_trainer.h"
#include "justask/train/trainer.h"
#include "justask/train/world.h"

namespace justask::train {

/// A task file loaded against the world's graphs, with its episodes (instructions encoded with
/// the world's vocabulary, at most `maxInstructionLength` tokens).
struct WorldTasks {
  tasks::TaskSet tasks;
  std::vector<agent::EnvEpisode> episodes;
};
/// Loads `file`; with `requireFeatures`, refuses episodes in scans the world has no features of.
WorldTasks loadWorldTasks(const World& w, const std::string& file, int maxInstructionLength = 80,
                          bool requireFeatures = true);

/// An agent file checked against the world (checkAgentMatches) and, unless `policy` is "", to
/// be trained as `policy` ("base" or "asa"); put in eval mode.
agent::LoadedAgent loadCheckedAgent(const std::string& file, const World& w, const std::string& policy);

// ---- agent training and evaluation ----

/// The config a training run starts from: the JSON config file (keys of docs/FORMATS.md; ""
/// = the defaults) and, for a resumed run, the iteration count stored in <out>/config.json (a
/// resumed run ends where the original was going to). Flags are applied to it afterwards.
TrainConfig startConfig(const std::string& configFile, const std::string& out, bool resume);

struct AgentTrainRun {
  std::string train;   ///< R2R training task file
  std::string val;     ///< R2R validation task file ("" = no validation)
  std::string out;     ///< run folder
  std::string init;    ///< agent file whose weights the run starts from ("" = none)
  bool resume = false;
  bool progress = true;
};
/// Trains an agent with `config` (its model's vocabulary and feature sizes set from the world)
/// and prints the opening and closing lines.
TrainSummary runAgentTraining(const World& w, TrainConfig config, const AgentTrainRun& run);

struct AgentEvalRun {
  std::string agent;   ///< agent file
  std::string tasks;   ///< R2R task file
  std::string policy;  ///< base, mc or asa; "" = what the agent was trained as
  EvalOptions options; ///< epsilon, noise, questions, seed (the policy is set from `policy`)
  std::string out;     ///< R2R trajectories with ask events ("" = none)
  std::string json;    ///< summary and per-episode scores ("" = none)
  std::string log;     ///< interaction log, JSON lines ("" = none)
};
struct AgentEvalResult {
  Policy policy = Policy::Base;
  EvalResult result;
  double seconds = 0;  ///< of the evaluation
};
/// Runs an agent on a task file and writes the files asked for. InvalidArgument for --policy
/// asa with an agent not trained as ASA.
AgentEvalResult runAgentEval(const World& w, const AgentEvalRun& run);

// ---- the speaker ----

/// Trains a speaker on the task file `train` (BLEU on `val` when given) into `out`.
SpeakerTrainSummary runSpeakerTraining(const World& w, const SpeakerTrainOptions& options, const std::string& train,
                                       const std::string& val, const std::string& out, bool progress, bool resume);

// ---- the experiments (each returns its results JSON and the agent files it ran) ----

struct ExperimentResult {
  nlohmann::json results;
  std::string agents;  ///< the agent files, comma-separated
};

/// Writes an experiment's results to `out` (parent folders made; atomic) with "split",
/// "agent" and "command" added.
void writeExperimentResults(nlohmann::json results, const std::string& out, const std::string& split,
                            const std::string& agents, const std::string& command);

/// `experiment mc`: the base agent file `agent` on `tasks`, then MC at every epsilon.
ExperimentResult runMcExperiment(const World& w, const std::string& tasks, const std::string& agent,
                                 const std::string& epsilons, uint64_t seed);

struct AsaExperimentRun {
  std::vector<std::string> agents;  ///< trained ASA agents (r_ask read from each file)
  std::string askRewards;           ///< train one ASA per value ("" = none), with base, trainTasks, runs
  std::string base, trainTasks, runs;
  int iterations = 2000;
  double minutes = 0;
};
/// `experiment asa`: each ASA agent (given, or trained from the base for each r_ask in
/// <runs>/asa_<r_ask>/, resumed when present) on `tasks`.
ExperimentResult runAsaExperiment(const World& w, const std::string& tasks, const AsaExperimentRun& run,
                                  uint64_t seed);

struct NoiseExperimentRun {
  std::string base, asa;
  std::vector<std::string> underNoise;  ///< ASA agents trained under noise, each run at its C
  double epsilon = 0.5;
  std::string noises = "0,0.1,0.2,0.3,0.4";
  std::string trainNoises;  ///< train one ASA under each C ("" = none), with trainTasks, runs
  std::string trainTasks, runs;
  int iterations = 2000;
  double minutes = 0;
};
/// `experiment noise`: MC and the ASA at every C, and the ASA agents trained under noise at
/// theirs (given, or trained from the base in <runs>/asa_noise_<C>/).
ExperimentResult runNoiseExperiment(const World& w, const std::string& tasks, const NoiseExperimentRun& run,
                                    uint64_t seed);

struct ExplorationExperimentRun {
  std::string base, asa, speaker, runs;
  std::string kind = "disjoint";
  std::string sizes = "100,250,500,1000,1500";
  std::string methods = "hge,pre";
  int iterations = 200;
  double learningRate = 1e-4;
  double minutes = 0;
  int threads = 0;
  double exploreNoise = 0;
  std::string log;  ///< a person's interaction log of T_a (ExplorationOptions::interactionLog)
  bool progress = true;
};
/// `experiment exploration`: human-guided exploration against pre-exploration on the new
/// environment `tasks` (split into T_a and T_b).
ExperimentResult runExplorationExperiment(const World& w, const std::string& tasks,
                                          const ExplorationExperimentRun& run, uint64_t seed);

}  // namespace justask::train
