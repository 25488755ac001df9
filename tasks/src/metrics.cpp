#include "justask/tasks/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "justask/core/error.h"

namespace justask::tasks {

Evaluator::Evaluator(const navgraph::NavGraphSet& graphs, const TaskSet& tasks, double threshold)
    : graphs_(graphs), tasks_(tasks), threshold_(threshold) {
  if (!(threshold > 0)) throw InvalidArgument("success threshold must be positive");
}

double Evaluator::ndtw(const navgraph::NavGraph& graph, const std::vector<int>& path,
                       const std::vector<int>& reference, double threshold) {
  if (path.empty() || reference.empty()) return 0.0;
  const size_t n = path.size(), m = reference.size();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> prev(m + 1, inf), cur(m + 1, inf);
  prev[0] = 0;
  for (size_t i = 1; i <= n; ++i) {
    cur[0] = inf;
    for (size_t j = 1; j <= m; ++j) {
      const double best = std::min({prev[j], cur[j - 1], prev[j - 1]});
      cur[j] = graph.distance(path[i - 1], reference[j - 1]) + best;
    }
    std::swap(prev, cur);
  }
  return std::exp(-prev[m] / (threshold * double(m)));
}

EpisodeScore Evaluator::score(const Trajectory& t) const {
  const Episode* ep = tasks_.find(t.instrId);
  if (!ep) throw InvalidArgument("trajectory " + t.instrId + ": no such episode in the task file");
  const R2RTask& task = tasks_.task(*ep);
  if (!task.hasGoal()) {
    throw InvalidArgument("trajectory " + t.instrId + ": the task has no goal (start-only test file), cannot score");
  }
  const navgraph::NavGraph& g = graphs_.get(task.scan);
  if (t.path.empty()) throw InvalidArgument("trajectory " + t.instrId + ": empty");
  if (t.path[0].viewpoint != task.path[0]) {
    throw InvalidArgument("trajectory " + t.instrId + ": starts at '" + t.path[0].viewpoint +
                          "' but the episode starts at '" + task.path[0] + "'");
  }
  std::vector<int> path;
  path.reserve(t.path.size());
  for (size_t k = 0; k < t.path.size(); ++k) {
    const int v = g.find(t.path[k].viewpoint);
    if (v < 0) {
      throw InvalidArgument("trajectory " + t.instrId + ": entry " + std::to_string(k) +
                            ": unknown viewpoint '" + t.path[k].viewpoint + "' in scan '" + task.scan + "'");
    }
    if (!path.empty() && path.back() != v && !g.adjacent(path.back(), v)) {
      throw InvalidArgument("trajectory " + t.instrId + ": entry " + std::to_string(k) + ": moves from '" +
                            g.viewpoint(path.back()).id + "' to '" + t.path[k].viewpoint +
                            "', which no graph edge joins");
    }
    path.push_back(v);
  }
  for (const AskEvent& a : t.asks) {
    if (a.step < 0 || size_t(a.step) >= t.path.size()) {
      throw InvalidArgument("trajectory " + t.instrId + ": ask at step " + std::to_string(a.step) +
                            " outside the trajectory");
    }
  }
  std::vector<int> reference;
  for (const auto& id : task.path) reference.push_back(g.index(id));
  const int goal = reference.back();

  EpisodeScore s;
  s.instrId = t.instrId;
  s.navError = g.distance(path.back(), goal);
  s.oracleError = std::numeric_limits<double>::infinity();
  for (int v : path) s.oracleError = std::min(s.oracleError, g.distance(v, goal));
  for (size_t k = 1; k < path.size(); ++k) s.length += g.distance(path[k - 1], path[k]);
  s.shortest = g.distance(reference.front(), goal);
  s.success = s.navError < threshold_;
  s.oracleSuccess = s.oracleError < threshold_;
  s.spl = s.success ? s.shortest / std::max({s.shortest, s.length, 0.01}) : 0.0;
  // nDTW over the visited viewpoints: turning in place repeats an entry, not a node.
  std::vector<int> nodes;
  for (int v : path) {
    if (nodes.empty() || nodes.back() != v) nodes.push_back(v);
  }
  s.ndtw = ndtw(g, nodes, reference, threshold_);
  s.sdtw = s.success ? s.ndtw : 0.0;
  s.steps = int(path.size()) - 1;
  s.moves = int(nodes.size()) - 1;
  s.questions = int(t.asks.size());
  for (const AskEvent& a : t.asks) {
    const int at = path[size_t(a.step)];
    if (at == goal) ++s.questionsAtGoal;
    if (a.answer.empty()) continue;
    const int to = g.find(a.answer);
    if (to < 0) {
      throw InvalidArgument("trajectory " + t.instrId + ": ask at step " + std::to_string(a.step) +
                            ": unknown answer viewpoint '" + a.answer + "' in scan '" + task.scan + "'");
    }
    const bool right = to == at ? at == goal
                                : at != goal && g.distance(at, to) + g.distance(to, goal) <= g.distance(at, goal) + 1e-6;
    if (!right) ++s.wrongAnswers;
  }
  return s;
}

std::vector<EpisodeScore> Evaluator::scoreAll(const std::vector<Trajectory>& ts, bool requireAll) const {
  std::vector<EpisodeScore> out;
  out.reserve(ts.size());
  std::unordered_set<std::string> seen;
  for (const auto& t : ts) {
    if (!seen.insert(t.instrId).second) throw InvalidArgument("trajectory " + t.instrId + ": given twice");
    out.push_back(score(t));
  }
  if (requireAll) {
    std::vector<std::string> missing;
    for (const auto& e : tasks_.episodes()) {
      if (!seen.count(e.instrId)) missing.push_back(e.instrId);
    }
    if (!missing.empty()) {
      std::string msg = std::to_string(missing.size()) + " episode(s) of the task file have no trajectory, e.g.";
      for (size_t k = 0; k < std::min<size_t>(3, missing.size()); ++k) msg += " " + missing[k];
      throw InvalidArgument(msg);
    }
  }
  return out;
}

std::vector<EpisodeScore> Evaluator::scoreFile(const std::string& path, bool requireAll) const {
  const auto trajectories = readTrajectories(path);
  try {
    return scoreAll(trajectories, requireAll);
  } catch (const InvalidArgument& e) {
    throw FormatError(path, "scoring", e.what());
  }
}

MetricSummary Evaluator::summarize(const std::vector<EpisodeScore>& scores) {
  MetricSummary m;
  m.episodes = scores.size();
  if (scores.empty()) return m;
  double asks = 0, moves = 0;
  for (const auto& s : scores) {
    m.wrongAnswers += s.wrongAnswers;
    m.questionsAtGoal += s.questionsAtGoal;
    m.navError += s.navError;
    m.oracleError += s.oracleError;
    m.successRate += s.success;
    m.oracleSuccessRate += s.oracleSuccess;
    m.length += s.length;
    m.spl += s.spl;
    m.ndtw += s.ndtw;
    m.sdtw += s.sdtw;
    m.steps += s.steps;
    asks += s.questions;
    moves += s.moves;
  }
  const double n = double(scores.size());
  for (double* x : {&m.navError, &m.oracleError, &m.successRate, &m.oracleSuccessRate, &m.length,
                    &m.spl, &m.ndtw, &m.sdtw, &m.steps, &m.wrongAnswers, &m.questionsAtGoal}) {
    *x /= n;
  }
  m.questions = asks / n;
  m.moveSteps = moves / n;
  m.askPercentage = (asks + moves) > 0 ? asks / (asks + moves) : 0.0;
  return m;
}

nlohmann::json summaryJson(const MetricSummary& m) {
  return {{"episodes", m.episodes},
          {"nav_error", m.navError},
          {"oracle_error", m.oracleError},
          {"success_rate", m.successRate},
          {"oracle_success_rate", m.oracleSuccessRate},
          {"trajectory_length", m.length},
          {"spl", m.spl},
          {"ndtw", m.ndtw},
          {"sdtw", m.sdtw},
          {"steps", m.steps},
          {"questions", m.questions},
          {"move_steps", m.moveSteps},
          {"ask_percentage", m.askPercentage},
          {"wrong_answers", m.wrongAnswers},
          {"questions_at_goal", m.questionsAtGoal}};
}

nlohmann::json scoreJson(const EpisodeScore& s) {
  return {{"instr_id", s.instrId}, {"nav_error", s.navError}, {"oracle_error", s.oracleError},
          {"trajectory_length", s.length}, {"shortest_length", s.shortest},
          {"success", s.success}, {"oracle_success", s.oracleSuccess}, {"spl", s.spl},
          {"ndtw", s.ndtw}, {"sdtw", s.sdtw}, {"steps", s.steps}, {"moves", s.moves},
          {"questions", s.questions}, {"wrong_answers", s.wrongAnswers},
          {"questions_at_goal", s.questionsAtGoal}};
}

std::string scoresToJson(const MetricSummary& m, const std::vector<EpisodeScore>& scores) {
  using nlohmann::json;
  json j;
  j["summary"] = summaryJson(m);
  json eps = json::array();
  for (const auto& s : scores) eps.push_back(scoreJson(s));
  j["episodes"] = std::move(eps);
  return j.dump(2) + "\n";
}

}  // namespace justask::tasks
