#pragma once
// Human-guided exploration against pre-exploration (Just Ask, Section 5 and Figure 5), as one
// resumable experiment over a new environment's tasks:
//   1. split them into T_a (explored) and T_b (evaluated): tasks::splitTasks;
//   2. the ASA agent explores T_a with the oracle: the interaction log;
//   3. human-guided exploration (HGE) data: the traversed paths with their real instructions;
//      pre-exploration data (Tan et al. 2019): new shortest paths sampled in T_b's scans
//      (never a path of T_a or T_b) with the speaker's instructions;
//   4. for each size, the base agent fine-tuned on the first `size` episodes of each;
//   5. every fine-tuned agent, and the base agent, on T_b without asking.
// Everything lands in the runs folder (Ta.json, Tb.json, exploration.jsonl, hge_tasks.json,
// pre_tasks.json, <method>_<size>/ training runs); a rerun reuses what is there.

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "justask/agent/speaker.h"
#include "justask/tasks/exploration.h"
#include "justask/train/trainer.h"

namespace justask::train {

struct ExplorationOptions {
  tasks::SplitKind split = tasks::SplitKind::Disjoint;
  std::vector<size_t> sizes{100, 250, 500, 1000, 1500};
  /// "hge" (imitation + A2C), "hge_il" (imitation only), "pre" (pre-exploration, imitation + A2C).
  std::vector<std::string> methods{"hge", "pre"};
  TrainConfig fineTune;      ///< the fine-tuning runs (policy base; reinforce off for hge_il)
  double exploreNoise = 0;   ///< oracle answer noise while exploring T_a
  uint64_t seed = 1;         ///< split, path sampling and oracle noise
  /// An interaction log of T_a's episodes to use instead of the ASA's exploration with the
  /// oracle: a person's, from `justask serve --tasks RUNS/Ta.json` (read exactly as the
  /// oracle's). Copied to RUNS/exploration.jsonl; every record must be an episode of T_a.
  std::string interactionLog;
};

struct ExplorationInputs {
  AgentWorld world;
  const tasks::Vocab* vocab = nullptr;
  std::string baseFile;          ///< the base agent being adapted
  agent::EnvDropModel asa{nullptr};  ///< the asking agent that explores T_a
  agent::Speaker speaker{nullptr};   ///< labels the pre-exploration paths
};

/// Runs (or resumes) the experiment; returns the results JSON {"experiment": "exploration",
/// "split_kind", "ta_episodes", "tb_episodes", "exploration": {episodes, reached, usable,
/// questions, noise}, "hge_available", "clamped_sizes", "iterations", "seed", "rows": [{method,
/// size, policy "base", sr, spl, ...}, ...]}; the row of method "base" (size 0) is the base agent
/// without fine-tuning. A size above the number of usable HGE episodes runs at that number
/// (and is listed in "clamped_sizes"), so both methods always train on equally many episodes.
nlohmann::json explorationExperiment(const ExplorationOptions& options, const ExplorationInputs& inputs,
                                     const tasks::TaskSet& newEnvironment, const std::string& runs,
                                     bool progress = true);

/// Parses a comma-separated method list ("hge,hge_il,pre"), InvalidArgument on an unknown name.
std::vector<std::string> parseExplorationMethods(const std::string& text);

}  // namespace justask::train
