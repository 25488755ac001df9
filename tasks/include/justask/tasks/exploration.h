#pragma once
// Data of exploring a new environment (Just Ask, "human-guided exploration"): the T_a / T_b
// splits of a new environment's tasks, the interaction log of an asking agent (what it saw,
// asked and was told, whether by the simulated oracle or by a person), and the augmented
// training tasks made from the log: each traversed trajectory with its real instruction.
// File formats: docs/FORMATS.md, "Exploration".

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "justask/tasks/path_sampling.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/tasks/trajectory.h"

namespace justask::tasks {

enum class SplitKind {
  Disjoint,  ///< whole paths: T_a and T_b share houses, never a path
  Random,    ///< instructions permuted: a path may have instructions in both
};
SplitKind parseSplitKind(const std::string& name);  ///< "disjoint" | "random"
std::string splitKindName(SplitKind kind);

/// Episodes in T_a for a split of `episodes`: the paper's 1500, or 64% on smaller splits.
size_t explorationSize(size_t episodes);

/// Splits `tasks` into T_a (about `explorationSize` episodes) and T_b (the rest), each in file
/// order. Disjoint: whole paths until T_a is full, each house's first paths before its later
/// ones (paths ordered by their relative position within their house), so that T_a and T_b
/// share the houses even when the file is grouped by house. Random: the episodes shuffled with
/// `seed`; each output task then holds one instruction, with path id `<path_id>_<k>` (so the
/// episode `<path_id>_<k>` becomes `<path_id>_<k>_0`).
std::pair<TaskSet, TaskSet> splitTasks(const TaskSet& tasks, SplitKind kind, uint64_t seed = 1);

struct InteractionQuestion {
  int step = 0;               ///< index into `states` where the question was asked
  std::string viewpoint;      ///< where (equals states[step].viewpoint)
  double heading = 0;         ///< the agent's heading then (radians)
  std::string answer;         ///< the viewpoint the answer pointed to (the current one for STOP)
  int answerLabel = -1;       ///< the snapshot marker of the answer (0 = STOP), -1 unknown
  std::string snapshot;       ///< image shown, relative to the log ("" if none)
  double answerSeconds = -1;  ///< a person's time from the question on screen to the answer, -1 unknown
  bool dontKnow = false;      ///< the person said "I don't know" (the agent went on unaided)
};

/// One episode of an asking agent: one JSON line of an interaction log.
struct InteractionRecord {
  std::string instrId, scan, instruction;
  std::string policy;                         ///< "asa", "mc", "person", ...
  std::vector<TrajectoryPoint> states;        ///< every position, start first
  std::vector<InteractionQuestion> questions;
  std::optional<bool> reachedGoal;            ///< known when the oracle answered
  std::string answeredBy;                     ///< "person" when a person answered ("" = the oracle)
  std::string session;                        ///< the web app's session id ("" = none)
};

std::string interactionToJson(const InteractionRecord& record);  ///< one line, no newline
/// Reads a JSON-lines log; errors name the file, the line and the key.
std::vector<InteractionRecord> readInteractionLog(const std::string& path);
std::vector<InteractionRecord> parseInteractionLog(const std::string& text, const std::string& source);
/// Writes the log atomically.
void writeInteractionLog(const std::string& path, const std::vector<InteractionRecord>& records);

/// The augmented training tasks of a log: each episode's traversed path (consecutive
/// repeats removed: a question keeps the position) with its instruction, in log order, at
/// most `limit` of them (0 = all). Episodes known not to reach the goal, or that never
/// move, are left out. With `graphs`, every step must be an edge of the scan's graph
/// (FormatError naming the episode). Path ids are `<instr_id>` (episodes `<instr_id>_0`); an
/// episode logged again (e.g. by another policy) gets `<instr_id>_r<k>`.
TaskSet augmentedTasks(const std::vector<InteractionRecord>& log, size_t limit = 0,
                       const navgraph::NavGraphSet* graphs = nullptr);

struct PathSampleOptions {
  size_t count = 0;   ///< paths in all
  PathLimits limits;  ///< R2R's by default
  uint64_t seed = 1;
};

/// The pre-exploration paths (Tan et al. 2019): `count` shortest paths in the new
/// environment's `scans`, taken in turn, each (start, goal) pair at most once and never a pair
/// of `excluded` (the evaluation tasks) in either direction. Tasks have path ids
/// `pre_<k>` (k from 1), a uniform start heading and no instructions (`speaker describe` writes
/// them). Deterministic from the seed. Throws InvalidArgument naming the scans when they
/// hold fewer than `count` such paths.
TaskSet samplePaths(const navgraph::NavGraphSet& graphs, const std::vector<std::string>& scans, const PathSampleOptions& options,
                    const TaskSet& excluded);

}  // namespace justask::tasks
