// `justask agent train|eval`: the EnvDrop base agent and the Just Ask asking agents
// (train/runs.h does the work).

#include <cstdio>
#include <memory>

#include "agent_setup.h"
#include "commands.h"
#include "justask/train/runs.h"

namespace justask::app {

namespace {

void printSummary(const std::string& label, const tasks::MetricSummary& s) {
  std::printf("%-22s episodes %zu  SR %.3f  SPL %.3f  NE %.2f  OSR %.3f  TL %.2f  nDTW %.3f  questions %.2f  ask%% %.1f"
              "  wrong answers %.2f  at goal %.2f\n",
              label.c_str(), s.episodes, s.successRate, s.spl, s.navError, s.oracleSuccessRate, s.length, s.ndtw,
              s.questions, 100 * s.askPercentage, s.wrongAnswers, s.questionsAtGoal);
}

void addTrain(CLI::App* cmd) {
  auto* t = cmd->add_subcommand("train", "Train a base or ASA agent (imitation + A2C, EnvDrop defaults)");
  auto w = std::make_shared<WorldOptions>();
  auto run = std::make_shared<train::AgentTrainRun>();
  auto configFile = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  auto overrides = std::make_shared<TrainOverrides>();
  addWorldOptions(t, *w);
  t->add_option("--train", run->train, "R2R training task file")->required();
  t->add_option("--val", run->val, "R2R validation task file (best checkpoint by its SR)");
  t->add_option("--out", run->out, "Run folder (config.json, log.jsonl, log.csv, checkpoint.pt, best.pt, last.pt)")
      ->required();
  t->add_option("--config", *configFile, "JSON training config (keys of docs/FORMATS.md); flags override it");
  t->add_option("--init", run->init, "Start from the weights of this agent file (e.g. ASA from a base agent)");
  t->add_flag("--resume", run->resume, "Continue the run in --out from its checkpoint");
  t->add_flag("--quiet", *quiet, "No progress bar");
  addTrainOverrides(t, *overrides);
  t->callback([=] {
    const World world = train::loadWorld(*w);
    const train::TrainConfig config = applyOverrides(train::startConfig(*configFile, run->out, run->resume), *overrides);
    run->progress = !*quiet;
    train::runAgentTraining(world, config, *run);
  });
}

void addEval(CLI::App* cmd) {
  auto* e = cmd->add_subcommand("eval", "Run an agent on a split (base, MC or ASA policy) and score it");
  auto w = std::make_shared<WorldOptions>();
  auto run = std::make_shared<train::AgentEvalRun>();
  train::EvalOptions& o = run->options;
  addWorldOptions(e, *w);
  e->add_option("--agent", run->agent, "Agent file (best.pt of a training run, or assets/agents/...)")->required();
  e->add_option("--tasks", run->tasks, "R2R task file to run")->required();
  e->add_option("--policy", run->policy, "base, mc or asa (default: what the agent was trained as)");
  e->add_option("--epsilon", o.epsilon, "MC: ask when the top-two probability gap is below this")->capture_default_str();
  e->add_option("--noise", o.noise, "Oracle answer noise C")->capture_default_str();
  e->add_option("--max-questions", o.maxQuestions, "Questions allowed per episode")->capture_default_str();
  e->add_option("--seed", o.seed, "Seed of the oracle's noise")->capture_default_str();
  e->add_option("--out", run->out, "Write R2R trajectories (with ask events) here");
  e->add_option("--json", run->json, "Write the summary and per-episode scores here");
  e->add_option("--log", run->log, "Write the interaction log (JSON lines: states, questions, answers) here");
  e->callback([=] {
    const auto r = train::runAgentEval(train::loadWorld(*w), *run);
    printSummary(train::policyName(r.policy), r.result.summary);
    std::printf("(%.1f s)\n", r.seconds);
  });
}

}  // namespace

void addAgentCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("agent", "Train and evaluate navigation agents (EnvDrop base, MC, ASA)");
  cmd->require_subcommand(1);
  addTrain(cmd);
  addEval(cmd);
}

}  // namespace justask::app
