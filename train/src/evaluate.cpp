#include "justask/train/evaluate.h"

#include <algorithm>
#include <map>

#include "justask/core/error.h"
#include "justask/core/ranks.h"
#include "justask/tasks/trajectory.h"

namespace justask::train {

EvalResult evaluateAgent(agent::EnvDropModel& model, const AgentWorld& world,
                         const std::vector<agent::EnvEpisode>& episodes, const tasks::TaskSet& tasks,
                         const EvalOptions& e) {
  torch::NoGradGuard noGrad;
  const bool wasTraining = model->is_training();
  model->eval();
  RolloutOptions o;
  o.feedback = Feedback::Argmax;
  o.policy = e.policy;
  o.epsilon = e.epsilon;
  o.noise = e.noise;
  o.maxQuestions = e.maxQuestions;
  o.maxActions = e.maxActions;
  o.answerer = e.answerer;
  std::mt19937_64 rng(e.seed);
  EvalResult r;
  for (size_t b = 0; b < episodes.size(); b += size_t(e.batchSize)) {
    std::vector<const agent::EnvEpisode*> batch;
    for (size_t i = b; i < std::min(episodes.size(), b + size_t(e.batchSize)); ++i) batch.push_back(&episodes[i]);
    auto res = rollout(model, world, batch, o, rng);
    for (auto& t : res.trajectories) r.trajectories.push_back(std::move(t));
  }
  if (wasTraining) model->train();
  tasks::Evaluator ev(*world.graphs, tasks);
  r.scores = ev.scoreAll(r.trajectories, /*requireAll=*/false);
  r.summary = tasks::Evaluator::summarize(r.scores);
  return r;
}

EvalResult evaluateAgentSharded(agent::EnvDropModel& model, const AgentWorld& world,
                                const std::vector<agent::EnvEpisode>& episodes, const tasks::TaskSet& tasks,
                                const EvalOptions& e) {
  const RankInfo& rk = ranks();
  if (rk.size == 1) return evaluateAgent(model, world, episodes, tasks, e);
  const size_t per = size_t(std::max(1, e.batchSize));
  std::vector<agent::EnvEpisode> mine;
  for (size_t b = 0, k = 0; b < episodes.size(); b += per, ++k) {
    if (int(k % size_t(rk.size)) != rk.rank) continue;
    for (size_t i = b; i < std::min(episodes.size(), b + per); ++i) mine.push_back(episodes[i]);
  }
  EvalOptions eo = e;
  eo.seed = e.seed + uint64_t(rk.rank);
  const EvalResult part = evaluateAgent(model, world, mine, tasks, eo);
  std::map<std::string, tasks::Trajectory> byId;
  for (const std::string& text : allGather(tasks::trajectoriesToJson(part.trajectories)))
    for (auto& t : tasks::parseTrajectories(text, "a rank's validation trajectories")) byId[t.instrId] = std::move(t);
  EvalResult r;
  for (const auto& ep : episodes) {
    const auto it = byId.find(ep.instrId);
    if (it == byId.end()) throw Error("validation over ranks: no rank ran episode " + ep.instrId);
    r.trajectories.push_back(it->second);
  }
  tasks::Evaluator ev(*world.graphs, tasks);
  r.scores = ev.scoreAll(r.trajectories, /*requireAll=*/false);
  r.summary = tasks::Evaluator::summarize(r.scores);
  return r;
}

std::vector<tasks::InteractionRecord> interactionLog(const EvalResult& result, const tasks::TaskSet& tasks,
                                                        const std::string& policy) {
  std::vector<tasks::InteractionRecord> log;
  for (size_t i = 0; i < result.trajectories.size(); ++i) {
    const auto& t = result.trajectories[i];
    const auto* e = tasks.find(t.instrId);
    if (!e) throw InvalidArgument("interaction log: episode " + t.instrId + " is not in the tasks");
    tasks::InteractionRecord r;
    r.instrId = t.instrId;
    r.scan = tasks.task(*e).scan;
    r.instruction = tasks.instruction(*e);
    r.policy = policy;
    r.states = t.path;
    for (const auto& a : t.asks) {
      r.questions.push_back({a.step, a.viewpoint, t.path[size_t(a.step)].heading, a.answer, -1, ""});
    }
    if (i < result.scores.size() && result.scores[i].instrId == t.instrId) r.reachedGoal = result.scores[i].success;
    log.push_back(std::move(r));
  }
  return log;
}

}  // namespace justask::train
