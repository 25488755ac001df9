#pragma once
// The pictures a person sees when the agent asks (renderer/snapshot.h): the candidates of a
// simulator state as snapshot markers, and the snapshot of every question of an evaluated run
// written beside its interaction log (docs/FORMATS.md, "Exploration").

#include <string>
#include <vector>

#include "justask/navgraph/navigable.h"
#include "justask/renderer/snapshot.h"
#include "justask/tasks/exploration.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/train/evaluate.h"
#include "justask/train/rollout.h"

namespace justask::train {

/// Markers for the navigable locations of a simulator state (index 0, the current viewpoint,
/// is skipped): label k = navigable index k, floor point = the viewpoint's camera centre less
/// its height (NavGraph floorHeight).
std::vector<renderer::SnapshotCandidate> snapshotCandidates(const std::vector<navgraph::NavigableLocation>& navigable);

/// What writeQuestionSnapshots wrote.
struct QuestionSnapshots {
  std::vector<tasks::InteractionRecord> records;  ///< one per episode of the run, questions filled in
  int written = 0;                                ///< snapshot PNGs written
};

/// The interaction records of `run` (interactionLog, policy name `policy`) with a snapshot of
/// every question: the agent's view at the question's viewpoint and heading (Embree, default
/// settings) with the candidates the agent chose among, numbered as its action indices.
/// Writes <dir>/<policy>/<instr_id>_q<k>.png; each question's `snapshot` is that path relative
/// to `dir` and its `answer_label` the number of the oracle's answer (0 = not a candidate).
/// Meshes are read from the dataset folder (DIR/scans/<scan>/<scan>.glb). The caller writes
/// the records with tasks::writeInteractionLog.
QuestionSnapshots writeQuestionSnapshots(const std::string& dataset, const std::string& dir, const std::string& policy,
                                         const AgentWorld& world, const tasks::TaskSet& tasks, const EvalResult& run);

}  // namespace justask::train
