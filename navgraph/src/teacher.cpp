#include "justask/navgraph/teacher.h"

#include <cmath>

#include "justask/core/error.h"

namespace justask::navgraph {

LowLevelAction shortestPathAction(const SimState& state, int goal) {
  const NavGraph& g = *state.graph;
  const int here = state.location->index;
  if (here == goal) return {0, 0, 0};
  const int next = g.nextHop(here, goal);
  if (next < 0) {
    throw InvalidArgument("no path from '" + state.location->id + "' to '" + g.viewpoint(goal).id +
                          "' in scan '" + g.scan() + "'");
  }
  const int level = state.viewIndex / kHeadingCount;  // 0 down, 1 horizon, 2 up
  const double thirty = kPi / 6.0;
  const auto& nav = state.navigableLocations;
  for (size_t i = 1; i < nav.size(); ++i) {
    if (nav[i].viewpoint->index != next) continue;
    if (nav[i].relHeading > thirty) return {0, 1, 0};
    if (nav[i].relHeading < -thirty) return {0, -1, 0};
    if (nav[i].relElevation > thirty && level < 2) return {0, 0, 1};
    if (nav[i].relElevation < -thirty && level > 0) return {0, 0, -1};
    return {int(i), 0, 0};
  }
  // Not in view: level the camera first, then turn the shorter way round.
  if (level == 0) return {0, 0, 1};
  if (level == 2) return {0, 0, -1};
  const Vec3& a = state.location->position;
  const Vec3& b = g.viewpoint(next).position;
  double target = std::atan2(b.x() - a.x(), b.y() - a.y());  // heading convention: from +y, clockwise
  if (target < 0) target += 2 * kPi;
  const double diff = state.heading - target;
  if ((diff > 0 && diff < kPi) || (diff < 0 && -diff > kPi)) return {0, -1, 0};
  return {0, 1, 0};
}

}  // namespace justask::navgraph
