#pragma once
// The R2R teacher in the low-level action space: the next action on a shortest path to a
// goal for a discretized-mode simulator state (turn towards the next viewpoint, then move).

#include "justask/navgraph/simulator.h"

namespace justask::navgraph {

/// A MatterSim action: navigable index and heading / elevation change (radians; in
/// discretized mode only the sign counts).
struct LowLevelAction {
  int index = 0;
  double heading = 0;
  double elevation = 0;
  /// (0, 0, 0): the R2R "stop" (do nothing).
  bool isStop() const { return index == 0 && heading == 0 && elevation == 0; }
};

/// The next action from `state` towards viewpoint `goal` (an index in state.graph):
/// stop at the goal; move when the next viewpoint is navigable and within 30 degrees of the
/// view centre; else turn or tilt towards it. Throws InvalidArgument when the goal is
/// unreachable.
LowLevelAction shortestPathAction(const SimState& state, int goal);

}  // namespace justask::navgraph
