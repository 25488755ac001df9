// `justask experiment mc|asa|noise` (the paper's Tables 1 and 3) and `justask report`.

#include <cstdio>
#include <filesystem>
#include <memory>

#include "agent_setup.h"
#include "commands.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"
#include "justask/train/experiments.h"
#include "justask/train/report.h"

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

agent::LoadedAgent loadChecked(const std::string& file, const World& w, const std::string& policy) {
  auto a = agent::loadAgent(file);
  checkAgentMatches(a, w, file);
  const std::string p = a.meta.value("policy", std::string("base"));
  if (!policy.empty() && p != policy) {
    throw InvalidArgument(file + ": expected an agent trained as " + policy + ", this one is " + p);
  }
  a.model->eval();
  return a;
}

void printRows(const nlohmann::json& j) {
  std::printf("%-22s %5s %6s %6s %6s %9s %6s\n", "setting", "C", "SR", "SPL", "NE", "questions", "ask%");
  for (const auto& r : j["rows"]) {
    std::string s = r["policy"].get<std::string>();
    if (r.contains("epsilon")) s += " eps=" + std::to_string(r["epsilon"].get<double>()).substr(0, 4);
    if (r.contains("ask_reward")) s += " r_ask=" + std::to_string(r["ask_reward"].get<double>()).substr(0, 4);
    std::printf("%-22s %5.2f %6.3f %6.3f %6.2f %9.2f %6.1f\n", s.c_str(), r["noise"].get<double>(),
                r["sr"].get<double>(), r["spl"].get<double>(), r["ne"].get<double>(), r["questions"].get<double>(),
                100 * r["ask_percentage"].get<double>());
  }
}

void finish(nlohmann::json j, const ExperimentOptions& o, const std::string& agents, const std::string& command) {
  j["split"] = o.tasks;
  j["agent"] = agents;
  j["command"] = command;
  const auto parent = std::filesystem::path(o.out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  writeFileAtomic(o.out, j.dump(2) + "\n");
  printRows(j);
  std::printf("results: %s\n", o.out.c_str());
}

std::string commandLine(const CLI::App* c) {
  std::string s = "justask experiment " + c->get_name();
  for (const auto* opt : c->get_options()) {
    if (opt->count() == 0 || opt->get_name() == "--help") continue;
    for (const auto& r : opt->results()) s += " " + opt->get_name() + " " + r;
  }
  return s;
}

}  // namespace

void addExperimentCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("experiment", "The Just Ask experiments, each writing a results JSON");
  cmd->require_subcommand(1);

  {
    auto* c = cmd->add_subcommand("mc", "Model Confusion: the base agent and MC at each epsilon (Table 1)");
    auto o = std::make_shared<ExperimentOptions>();
    auto agentFile = std::make_shared<std::string>();
    auto eps = std::make_shared<std::string>("0.1,0.2,0.3,0.4,0.5");
    addCommon(c, *o);
    c->add_option("--agent", *agentFile, "Trained base agent")->required();
    c->add_option("--epsilons", *eps, "Comma-separated thresholds")->capture_default_str();
    c->callback([=] {
      World w = loadWorld(o->world);
      auto a = loadChecked(*agentFile, w, "base");
      const auto ts = navgraph::TaskSet::load(o->tasks, w.world.graphs.get());
      const auto episodes = agent::prepareEpisodes(ts, *w.world.graphs, w.vocab);
      w.world.features.requireScans(episodes);
      auto j = train::mcSweep(a.model, w.world, episodes, ts, train::parseNumberList(*eps, "--epsilons"), o->seed);
      finish(j, *o, *agentFile, commandLine(c));
    });
  }
  {
    auto* c = cmd->add_subcommand("asa", "Action Space Augmentation: one trained ASA agent per r_ask (Table 1)");
    auto o = std::make_shared<ExperimentOptions>();
    auto agents = std::make_shared<std::vector<std::string>>();
    auto base = std::make_shared<std::string>();
    auto trainTasks = std::make_shared<std::string>();
    auto rewards = std::make_shared<std::string>();
    auto runs = std::make_shared<std::string>();
    auto iterations = std::make_shared<int>(2000);
    auto minutes = std::make_shared<double>(0);
    addCommon(c, *o);
    c->add_option("--agent", *agents, "Trained ASA agent(s); r_ask is read from each file");
    c->add_option("--ask-rewards", *rewards, "Train one ASA agent per value (with --base, --train-tasks, --runs)");
    c->add_option("--base", *base, "Base agent the ASA agents start from");
    c->add_option("--train-tasks", *trainTasks, "R2R training task file for --ask-rewards");
    c->add_option("--runs", *runs, "Folder of the training runs (asa_<r_ask>/; resumed when present)");
    c->add_option("--iterations", *iterations, "Training iterations per agent")->capture_default_str();
    c->add_option("--max-minutes", *minutes, "Wall-time limit per agent (0 = none)")->capture_default_str();
    c->callback([=] {
      World w = loadWorld(o->world);
      std::vector<std::string> files = *agents;
      if (!rewards->empty()) {
        if (base->empty() || trainTasks->empty() || runs->empty()) {
          throw InvalidArgument("--ask-rewards needs --base, --train-tasks and --runs");
        }
        const auto tt = navgraph::TaskSet::load(*trainTasks, w.world.graphs.get());
        auto baseAgent = loadChecked(*base, w, "base");
        for (double r : train::parseNumberList(*rewards, "--ask-rewards")) {
          const std::string run = joinPath(*runs, "asa_" + std::to_string(r).substr(0, 4));
          if (!std::filesystem::exists(joinPath(run, "last.pt")) || std::filesystem::exists(joinPath(run, "checkpoint.pt"))) {
            train::TrainConfig cfg = train::TrainConfig::fromJson(baseAgent.meta.value("train_config", nlohmann::json::object()));
            cfg.policy = train::Policy::ASA;
            cfg.askReward = r;
            cfg.iterations = *iterations;
            cfg.maxMinutes = *minutes;
            train::TrainData data;
            data.world = w.world;
            data.trainTasks = &tt;
            data.train = agent::prepareEpisodes(tt, *w.world.graphs, w.vocab);
            const bool resume = std::filesystem::exists(joinPath(run, "checkpoint.pt"));
            const auto s = train::trainAgent(cfg, data, run, resume, resume ? "" : *base, true);
            std::printf("r_ask %.2f: %d iterations, %.0f s -> %s\n", r, s.iterations, s.seconds, run.c_str());
          }
          files.push_back(joinPath(run, "last.pt"));
        }
      }
      if (files.empty()) throw InvalidArgument("give ASA agents with --agent, or --ask-rewards to train them");
      const auto ts = navgraph::TaskSet::load(o->tasks, w.world.graphs.get());
      const auto episodes = agent::prepareEpisodes(ts, *w.world.graphs, w.vocab);
      w.world.features.requireScans(episodes);
      std::vector<std::pair<double, agent::EnvDropModel>> list;
      std::string names;
      for (const auto& f : files) {
        auto a = loadChecked(f, w, "asa");
        list.emplace_back(a.meta["train_config"].value("ask_reward", 0.1), a.model);
        names += (names.empty() ? "" : ",") + f;
      }
      finish(train::asaSweep(list, w.world, episodes, ts, o->seed), *o, names, commandLine(c));
    });
  }
  {
    auto* c = cmd->add_subcommand("noise", "Answer noise: MC and ASA for each C (Table 3)");
    auto o = std::make_shared<ExperimentOptions>();
    auto base = std::make_shared<std::string>();
    auto asa = std::make_shared<std::string>();
    auto eps = std::make_shared<double>(0.5);
    auto noises = std::make_shared<std::string>("0,0.1,0.2,0.3,0.4");
    addCommon(c, *o);
    c->add_option("--base", *base, "Trained base agent (run as MC)")->required();
    c->add_option("--asa", *asa, "Trained ASA agent")->required();
    c->add_option("--epsilon", *eps, "MC threshold")->capture_default_str();
    c->add_option("--noises", *noises, "Comma-separated C values")->capture_default_str();
    c->callback([=] {
      World w = loadWorld(o->world);
      auto b = loadChecked(*base, w, "base");
      auto a = loadChecked(*asa, w, "asa");
      const auto ts = navgraph::TaskSet::load(o->tasks, w.world.graphs.get());
      const auto episodes = agent::prepareEpisodes(ts, *w.world.graphs, w.vocab);
      w.world.features.requireScans(episodes);
      auto j = train::noiseSweep(b.model, *eps, a.model, a.meta["train_config"].value("ask_reward", 0.1), w.world,
                                 episodes, ts, train::parseNumberList(*noises, "--noises"), o->seed);
      finish(j, *o, *base + "," + *asa, commandLine(c));
    });
  }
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
