#pragma once
// Baseline agents of the R2R paper, run through the simulator in discretized mode with the
// R2R camera: `shortest` (teacher actions to the goal), `random` (random heading, then up to
// five moves to the most central navigable location), `stop` (stays at the start).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "justask/navgraph/nav_graph.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/tasks/trajectory.h"

namespace justask::tasks {

enum class BaselineAgent { Shortest, Random, Stop };

/// Parses "shortest", "random" or "stop"; throws InvalidArgument listing the names.
BaselineAgent parseBaselineAgent(const std::string& name);

/// Runs a baseline over every episode of `tasks`, `batchSize` episodes at a time.
/// Trajectories record the state after every action, as the R2R code does.
/// `seed` drives the random agent. The shortest agent needs tasks with goals.
std::vector<Trajectory> runBaseline(BaselineAgent agent, std::shared_ptr<const navgraph::NavGraphSet> graphs,
                                    const TaskSet& tasks, uint64_t seed = 1, int batchSize = 64);

}  // namespace justask::tasks
