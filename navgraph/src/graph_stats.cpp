#include "justask/navgraph/graph_stats.h"

#include <algorithm>
#include <cstdio>
#include <vector>

namespace justask::navgraph {

GraphStats computeGraphStats(const NavGraphSet& graphs) {
  GraphStats st;
  st.scans = graphs.size();
  double length = 0;
  size_t degreeSum = 0;
  for (int s = 0; s < graphs.size(); ++s) {
    const NavGraph& g = graphs.at(s);
    st.viewpoints += g.size();
    st.included += g.numIncluded();
    st.edges += g.edges().size();
    for (const auto& e : g.edges()) length += e.weight;
    std::vector<int> component(size_t(g.size()), -1);
    for (int v = 0; v < g.size(); ++v) {
      if (!g.viewpoint(v).included) continue;
      const int degree = int(g.neighbors(v).size());
      degreeSum += size_t(degree);
      st.maxDegree = std::max(st.maxDegree, degree);
      if (degree == 0) ++st.isolated;
      if (component[size_t(v)] >= 0) continue;
      // Flood fill one component.
      component[size_t(v)] = st.components;
      std::vector<int> stack{v};
      while (!stack.empty()) {
        const int u = stack.back();
        stack.pop_back();
        for (const auto& nb : g.neighbors(u)) {
          if (component[size_t(nb.index)] < 0) {
            component[size_t(nb.index)] = st.components;
            stack.push_back(nb.index);
          }
        }
      }
      ++st.components;
    }
  }
  st.meanEdge = st.edges ? length / double(st.edges) : 0.0;
  st.meanDegree = st.included ? double(degreeSum) / double(st.included) : 0.0;
  return st;
}

std::string formatGraphStats(const GraphStats& st) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "scans %d\nviewpoints %d (%d included)\nedges %zu, mean length %.3f m\n"
                "degree mean %.2f, max %d\nconnected components %d (%d isolated viewpoints)\n",
                st.scans, st.viewpoints, st.included, st.edges, st.meanEdge, st.meanDegree,
                st.maxDegree, st.components, st.isolated);
  return buf;
}

}  // namespace justask::navgraph
