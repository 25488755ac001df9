#pragma once
// R2R trajectory (submission) files, optionally carrying the ask events of Just Ask agents.
// Format: a JSON array of {"instr_id", "trajectory": [[viewpoint, heading, elevation], ...],
// "asks": [{"step", "viewpoint", "answer"}, ...]}; "asks" is optional (docs/FORMATS.md).

#include <string>
#include <vector>

namespace justask::tasks {

/// One entry of a trajectory.
struct TrajectoryPoint {
  std::string viewpoint;
  double heading = 0;    ///< radians
  double elevation = 0;  ///< radians
};

/// A question the agent asked.
struct AskEvent {
  int step = 0;           ///< index of the trajectory entry at which the agent asked
  std::string viewpoint;  ///< where it asked (equals trajectory[step].viewpoint)
  std::string answer;     ///< the viewpoint the answer pointed to ("" if not recorded)
};

/// The path an agent took for one episode.
struct Trajectory {
  std::string instrId;
  std::vector<TrajectoryPoint> path;
  std::vector<AskEvent> asks;
};

/// Parses a trajectory file's text; `source` names it in errors (FormatError).
std::vector<Trajectory> parseTrajectories(const std::string& text, const std::string& source);
/// Reads a trajectory file.
std::vector<Trajectory> readTrajectories(const std::string& path);
/// Trajectory JSON text ("asks" written only when present).
std::string trajectoriesToJson(const std::vector<Trajectory>& trajectories);
/// Writes a trajectory file atomically.
void writeTrajectories(const std::string& path, const std::vector<Trajectory>& trajectories);

}  // namespace justask::tasks
