#pragma once
// `justask demo`: the main job on the embedded default, the procedural houses. Builds the
// default dataset once (resumable, reused afterwards), plays a scripted episode through the
// simulator, runs the baseline agents on the unseen houses and scores them, renders views and
// the asking snapshot, computes the default CNN's features, and runs the default agents (base,
// MC, ASA) with the simulated oracle, a snapshot per question, the experiments and the report.
// Prints each step on stdout; every file goes under `out`.

#include <cstdint>
#include <string>

namespace justask::train {

struct DemoOptions {
  std::string out = "demo-out";  ///< output folder
  uint64_t seed = 1;             ///< seed of the dataset and the random agent
  int houses = 30;               ///< houses in the dataset (a fifth unseen), at least 3
  int paths = 60;                ///< paths per house
  bool retrain = false;          ///< train the default agents instead of using assets/agents
};

/// Runs the demo. Throws InvalidArgument for fewer than 3 houses.
void runDemo(const DemoOptions& options);

}  // namespace justask::train
