#pragma once
// Task files from files: what `justask tasks generate|augment|sample|filter` do, for any caller
// (the command line, the Python module, the web app). Errors name the file and the flag the
// value comes from.

#include <cstddef>
#include <string>
#include <vector>

#include "justask/tasks/exploration.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/tasks/task_generator.h"

namespace justask::tasks {

/// Tasks for a scan: paths sampled on the graph in `graphFile` with instructions from the mesh
/// `mesh` (its _semantic.json or .house beside it gives rooms and objects; `yUp` for a y-up
/// GLB), path ids from `firstPathId`.
TaskSet generateTaskSet(const std::string& mesh, const std::string& graphFile, const TaskGenOptions& options,
                        int firstPathId, bool yUp = false);

/// Training tasks from the interaction log `logFile` (augmentedTasks; with `graphsDir` every
/// step is checked to be an edge of the logged scans' graphs). `size` > 0 keeps the first
/// `size` usable episodes and refuses (InvalidArgument) a log with fewer.
struct AugmentedTaskSet {
  TaskSet tasks;
  size_t loggedEpisodes = 0;  ///< records in the log
};
AugmentedTaskSet augmentedTaskSet(const std::string& logFile, const std::string& graphsDir, size_t size);

/// Pre-exploration paths (samplePaths) in the scans of the task file `scansFrom`, none of the
/// paths of the task files `excludeFiles`.
struct SampledTaskSet {
  TaskSet paths;
  size_t scans = 0;     ///< in the new environment
  size_t excluded = 0;  ///< paths of the excluded files
};
SampledTaskSet sampledTaskSet(const std::string& graphsDir, const std::string& scansFrom,
                              const std::vector<std::string>& excludeFiles, const PathSampleOptions& options);

/// The tasks of `tasks` (read from `file`) in `scans` and the others. InvalidArgument (naming
/// `file` and the scans) when none is in them; `missing` lists the scans without a task.
struct ScanFilter {
  TaskSet in, rest;
  std::vector<std::string> missing;
};
ScanFilter filterByScans(const TaskSet& tasks, const std::string& file, const std::vector<std::string>& scans);

}  // namespace justask::tasks
