#pragma once
// Summary statistics of navigation graphs (`justask navgraph stats`).

#include <string>

#include "justask/navgraph/nav_graph.h"

namespace justask::navgraph {

/// Counts and means over a set of graphs. Lengths in metres.
struct GraphStats {
  int scans = 0;
  int viewpoints = 0;        ///< all panoramas
  int included = 0;          ///< included viewpoints
  size_t edges = 0;          ///< undirected edges between included viewpoints
  double meanEdge = 0;       ///< mean edge length
  double meanDegree = 0;     ///< mean number of neighbours of an included viewpoint
  int maxDegree = 0;
  int components = 0;        ///< connected components over all scans (isolated viewpoints count)
  int isolated = 0;          ///< included viewpoints without any edge
};

GraphStats computeGraphStats(const NavGraphSet& graphs);
/// Multi-line human-readable summary.
std::string formatGraphStats(const GraphStats& stats);

}  // namespace justask::navgraph
