#pragma once
// R2R task files (`R2R_<split>.json`) and their episodes `<path_id>_<k>`.

#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include "justask/navgraph/nav_graph.h"

namespace justask::tasks {

/// One path with its instructions.
struct R2RTask {
  std::string pathId;                     ///< `path_id` (a number in R2R, kept as text)
  std::string scan;                       ///< scan id
  std::vector<std::string> path;          ///< viewpoint ids, start to goal (start only in test files)
  double heading = 0;                     ///< start heading, radians (elevation 0)
  std::vector<std::string> instructions;  ///< usually three
  double distance = std::numeric_limits<double>::quiet_NaN();  ///< `distance`, metres, if given
  /// Whether the file gives the goal (test files give only the start).
  bool hasGoal() const { return path.size() >= 2; }
};

/// One instruction of one task.
struct Episode {
  std::string instrId;      ///< "<path_id>_<k>"
  size_t task = 0;          ///< index into TaskSet::tasks()
  int instruction = 0;      ///< k
};

/// The tasks of one or more R2R files, expanded to episodes.
class TaskSet {
 public:
  /// Loads an R2R task file. When `graphs` is given, every scan and viewpoint id is
  /// checked against it. Throws FormatError naming the file, the entry and the key.
  static TaskSet load(const std::string& path, const navgraph::NavGraphSet* graphs = nullptr);
  /// Parses R2R task JSON text; `source` names it in errors.
  static TaskSet parse(const std::string& text, const std::string& source,
                       const navgraph::NavGraphSet* graphs = nullptr);
  /// Writes an R2R task file (atomically).
  void save(const std::string& path) const;
  /// Adds a task (ids are not checked).
  void add(R2RTask task);

  const std::vector<R2RTask>& tasks() const { return tasks_; }
  const std::vector<Episode>& episodes() const { return episodes_; }
  const R2RTask& task(const Episode& e) const { return tasks_[e.task]; }
  const std::string& instruction(const Episode& e) const {
    return tasks_[e.task].instructions[size_t(e.instruction)];
  }
  /// The episode with this id, or nullptr.
  const Episode* find(const std::string& instrId) const;
  /// Every instruction of every task, in file order.
  std::vector<std::string> allInstructions() const;
  /// The scans of the tasks, each once, in order of first appearance.
  std::vector<std::string> scans() const;

 private:
  std::vector<R2RTask> tasks_;
  std::vector<Episode> episodes_;
  std::unordered_map<std::string, size_t> byInstrId_;
};

}  // namespace justask::tasks
