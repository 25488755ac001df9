#pragma once
// R2R / EnvDrop metrics (NE, SR, OSR, TL, SPL), nDTW and SDTW (Ilharco et al. 2019), and the
// asking figures of Just Ask (questions, move steps, ask percentage). docs/CONVENTIONS.md.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "justask/navgraph/nav_graph.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/tasks/trajectory.h"

namespace justask::tasks {

/// The scores of one episode. Distances in metres (geodesic over the graph).
struct EpisodeScore {
  std::string instrId;
  double navError = 0;     ///< NE: final viewpoint to goal
  double oracleError = 0;  ///< closest any trajectory viewpoint came to the goal
  double length = 0;       ///< TL: sum of geodesic distances between consecutive entries
  double shortest = 0;     ///< start to goal
  bool success = false;    ///< NE < threshold
  bool oracleSuccess = false;
  double spl = 0;          ///< success * L / max(L, TL, 0.01)
  double ndtw = 0;
  double sdtw = 0;         ///< success * nDTW
  int steps = 0;           ///< trajectory entries - 1 (R2R trajectory_steps)
  int moves = 0;           ///< entries whose viewpoint differs from the previous one
  int questions = 0;       ///< ask events
  /// Ask events whose answer is not on a shortest path to the goal: a move that does not
  /// continue one, or at the goal anything but STOP (an answer equal to the viewpoint is STOP).
  /// Events without a recorded answer are not counted.
  int wrongAnswers = 0;
  int questionsAtGoal = 0;  ///< ask events at the goal viewpoint (where STOP is the right answer)
};

/// Means over episodes (askPercentage pools all actions: #ask / (#ask + #move)).
struct MetricSummary {
  size_t episodes = 0;
  double navError = 0, oracleError = 0, successRate = 0, oracleSuccessRate = 0;
  double length = 0, spl = 0, ndtw = 0, sdtw = 0, steps = 0;
  double questions = 0;      ///< per episode
  double moveSteps = 0;      ///< per episode
  double askPercentage = 0;  ///< in [0, 1]
  double wrongAnswers = 0;     ///< per episode
  double questionsAtGoal = 0;  ///< per episode
};

/// Scores trajectories against the tasks of a split.
class Evaluator {
 public:
  /// `threshold`: success radius in metres (R2R: 3.0).
  Evaluator(const navgraph::NavGraphSet& graphs, const TaskSet& tasks, double threshold = 3.0);
  /// Scores one trajectory. Throws InvalidArgument naming the instr_id when the episode is
  /// unknown or has no goal, the trajectory does not start at the task's start, a viewpoint
  /// is unknown, or a move does not follow a graph edge.
  EpisodeScore score(const Trajectory& t) const;
  /// Scores every trajectory. With `requireAll`, every episode of the tasks needs one.
  std::vector<EpisodeScore> scoreAll(const std::vector<Trajectory>& ts, bool requireAll = true) const;
  /// Reads a trajectory file (trajectory.h) and scores it as scoreAll; every error names the
  /// file (FormatError "<path>: scoring: <what>", IoError).
  std::vector<EpisodeScore> scoreFile(const std::string& path, bool requireAll = true) const;
  static MetricSummary summarize(const std::vector<EpisodeScore>& scores);
  /// nDTW of a viewpoint path against a reference path (indices into `graph`).
  static double ndtw(const navgraph::NavGraph& graph, const std::vector<int>& path,
                     const std::vector<int>& reference, double threshold);

 private:
  const navgraph::NavGraphSet& graphs_;
  const TaskSet& tasks_;
  double threshold_;
};

/// One episode's scores and the summary as JSON objects, with the key names of the eval file
/// (instr_id, nav_error, success, spl, ...; the one mapping of fields to names).
nlohmann::json scoreJson(const EpisodeScore& score);
nlohmann::json summaryJson(const MetricSummary& summary);
/// JSON text {"summary": {...}, "episodes": [...]} of an evaluation.
std::string scoresToJson(const MetricSummary& summary, const std::vector<EpisodeScore>& scores);

}  // namespace justask::tasks
