#pragma once
// The agent part of `justask demo`: the default agents (shipped in assets/agents, or trained
// with --retrain) run as base, MC and ASA in the unseen houses with the simulated oracle; a
// snapshot for every question; the Just Ask experiments and the HTML report.

#include <string>

namespace justask::train {

struct DemoAgentOptions {
  std::string dataset;        ///< the procedural dataset folder
  std::string out;            ///< the demo's output folder
  std::string unseenFeatures; ///< features of the val_unseen / test houses (default CNN)
  bool retrain = false;       ///< train the agents instead of using assets/agents
  int baseIterations = 2600;  ///< --retrain (the shipped base agent: best of 2,600 iterations, at 2,500)
  int asaIterations = 400;    ///< --retrain (the shipped ASA agent: best of 400 iterations)
  int snapshotEpisodes = 40;  ///< episodes whose questions get snapshots
  uint64_t seed = 1;
};

/// Folder of the shipped agents: <source>/assets/agents.
std::string shippedAgentsDir();

void runDemoAgents(const DemoAgentOptions& options);

}  // namespace justask::train
