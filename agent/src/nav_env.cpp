#include "justask/agent/nav_env.h"

#include <cmath>
#include <limits>

#include "justask/core/error.h"
#include "justask/navgraph/camera.h"

namespace justask::agent {

using navgraph::CandidateList;
using navgraph::NavGraph;

std::vector<EnvEpisode> prepareEpisodes(const tasks::TaskSet& tasks, const navgraph::NavGraphSet& graphs,
                                        const tasks::Vocab& vocab, int maxLength) {
  std::vector<EnvEpisode> out;
  out.reserve(tasks.episodes().size());
  for (const auto& e : tasks.episodes()) {
    const auto& t = tasks.task(e);
    if (!t.hasGoal()) {
      throw InvalidArgument("task path_id " + t.pathId + " has no goal (a test split?): agents need start and goal");
    }
    EnvEpisode ep;
    ep.instrId = e.instrId;
    ep.scan = graphs.index(t.scan);
    const NavGraph& g = graphs.at(ep.scan);
    for (const auto& id : t.path) ep.path.push_back(g.index(id));
    ep.heading = t.heading;
    const auto ids = tasks::encodeSentence(vocab, tasks.instruction(e), maxLength);
    ep.tokens.assign(ids.begin(), ids.end());
    ep.length = 0;
    while (ep.length < int(ids.size()) && ids[size_t(ep.length)] != vocab.padIndex()) ++ep.length;
    out.push_back(std::move(ep));
  }
  return out;
}

ViewFeatureTable::ViewFeatureTable(const features::FeatureStore& store, const navgraph::NavGraphSet& graphs)
    : dim_(store.dim()), graphs_(&graphs) {
  table_.resize(size_t(graphs.size()));
  for (int s = 0; s < graphs.size(); ++s) {
    const NavGraph& g = graphs.at(s);
    table_[size_t(s)].assign(size_t(g.size()), nullptr);
    for (int v = 0; v < g.size(); ++v) {
      if (store.contains(g.scan(), g.viewpoint(v).id)) table_[size_t(s)][size_t(v)] = store.get(g.scan(), g.viewpoint(v).id);
    }
  }
}

const float* ViewFeatureTable::get(int scan, int vp) const {
  const float* p = table_[size_t(scan)][size_t(vp)];
  if (!p) {
    const NavGraph& g = graphs_->at(scan);
    throw NotFound("feature store has no features for " + features::FeatureStore::key(g.scan(), g.viewpoint(vp).id));
  }
  return p;
}

void ViewFeatureTable::requireScans(const std::vector<EnvEpisode>& episodes) const {
  if (blind()) return;
  std::vector<char> seen(table_.size(), 0);
  for (const auto& e : episodes) {
    if (seen[size_t(e.scan)]) continue;
    seen[size_t(e.scan)] = 1;
    const NavGraph& g = graphs_->at(e.scan);
    for (int v = 0; v < g.size(); ++v) {
      if (g.viewpoint(v).included) get(e.scan, v);
    }
  }
}

Oracle::Oracle(double noise) : noise_(noise) {
  if (!(noise >= 0 && noise <= 1)) throw InvalidArgument("oracle noise C must be in [0, 1], got " + std::to_string(noise));
}

int Oracle::shortestAction(const NavGraph& graph, int vp, int goal, const CandidateList& cands) {
  if (vp == goal) return int(cands.size());
  const int next = graph.nextHop(vp, goal);
  for (size_t i = 0; i < cands.size(); ++i) {
    if (cands[i].viewpoint->index == next) return int(i);
  }
  return -1;
}

int Oracle::answer(const NavGraph& graph, int vp, int goal, const CandidateList& cands, std::mt19937_64& rng) const {
  int sh = shortestAction(graph, vp, goal, cands);
  if (sh < 0) {  // fall back to the candidate nearest the goal
    double best = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < cands.size(); ++i) {
      const double d = graph.distance(cands[i].viewpoint->index, goal);
      if (d < best) best = d, sh = int(i);
    }
    if (sh < 0) sh = int(cands.size());
  }
  return corrupt(sh, cands, rng);
}

int Oracle::corrupt(int sh, const CandidateList& cands, std::mt19937_64& rng) const {
  if (noise_ <= 0 || cands.empty()) return sh;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (u(rng) >= noise_) return sh;
  // A wrong answer is another direction, weighted by its angle to the right one. STOP has no
  // direction: it is never the wrong answer to "which way?" (unless it is the only other action),
  // and when STOP is right the wrong answer is a direction weighted by its angle to straight ahead.
  const int n = int(cands.size());
  const double t0 = sh == n ? 0.0 : cands[size_t(sh)].heading;
  std::vector<double> w;
  std::vector<int> idx;
  for (int i = 0; i < n; ++i) {
    if (i == sh) continue;
    w.push_back(std::exp(-std::fabs(navgraph::wrapToPi(cands[size_t(i)].heading - t0))));
    idx.push_back(i);
  }
  if (idx.empty()) return n;  // the one move is right: the only wrong answer is STOP
  std::discrete_distribution<int> pick(w.begin(), w.end());
  return idx[size_t(pick(rng))];
}

}  // namespace justask::agent
