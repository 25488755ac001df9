#pragma once
// The navigable locations of a camera state, with the Matterport3D simulator's rules.

#include <string>
#include <vector>

#include "justask/navgraph/nav_graph.h"

namespace justask::navgraph {

/// A viewpoint the agent may move to, relative to its camera.
struct NavigableLocation {
  const Viewpoint* viewpoint = nullptr;  ///< points into the NavGraph
  double relHeading = 0;    ///< radians, positive = to the right of the camera's heading
  double relElevation = 0;  ///< radians, up positive, relative to the camera's elevation
  double relDistance = 0;   ///< 3D distance, metres
  const std::string& id() const { return viewpoint->id; }
};

/// Fills `out` with the navigable locations of viewpoint `vp` seen with camera `heading`
/// and `elevation` (radians): index 0 is vp itself, the rest are the unobstructed included
/// viewpoints within the horizontal FOV (dot product of horizontal directions >=
/// `cosHalfHfov`), sorted by sqrt(relHeading^2 + relElevation^2). Reuses out's storage.
void computeNavigable(const NavGraph& graph, int vp, double heading, double elevation,
                      double cosHalfHfov, std::vector<NavigableLocation>& out);

}  // namespace justask::navgraph
