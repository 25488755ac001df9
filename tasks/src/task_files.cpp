#include "justask/tasks/task_files.h"

#include <memory>
#include <set>

#include "justask/core/error.h"
#include "justask/core/string_util.h"
#include "justask/scene/mesh_io.h"
#include "justask/scene/ray_caster.h"

namespace justask::tasks {

TaskSet generateTaskSet(const std::string& mesh, const std::string& graphFile, const TaskGenOptions& options,
                        int firstPathId, bool yUp) {
  scene::LoadOptions lo;
  lo.yUp = yUp;
  auto sc = scene::loadScene(mesh, lo);
  auto graph = navgraph::NavGraph::loadFile(graphFile);
  const scene::RayCaster rays(sc);
  TaskSet set;
  for (const auto& t : generateTasks(*graph, *sc, rays, options, firstPathId)) set.add(t.task);
  return set;
}

AugmentedTaskSet augmentedTaskSet(const std::string& logFile, const std::string& graphsDir, size_t size) {
  const auto records = readInteractionLog(logFile);
  std::unique_ptr<navgraph::NavGraphSet> g;
  if (!graphsDir.empty()) {
    std::set<std::string> scans;
    for (const auto& r : records) scans.insert(r.scan);
    g = std::make_unique<navgraph::NavGraphSet>(navgraph::NavGraphSet::load(graphsDir, {scans.begin(), scans.end()}));
  }
  TaskSet tasks = augmentedTasks(records, size, g.get());
  if (size > 0 && tasks.episodes().size() < size) {
    throw InvalidArgument("--size " + std::to_string(size) + ": the log " + logFile + " has only " +
                          std::to_string(tasks.episodes().size()) + " usable episodes");
  }
  return {std::move(tasks), records.size()};
}

SampledTaskSet sampledTaskSet(const std::string& graphsDir, const std::string& scansFrom,
                              const std::vector<std::string>& excludeFiles, const PathSampleOptions& options) {
  const std::vector<std::string> scans = TaskSet::load(scansFrom).scans();
  const auto graphs = navgraph::NavGraphSet::load(graphsDir, scans);
  TaskSet excluded;
  for (const auto& f : excludeFiles) {
    const TaskSet ex = TaskSet::load(f, &graphs);
    for (const auto& t : ex.tasks()) excluded.add(t);
  }
  return {samplePaths(graphs, scans, options, excluded), scans.size(), excluded.tasks().size()};
}

ScanFilter filterByScans(const TaskSet& tasks, const std::string& file, const std::vector<std::string>& scans) {
  const std::set<std::string> take(scans.begin(), scans.end());
  std::set<std::string> present;
  ScanFilter f;
  for (const auto& t : tasks.tasks()) {
    present.insert(t.scan);
    (take.count(t.scan) ? f.in : f.rest).add(t);
  }
  for (const auto& s : take) {
    if (!present.count(s)) f.missing.push_back(s);
  }
  if (f.in.tasks().empty()) throw InvalidArgument("--scans: no task of " + file + " is in scans " + joinList(f.missing));
  return f;
}

}  // namespace justask::tasks
