// `justask agent train|eval`: the EnvDrop base agent and the Just Ask asking agents.

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "agent_setup.h"
#include "commands.h"
#include "justask/agent/model_io.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"
#include "justask/core/timer.h"
#include "justask/navgraph/trajectory.h"
#include "justask/train/evaluate.h"
#include "justask/train/trainer.h"

namespace justask::app {

namespace {

void printSummary(const std::string& label, const navgraph::MetricSummary& s) {
  std::printf("%-22s episodes %zu  SR %.3f  SPL %.3f  NE %.2f  OSR %.3f  TL %.2f  nDTW %.3f  questions %.2f  ask%% %.1f"
              "  wrong answers %.2f  at goal %.2f\n",
              label.c_str(), s.episodes, s.successRate, s.spl, s.navError, s.oracleSuccessRate, s.length, s.ndtw,
              s.questions, 100 * s.askPercentage, s.wrongAnswers, s.questionsAtGoal);
}

}  // namespace

void addAgentCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("agent", "Train and evaluate navigation agents (EnvDrop base, MC, ASA)");
  cmd->require_subcommand(1);

  // agent train
  {
    auto* t = cmd->add_subcommand("train", "Train a base or ASA agent (imitation + A2C, EnvDrop defaults)");
    auto w = std::make_shared<WorldOptions>();
    auto train = std::make_shared<std::string>();
    auto val = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto configFile = std::make_shared<std::string>();
    auto init = std::make_shared<std::string>();
    auto resume = std::make_shared<bool>(false);
    auto quiet = std::make_shared<bool>(false);
    auto overrides = std::make_shared<TrainOverrides>();
    addWorldOptions(t, *w);
    t->add_option("--train", *train, "R2R training task file")->required();
    t->add_option("--val", *val, "R2R validation task file (best checkpoint by its SR)");
    t->add_option("--out", *out, "Run folder (config.json, log.jsonl, log.csv, checkpoint.pt, best.pt, last.pt)")->required();
    t->add_option("--config", *configFile, "JSON training config (keys of docs/FORMATS.md); flags override it");
    t->add_option("--init", *init, "Start from the weights of this agent file (e.g. ASA from a base agent)");
    t->add_flag("--resume", *resume, "Continue the run in --out from its checkpoint");
    t->add_flag("--quiet", *quiet, "No progress bar");
    addTrainOverrides(t, *overrides);
    t->callback([=] {
      World world = loadWorld(*w);
      train::TrainConfig config;
      if (!configFile->empty()) config = train::TrainConfig::fromJson(parseJson(readFile(*configFile), *configFile));
      if (*resume && overrides->iterations < 0 && std::filesystem::exists(joinPath(*out, "config.json"))) {
        // A resumed run ends where the original was going to, unless --iterations says otherwise.
        const std::string stored = joinPath(*out, "config.json");
        config.iterations = train::TrainConfig::fromJson(parseJson(readFile(stored), stored)).iterations;
      }
      config = applyOverrides(config, *overrides);
      config.model.vocabSize = world.vocab.size();
      config.model.featureSize = world.world.imageDim();
      const navgraph::TaskSet trainTasks = navgraph::TaskSet::load(*train, world.world.graphs.get());
      std::unique_ptr<navgraph::TaskSet> valTasks;
      if (!val->empty()) valTasks = std::make_unique<navgraph::TaskSet>(navgraph::TaskSet::load(*val, world.world.graphs.get()));
      train::TrainData data;
      data.world = world.world;
      data.trainTasks = &trainTasks;
      data.valTasks = valTasks.get();
      data.train = agent::prepareEpisodes(trainTasks, *world.world.graphs, world.vocab, config.model.maxInstructionLength);
      if (valTasks) data.val = agent::prepareEpisodes(*valTasks, *world.world.graphs, world.vocab, config.model.maxInstructionLength);
      data.world.features.requireScans(data.train);
      data.world.features.requireScans(data.val);
      std::printf("training %s agent: %zu episodes, features %s (D=%d), %d iterations of batch %d -> %s\n",
                  train::policyName(config.policy).c_str(), data.train.size(),
                  !w->pixels.empty() ? (config.fineTuneCnn ? "end to end, CNN fine-tuned" : "end to end, CNN frozen")
                  : w->features.empty() ? "blind" : w->features.c_str(), config.model.featureSize, config.iterations,
                  config.batchSize, out->c_str());
      const auto s = train::trainAgent(config, data, *out, *resume, *init, !*quiet);
      std::printf("trained %d iterations in %.1f s; best val SR %.3f at iteration %d; agent: %s\n", s.iterations,
                  s.seconds, s.bestSuccess, s.bestIteration, joinPath(*out, "best.pt").c_str());
    });
  }

  // agent eval
  {
    auto* e = cmd->add_subcommand("eval", "Run an agent on a split (base, MC or ASA policy) and score it");
    auto w = std::make_shared<WorldOptions>();
    auto agentFile = std::make_shared<std::string>();
    auto tasks = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto json = std::make_shared<std::string>();
    auto policy = std::make_shared<std::string>("");
    auto opts = std::make_shared<train::EvalOptions>();
    addWorldOptions(e, *w);
    e->add_option("--agent", *agentFile, "Agent file (best.pt of a training run, or assets/agents/...)")->required();
    e->add_option("--tasks", *tasks, "R2R task file to run")->required();
    e->add_option("--policy", *policy, "base, mc or asa (default: what the agent was trained as)");
    e->add_option("--epsilon", opts->epsilon, "MC: ask when the top-two probability gap is below this")->capture_default_str();
    e->add_option("--noise", opts->noise, "Oracle answer noise C")->capture_default_str();
    e->add_option("--max-questions", opts->maxQuestions, "Questions allowed per episode")->capture_default_str();
    e->add_option("--seed", opts->seed, "Seed of the oracle's noise")->capture_default_str();
    e->add_option("--out", *out, "Write R2R trajectories (with ask events) here");
    e->add_option("--json", *json, "Write the summary and per-episode scores here");
    auto logFile = std::make_shared<std::string>();
    e->add_option("--log", *logFile, "Write the interaction log (JSON lines: states, questions, answers) here");
    e->callback([=] {
      World world = loadWorld(*w);
      auto loaded = agent::loadAgent(*agentFile);
      checkAgentMatches(loaded, world, *agentFile);
      train::EvalOptions o = *opts;
      o.policy = train::parsePolicy(policy->empty() ? loaded.meta.value("policy", std::string("base")) : *policy);
      if (o.policy == train::Policy::ASA && loaded.meta.value("policy", std::string("base")) != "asa") {
        throw InvalidArgument("--policy asa needs an agent trained as ASA (" + *agentFile + " is " +
                              loaded.meta.value("policy", std::string("base")) + ")");
      }
      const navgraph::TaskSet ts = navgraph::TaskSet::load(*tasks, world.world.graphs.get());
      const auto eps = agent::prepareEpisodes(ts, *world.world.graphs, world.vocab,
                                              loaded.model->config().maxInstructionLength);
      world.world.features.requireScans(eps);
      Stopwatch clock;
      const auto r = train::evaluateAgent(loaded.model, world.world, eps, ts, o);
      printSummary(train::policyName(o.policy), r.summary);
      std::printf("(%.1f s)\n", clock.seconds());
      if (!out->empty()) navgraph::writeTrajectories(*out, r.trajectories);
      if (!json->empty()) writeFileAtomic(*json, navgraph::scoresToJson(r.summary, r.scores));
      if (!logFile->empty()) navgraph::writeInteractionLog(*logFile, train::interactionLog(r, ts, train::policyName(o.policy)));
    });
  }
}

}  // namespace justask::app
