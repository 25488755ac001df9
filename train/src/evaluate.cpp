#include "justask/train/evaluate.h"

#include <algorithm>

namespace justask::train {

EvalResult evaluateAgent(agent::EnvDropModel& model, const AgentWorld& world,
                         const std::vector<agent::EnvEpisode>& episodes, const navgraph::TaskSet& tasks,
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
  std::mt19937_64 rng(e.seed);
  EvalResult r;
  for (size_t b = 0; b < episodes.size(); b += size_t(e.batchSize)) {
    std::vector<const agent::EnvEpisode*> batch;
    for (size_t i = b; i < std::min(episodes.size(), b + size_t(e.batchSize)); ++i) batch.push_back(&episodes[i]);
    auto res = rollout(model, world, batch, o, rng);
    for (auto& t : res.trajectories) r.trajectories.push_back(std::move(t));
  }
  if (wasTraining) model->train();
  navgraph::Evaluator ev(*world.graphs, tasks);
  r.scores = ev.scoreAll(r.trajectories, /*requireAll=*/false);
  r.summary = navgraph::Evaluator::summarize(r.scores);
  return r;
}

}  // namespace justask::train
