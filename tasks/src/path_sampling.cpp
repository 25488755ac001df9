#include "justask/tasks/path_sampling.h"

namespace justask::tasks {

std::pair<int, int> drawShortestPath(const navgraph::NavGraph& g, const std::vector<int>& starts, const PathLimits& limits,
                                     const std::set<std::pair<int, int>>& used, std::mt19937_64& rng) {
  const int s = starts[std::uniform_int_distribution<size_t>(0, starts.size() - 1)(rng)];
  std::vector<int> goals;
  for (int t : starts) {
    if (t == s || used.count({s, t})) continue;
    const double d = g.distance(s, t);
    if (!(d >= limits.minLength && d <= limits.maxLength)) continue;
    const size_t edges = g.shortestPath(s, t).size() - 1;
    if (int(edges) >= limits.minEdges && int(edges) <= limits.maxEdges) goals.push_back(t);
  }
  if (goals.empty()) return {-1, -1};
  return {s, goals[std::uniform_int_distribution<size_t>(0, goals.size() - 1)(rng)]};
}

}  // namespace justask::tasks
