#pragma once
// What the agents see and who answers their questions: episodes resolved to graph indices,
// per-viewpoint image features, and the (noisy) shortest-path oracle of Just Ask.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "justask/features/feature_store.h"
#include "justask/navgraph/candidates.h"
#include "justask/navgraph/nav_graph.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/tasks/tokenizer.h"

namespace justask::agent {

/// One instruction of a task, resolved to graph indices and token ids.
struct EnvEpisode {
  std::string instrId;
  int scan = 0;              ///< NavGraphSet index
  std::vector<int> path;     ///< ground-truth viewpoint indices, start to goal
  double heading = 0;        ///< start heading, radians
  std::vector<int64_t> tokens;  ///< encodeSentence ids, padded to the maximum length
  int length = 0;            ///< tokens up to and including <EOS>
  int start() const { return path.front(); }
  int goal() const { return path.back(); }
};

/// Every episode of `tasks` (tasks without a goal are refused with InvalidArgument naming
/// the path id), tokenized with `vocab`.
std::vector<EnvEpisode> prepareEpisodes(const tasks::TaskSet& tasks, const navgraph::NavGraphSet& graphs,
                                        const tasks::Vocab& vocab, int maxLength = 80);

/// Image features per (scan, viewpoint) index, looked up from a FeatureStore; blind when
/// constructed without one (dim 0).
class ViewFeatureTable {
 public:
  ViewFeatureTable() = default;
  /// Indexes `store` against `graphs` (the store must outlive the table).
  ViewFeatureTable(const features::FeatureStore& store, const navgraph::NavGraphSet& graphs);
  int dim() const { return dim_; }
  bool blind() const { return dim_ == 0; }
  /// The 36 x D features of a viewpoint; throws NotFound naming "<scan>_<viewpoint>" when the
  /// store has none.
  const float* get(int scan, int vp) const;
  /// Throws NotFound naming the first viewpoint of `episodes`' scans that lacks features.
  void requireScans(const std::vector<EnvEpisode>& episodes) const;

 private:
  int dim_ = 0;
  const navgraph::NavGraphSet* graphs_ = nullptr;
  std::vector<std::vector<const float*>> table_;
};

/// The Just Ask oracle: knows the agent's position and returns the next action on the
/// shortest path to the goal; with probability `noise` (C) the answer is another action
/// drawn from softmax_{i != sh}(-|theta_sh - theta_i|) over the other directions (STOP has no
/// direction: docs/FORMATS.md).
class Oracle {
 public:
  explicit Oracle(double noise = 0.0);
  double noise() const { return noise_; }
  /// Index in `cands` of the shortest-path action from `vp` to `goal`; cands.size() means
  /// STOP (at the goal). -1 when the next viewpoint on the path is not a candidate.
  static int shortestAction(const navgraph::NavGraph& graph, int vp, int goal,
                            const navgraph::CandidateList& cands);
  /// The oracle's (possibly noisy) answer, an index as shortestAction (never -1: a missing
  /// next hop falls back to the candidate nearest the goal).
  int answer(const navgraph::NavGraph& graph, int vp, int goal, const navgraph::CandidateList& cands,
             std::mt19937_64& rng) const;
  /// `right` (an index as shortestAction) as the noisy oracle gives it: with probability
  /// noise() another action (CONVENTIONS.md, docs/FORMATS.md "Oracle noise"); without noise,
  /// `right` itself and no draw from `rng`.
  int corrupt(int right, const navgraph::CandidateList& cands, std::mt19937_64& rng) const;

 private:
  double noise_;
};

}  // namespace justask::agent
