#pragma once
// Small synthetic navigation graphs and tasks, made from a seed: a grid of rooms with
// viewpoints about 2 m apart joined through single doorways. Used by the demo and tests until
// the procedural houses (scene issue) exist; not a substitute for real scans.

#include <cstdint>
#include <memory>
#include <string>

#include "justask/navgraph/nav_graph.h"
#include "justask/navgraph/r2r_tasks.h"

namespace justask::navgraph {

/// A connected graph of `roomsX` x `roomsY` rooms, 2 x 2 viewpoints each (plus one excluded
/// duplicate viewpoint), camera 1.5 m above the floor. Deterministic from `seed`.
std::shared_ptr<const NavGraph> makeSyntheticGraph(const std::string& scan, uint64_t seed,
                                                   int roomsX = 3, int roomsY = 2);

/// Samples `count` R2R-style tasks on `graph`: shortest paths of 4 to 6 edges, a random
/// start heading, and one plain instruction each that names the number of moves.
void sampleSyntheticTasks(const NavGraph& graph, int count, uint64_t seed, TaskSet& tasks,
                          int firstPathId);

}  // namespace justask::navgraph
