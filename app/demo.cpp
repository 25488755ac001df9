// `justask demo`: the main job on the embedded default (train/demo.h).

#include <memory>

#include "commands.h"
#include "justask/train/demo.h"

namespace justask::app {

void addDemoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo", "Run the main job on the embedded default (procedural houses)");
  auto d = std::make_shared<train::DemoOptions>();
  cmd->add_option("--out", d->out, "Output folder")->capture_default_str();
  cmd->add_option("--seed", d->seed, "Seed of the dataset and the random agent")->capture_default_str();
  cmd->add_option("--houses", d->houses, "Houses in the dataset (a fifth unseen)")->capture_default_str();
  cmd->add_option("--paths", d->paths, "Paths per house")->capture_default_str();
  cmd->add_flag("--retrain", d->retrain, "Train the default agents (base, ASA) instead of using assets/agents");
  cmd->callback([=] { train::runDemo(*d); });
}

}  // namespace justask::app
