#pragma once
// Drawing R2R-like shortest paths on a navigation graph: the sampler shared by the task
// generator (`tasks generate`) and the pre-exploration paths (`tasks sample`).

#include <random>
#include <set>
#include <utility>
#include <vector>

#include "justask/navgraph/nav_graph.h"

namespace justask::tasks {

/// R2R's path limits: 4 to 6 edges and 5 to 20 m.
struct PathLimits {
  int minEdges = 4, maxEdges = 6;
  double minLength = 5.0, maxLength = 20.0;  ///< geodesic metres
};

/// Draws a start uniformly from `starts`, then a goal uniformly among the included
/// viewpoints whose shortest path from the start fits `limits` and whose (start, goal) pair
/// is not in `used`. Returns {start, goal}, or {-1, -1} when that start has no such goal.
/// Consumes `rng` the same way on every call: one draw for the start, one for the goal.
std::pair<int, int> drawShortestPath(const navgraph::NavGraph& graph, const std::vector<int>& starts, const PathLimits& limits,
                                     const std::set<std::pair<int, int>>& used, std::mt19937_64& rng);

}  // namespace justask::tasks
