// `justask experiment mc|asa|noise` (the paper's Tables 1 and 3) and `justask report`.

#include <cstdio>
#include <memory>

#include "agent_setup.h"
#include "commands.h"
#include "justask/core/ranks.h"
#include "justask/core/file_util.h"
#include "justask/train/report.h"
#include "justask/train/runs.h"

namespace justask::app {

namespace {

struct ExperimentOptions {
  WorldOptions world;
  std::string tasks, out;
  uint64_t seed = 1;
};

void addCommon(CLI::App* c, ExperimentOptions& o) {
  addWorldOptions(c, o.world);
  c->add_option("--tasks", o.tasks, "R2R task file to evaluate on")->required();
  c->add_option("--out", o.out, "Results JSON to write")->required();
  c->add_option("--seed", o.seed, "Seed of the oracle's noise")->capture_default_str();
}

void printRows(const nlohmann::json& j) {
  std::printf("%-22s %5s %6s %6s %6s %9s %6s\n", "setting", "C", "SR", "SPL", "NE", "questions", "ask%");
  for (const auto& r : j["rows"]) {
    std::string s = r["policy"].get<std::string>();
    if (r.contains("method")) s = r["method"].get<std::string>() + " " + std::to_string(r["size"].get<size_t>());
    if (r.contains("epsilon")) s += " eps=" + std::to_string(r["epsilon"].get<double>()).substr(0, 4);
    if (r.contains("ask_reward")) s += " r_ask=" + std::to_string(r["ask_reward"].get<double>()).substr(0, 4);
    if (r.value("under_noise", false)) s += " trained at C";
    std::printf("%-22s %5.2f %6.3f %6.3f %6.2f %9.2f %6.1f\n", s.c_str(), r["noise"].get<double>(),
                r["sr"].get<double>(), r["spl"].get<double>(), r["ne"].get<double>(), r["questions"].get<double>(),
                100 * r["ask_percentage"].get<double>());
  }
}

void finish(const train::ExperimentResult& r, const ExperimentOptions& o, const std::string& command) {
  if (ranks().rank != 0) return;  // mpirun: the runs were spread over the ranks; rank 0 reports
  train::writeExperimentResults(r.results, o.out, o.tasks, r.agents, command);
  printRows(r.results);
  std::printf("results: %s\n", o.out.c_str());
}

std::string commandLine(const CLI::App* c) {
  std::string s = "justask experiment " + c->get_name();
  for (const auto* opt : c->get_options()) {
    if (opt->count() == 0 || opt->get_name() == "--help") continue;
    if (opt->get_expected_max() == 0) {  // a flag
      s += " " + opt->get_name();
      continue;
    }
    for (const auto& r : opt->results()) s += " " + opt->get_name() + " " + r;
  }
  return s;
}

void addMc(CLI::App* cmd) {
  auto* c = cmd->add_subcommand("mc", "Model Confusion: the base agent and MC at each epsilon (Table 1)");
  auto o = std::make_shared<ExperimentOptions>();
  auto agentFile = std::make_shared<std::string>();
  auto eps = std::make_shared<std::string>(train::kMcEpsilons);
  addCommon(c, *o);
  c->add_option("--agent", *agentFile, "Trained base agent")->required();
  c->add_option("--epsilons", *eps, "Comma-separated thresholds")->capture_default_str();
  c->callback([=] {
    finish(train::runMcExperiment(train::loadWorld(o->world), o->tasks, *agentFile, *eps, o->seed), *o, commandLine(c));
  });
}

void addAsa(CLI::App* cmd) {
  auto* c = cmd->add_subcommand("asa", "Action Space Augmentation: one trained ASA agent per r_ask (Table 1)");
  auto o = std::make_shared<ExperimentOptions>();
  auto r = std::make_shared<train::AsaExperimentRun>();
  addCommon(c, *o);
  c->add_option("--agent", r->agents, "Trained ASA agent(s); r_ask is read from each file");
  c->add_option("--ask-rewards", r->askRewards, "Train one ASA agent per value (with --base, --train-tasks, --runs)");
  c->add_option("--base", r->base, "Base agent the ASA agents start from");
  c->add_option("--train-tasks", r->trainTasks, "R2R training task file for --ask-rewards");
  c->add_option("--runs", r->runs, "Folder of the training runs (asa_<r_ask>/; resumed when present)");
  c->add_option("--iterations", r->iterations, "Training iterations per agent")->capture_default_str();
  c->add_option("--max-minutes", r->minutes, "Wall-time limit per agent (0 = none)")->capture_default_str();
  c->callback([=] {
    finish(train::runAsaExperiment(train::loadWorld(o->world), o->tasks, *r, o->seed), *o, commandLine(c));
  });
}

void addNoise(CLI::App* cmd) {
  auto* c = cmd->add_subcommand("noise", "Answer noise: MC and ASA for each C (Table 3)");
  auto o = std::make_shared<ExperimentOptions>();
  auto r = std::make_shared<train::NoiseExperimentRun>();
  addCommon(c, *o);
  c->add_option("--base", r->base, "Trained base agent (run as MC; the start of --train-noises' agents)")->required();
  c->add_option("--asa", r->asa, "Trained ASA agent (run at every C)")->required();
  c->add_option("--asa-under-noise", r->underNoise,
                "ASA agent(s) trained under answer noise, each run at the C it was trained under (read from its file)");
  c->add_option("--epsilon", r->epsilon, "MC threshold")->capture_default_str();
  c->add_option("--noises", r->noises, "Comma-separated C values")->capture_default_str();
  c->add_option("--train-noises", r->trainNoises,
                "Train one ASA agent under each C from --base, with the --asa agent's r_ask (needs --train-tasks, --runs)");
  c->add_option("--train-tasks", r->trainTasks, "R2R training task file for --train-noises");
  c->add_option("--runs", r->runs, "Folder of the training runs (asa_noise_<C>/; resumed when present)");
  c->add_option("--iterations", r->iterations, "Training iterations per agent")->capture_default_str();
  c->add_option("--max-minutes", r->minutes, "Wall-time limit per agent (0 = none)")->capture_default_str();
  c->callback([=] {
    finish(train::runNoiseExperiment(train::loadWorld(o->world), o->tasks, *r, o->seed), *o, commandLine(c));
  });
}

void addExplorationOptions(CLI::App* c, train::ExplorationExperimentRun& r) {
  c->add_option("--base", r.base, "Trained base agent (fine-tuned, and evaluated on T_b without asking)")->required();
  c->add_option("--asa", r.asa, "Trained ASA agent that explores T_a with the oracle")->required();
  c->add_option("--speaker", r.speaker, "Speaker that labels the pre-exploration paths (needed for method pre)");
  c->add_option("--runs", r.runs, "Folder of the data and fine-tuning runs (reused when present)")->required();
  c->add_option("--kind", r.kind, "Split: disjoint or random")->capture_default_str();
  c->add_option("--sizes", r.sizes, "Augmented sizes (episodes)")->capture_default_str();
  c->add_option("--methods", r.methods, "hge (imitation + A2C), hge_il (imitation only), pre (pre-exploration)")
      ->capture_default_str();
  c->add_option("--iterations", r.iterations, "Fine-tuning iterations per run")->capture_default_str();
  c->add_option("--lr", r.learningRate, "Fine-tuning learning rate")->capture_default_str();
  c->add_option("--max-minutes", r.minutes, "Wall-time limit per fine-tuning run (0 = none)")->capture_default_str();
  c->add_option("--threads", r.threads, "Torch and OpenBLAS threads (0 = their own defaults)")->capture_default_str();
  c->add_option("--explore-noise", r.exploreNoise, "Oracle answer noise C while exploring T_a")->capture_default_str();
  c->add_option("--log", r.log,
                "Interaction log of T_a to use instead of the ASA with the oracle: a person's, from "
                "`justask serve --tasks RUNS/Ta.json` (STATE/interactions.jsonl)");
  c->add_flag("--quiet", [&r](int64_t) { r.progress = false; }, "No progress bars");
}

void addExploration(CLI::App* cmd) {
  auto* c = cmd->add_subcommand("exploration",
                                "Human-guided exploration vs pre-exploration on a new environment (Figure 5)");
  auto o = std::make_shared<ExperimentOptions>();
  auto r = std::make_shared<train::ExplorationExperimentRun>();
  addWorldOptions(c, o->world);
  c->add_option("--tasks", o->tasks, "R2R task file of the new environment (split into T_a and T_b)")->required();
  c->add_option("--out", o->out, "Results JSON to write")->required();
  c->add_option("--seed", o->seed, "Seed of the split, the sampled paths, the oracle and fine-tuning")
      ->capture_default_str();
  addExplorationOptions(c, *r);
  c->callback([=] {
    finish(train::runExplorationExperiment(train::loadWorld(o->world), o->tasks, *r, o->seed), *o, commandLine(c));
  });
}

}  // namespace

void addExperimentCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("experiment", "The Just Ask experiments, each writing a results JSON");
  cmd->require_subcommand(1);
  addMc(cmd);
  addAsa(cmd);
  addNoise(cmd);
  addExploration(cmd);
}

void addReportCommand(CLI::App& app) {
  auto* c = app.add_subcommand("report", "Render a results folder as one self-contained HTML page");
  auto dir = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto title = std::make_shared<std::string>("justask results");
  c->add_option("results", *dir, "Folder with results JSON files and training runs")->required();
  c->add_option("-o,--out", *out, "HTML file to write")->required();
  c->add_option("--title", *title, "Page title")->capture_default_str();
  c->callback([=] {
    writeFileAtomic(*out, train::renderReport(*dir, *title));
    std::printf("report: %s\n", out->c_str());
  });
}

}  // namespace justask::app
