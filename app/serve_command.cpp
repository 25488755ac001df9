// `justask serve` (the asking web app, serve/server.h) and `justask bench serve`
// (bench/serve_bench.h): flags to serve::ServeOptions.

#include <iostream>
#include <memory>

#include "commands.h"
#include "justask/bench/serve_bench.h"
#include "justask/serve/server.h"

namespace justask::app {

namespace {

void addServeOptions(CLI::App* cmd, serve::ServeOptions& o) {
  cmd->add_option("--dataset", o.dataset, "Dataset folder (scans/ meshes, connectivity/, tasks/)")->required();
  cmd->add_option("--agent", o.agent, "The ASA agent file (e.g. assets/agents/procedural_asa.pt)")->required();
  cmd->add_option("--base-agent", o.baseAgent, "The agent MC and the base policy run (default: --agent)");
  cmd->add_option("--vocab", o.vocab, "train_vocab.txt (default: the *vocab.txt beside the agent)");
  auto* f = cmd->add_option("--features", o.features, "Feature store (R2R TSV or HDF5); without it the agent is blind");
  cmd->add_flag("--pixels", o.pixels, "End to end: the default CNN on views rendered from the dataset's meshes")
      ->excludes(f);
  cmd->add_option("--tasks", o.tasks, "Task file (default DATASET/tasks/R2R_val_unseen.json)");
  cmd->add_option("--state", o.state, "Folder of the sessions and interactions.jsonl")->capture_default_str();
  cmd->add_option("--web", o.web, "The page's folder (default: serve/web, found like assets/)");
  cmd->add_option("--view-width", o.viewWidth, "Width of the snapshot's view, pixels")->capture_default_str();
  cmd->add_option("--view-height", o.viewHeight, "Height of the snapshot's view, pixels")->capture_default_str();
  cmd->add_option("--epsilon", o.epsilon, "MC's default threshold")->capture_default_str();
  cmd->add_option("--max-sessions", o.maxOpenSessions, "Unfinished sessions at most (more: 429)")
      ->check(CLI::Range(1, 4096))->capture_default_str();
}

}  // namespace

void addServeCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("serve", "The asking web app: a person answers the agent's questions in a browser");
  auto o = std::make_shared<serve::ServeOptions>();
  addServeOptions(cmd, *o);
  cmd->add_option("--host", o->host, "Address to listen on (not 127.0.0.1: a warning)")->capture_default_str();
  cmd->add_option("--port", o->port, "Port (0 = any free one)")->capture_default_str();
  cmd->add_option("--token", o->token, "Access token (default: random; at least 16 characters)");
  cmd->callback([o] { serve::runServe(*o); });
}

void addServeBenchCommand(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("serve", "The web app's latency: answer -> next asking snapshot through the HTTP API");
  auto o = std::make_shared<bench::ServeBenchOptions>();
  auto json = std::make_shared<std::string>();
  addServeOptions(cmd, o->serve);
  cmd->add_option("--policy", o->policy, "asa, mc, base or person")->capture_default_str();
  cmd->add_option("--answers", o->answers, "Answers measured")->capture_default_str();
  cmd->add_option("--json", *json, "Write the figures as JSON");
  cmd->callback([o, json] {
    const BenchReport r = bench::runServeBench(*o);
    r.print(std::cout);
    if (!json->empty()) r.writeJson(*json);
  });
}

}  // namespace justask::app
