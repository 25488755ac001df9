#include "justask/train/experiments.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "justask/core/error.h"
#include "justask/core/ranks.h"
#include "justask/core/file_util.h"
#include "justask/core/string_util.h"

namespace justask::train {

using nlohmann::json;

json resultRow(const EvalOptions& o, double askReward, const tasks::MetricSummary& s) {
  json r = {{"policy", policyName(o.policy)},
            {"noise", o.noise},
            {"episodes", s.episodes},
            {"sr", s.successRate},
            {"spl", s.spl},
            {"ne", s.navError},
            {"osr", s.oracleSuccessRate},
            {"tl", s.length},
            {"ndtw", s.ndtw},
            {"sdtw", s.sdtw},
            {"questions", s.questions},
            {"move_steps", s.moveSteps},
            {"ask_percentage", s.askPercentage},
            {"wrong_answers", s.wrongAnswers},
            {"questions_at_goal", s.questionsAtGoal}};
  if (o.policy == Policy::MC) r["epsilon"] = o.epsilon;
  if (o.policy == Policy::ASA) r["ask_reward"] = askReward;
  return r;
}

json mcSweep(agent::EnvDropModel& base, const AgentWorld& world, const std::vector<agent::EnvEpisode>& eps,
             const tasks::TaskSet& tasks, const std::vector<double>& epsilons, uint64_t seed) {
  json rows = json::array();
  EvalOptions o;
  o.seed = seed;
  rows.push_back(resultRow(o, 0, evaluateAgent(base, world, eps, tasks, o).summary));
  for (double e : epsilons) {
    o.policy = Policy::MC;
    o.epsilon = e;
    rows.push_back(resultRow(o, 0, evaluateAgent(base, world, eps, tasks, o).summary));
  }
  return {{"experiment", "mc_sweep"}, {"rows", rows}};
}

json asaSweep(std::vector<std::pair<double, agent::EnvDropModel>>& agents, const AgentWorld& world,
              const std::vector<agent::EnvEpisode>& eps, const tasks::TaskSet& tasks, uint64_t seed) {
  json rows = json::array();
  for (auto& [rAsk, model] : agents) {
    EvalOptions o;
    o.seed = seed;
    o.policy = Policy::ASA;
    rows.push_back(resultRow(o, rAsk, evaluateAgent(model, world, eps, tasks, o).summary));
  }
  return {{"experiment", "asa_sweep"}, {"rows", rows}};
}

NoiseSweepAsa NoiseSweepAsa::of(const agent::LoadedAgent& a) {
  const json& tc = a.meta.value("train_config", json::object());
  return {tc.value("ask_reward", 0.1), tc.value("noise", 0.0), a.model};
}

json noiseSweep(agent::EnvDropModel& base, double epsilon, NoiseSweepAsa& asa, std::vector<NoiseSweepAsa>& underNoise,
                const AgentWorld& world, const std::vector<agent::EnvEpisode>& eps, const tasks::TaskSet& tasks,
                const std::vector<double>& noises, uint64_t seed) {
  json rows = json::array();
  for (double c : noises) {
    EvalOptions o;
    o.seed = seed;
    o.policy = Policy::MC;
    o.epsilon = epsilon;
    o.noise = c;
    rows.push_back(resultRow(o, 0, evaluateAgent(base, world, eps, tasks, o).summary));
    o.policy = Policy::ASA;
    auto asaRow = [&](NoiseSweepAsa& a) {
      json row = resultRow(o, a.askReward, evaluateAgent(a.model, world, eps, tasks, o).summary);
      row["trained_noise"] = a.trainedNoise;
      return row;
    };
    rows.push_back(asaRow(asa));
    for (auto& a : underNoise) {
      if (std::fabs(a.trainedNoise - c) > 1e-9) continue;
      rows.push_back(asaRow(a));
      rows.back()["under_noise"] = true;
    }
  }
  return {{"experiment", "noise_sweep"}, {"rows", rows}};
}

TrainConfig asaConfigFromBase(const json& baseTrainConfig) {
  TrainConfig cfg = TrainConfig::fromJson(baseTrainConfig);
  cfg.policy = Policy::ASA;
  const TrainConfig defaults;
  cfg.askImitation = defaults.askImitation;
  cfg.askImitationGap = defaults.askImitationGap;
  return cfg;
}

std::string trainExperimentAsa(const AgentWorld& world, const tasks::Vocab& vocab, const tasks::TaskSet& tasks,
                               const std::string& base, const std::string& run, int iterations, double minutes,
                               const std::function<void(TrainConfig&)>& setup) {
  const std::string last = joinPath(run, "last.pt");
  const bool resume = std::filesystem::exists(joinPath(run, "checkpoint.pt"));
  if (std::filesystem::exists(last) && !resume) return last;
  TrainConfig cfg = asaConfigFromBase(agent::loadAgent(base).meta.value("train_config", json::object()));
  cfg.iterations = iterations;
  cfg.maxMinutes = minutes;
  setup(cfg);
  TrainData data;
  data.world = world;
  data.trainTasks = &tasks;
  data.train = agent::prepareEpisodes(tasks, *world.graphs, vocab);
  const auto s = trainAgent(cfg, data, run, resume, resume ? "" : base, true);
  if (ranks().rank == 0) std::printf("%s: %d iterations, %.0f s\n", run.c_str(), s.iterations, s.seconds);
  return last;
}

std::vector<double> parseNumberList(const std::string& text, const std::string& what) {
  std::vector<double> out;
  for (const std::string& item : splitList(text, ',', false)) {
    try {
      size_t used = 0;
      out.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InvalidArgument(what + ": '" + item + "' is not a number (expected a list like 0.1,0.2)");
    }
  }
  if (out.empty()) throw InvalidArgument(what + ": empty list");
  return out;
}

}  // namespace justask::train
