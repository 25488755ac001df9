#pragma once
// R2R-style tasks for any scene with a navigation graph: paths of 4 to 6 edges and 5 to 20 m,
// a start heading, and instructions generated from what the path really passes (rooms left
// and entered, salient objects seen along the way and near the goal, turns, stairs).

#include <cstdint>
#include <string>
#include <vector>

#include "justask/navgraph/nav_graph.h"
#include "justask/scene/ray_caster.h"
#include "justask/scene/scene.h"
#include "justask/tasks/r2r_tasks.h"

namespace justask::tasks {

struct TaskGenOptions {
  int paths = 40;                ///< paths to sample in the scan
  int minEdges = 4, maxEdges = 6;
  double minLength = 5.0, maxLength = 20.0;  ///< metres
  int instructionsPerPath = 3;
  double vagueShare = 0.1;       ///< share of deliberately vague instructions
  double objectRadius = 2.5;     ///< objects within this distance of a path viewpoint can be named, metres
  uint64_t seed = 1;
};

/// What an instruction names: a room or an object of the scene.
struct Mention {
  enum Kind { Room, Object } kind = Room;
  int index = 0;  ///< into Scene::rooms or Scene::objects
};

/// A generated path with its instructions and, per instruction, what it names.
struct GeneratedTask {
  R2RTask task;
  std::vector<std::vector<Mention>> mentions;  ///< one list per instruction
  std::vector<bool> vague;                     ///< per instruction: deliberately vague
};

/// Samples tasks on `graph` (viewpoints of `scene`, which gives rooms and objects; `rays`
/// over the same scene decides what is visible). Path ids are firstPathId, firstPathId + 1...
/// Deterministic from options.seed. Throws InvalidArgument when the graph has no path that
/// fits the length limits.
std::vector<GeneratedTask> generateTasks(const navgraph::NavGraph& graph, const scene::Scene& scene,
                                         const scene::RayCaster& rays, const TaskGenOptions& options,
                                         int firstPathId);

/// The room containing a floor point (x, y, floor z), or -1.
int roomAt(const scene::Scene& scene, double x, double y, double floorZ);

}  // namespace justask::tasks
