#include "justask/train/question_snapshots.h"

#include <map>
#include <memory>

#include "justask/core/file_util.h"
#include "justask/features/render_dataset.h"
#include "justask/renderer/image.h"
#include "justask/renderer/renderer.h"
#include "justask/scene/mesh_io.h"

namespace justask::train {

using features::snapshotMarker;

std::vector<renderer::SnapshotCandidate> snapshotCandidates(const std::vector<navgraph::NavigableLocation>& navigable) {
  std::vector<renderer::SnapshotCandidate> out;
  for (size_t k = 1; k < navigable.size(); ++k) out.push_back(snapshotMarker(int(k), *navigable[k].viewpoint));
  return out;
}

QuestionSnapshots writeQuestionSnapshots(const std::string& dataset, const std::string& dir, const std::string& policy,
                                         const AgentWorld& world, const tasks::TaskSet& tasks, const EvalResult& run) {
  auto r = renderer::createRenderer(renderer::BackendRequest{renderer::Backend::Embree});
  std::map<std::string, std::shared_ptr<const scene::Scene>> scenes;
  const renderer::RenderSettings s;
  QuestionSnapshots out;
  for (auto& rec : interactionLog(run, tasks, policy)) {
    const int scan = world.graphs->index(rec.scan);
    const auto& g = world.graphs->at(scan);
    auto& mesh = scenes[rec.scan];
    for (size_t q = 0; q < rec.questions.size(); ++q) {
      auto& a = rec.questions[q];
      if (!mesh) mesh = scene::loadScene(joinPath(dataset, "scans/" + rec.scan + "/" + rec.scan + ".glb"));
      const int vp = g.index(a.viewpoint);
      const auto& v = g.viewpoint(vp);
      std::vector<renderer::SnapshotCandidate> cands;
      a.answerLabel = 0;
      const auto& cl = world.candidates->get(scan, vp, nearestHeadingIndex(a.heading));
      for (size_t k = 0; k < cl.size(); ++k) {
        cands.push_back(snapshotMarker(int(k) + 1, *cl[k].viewpoint));
        if (cl[k].viewpoint->id == a.answer) a.answerLabel = int(k) + 1;
      }
      const renderer::CameraPose pose{v.position, a.heading, 0.0};
      a.snapshot = policy + "/" + rec.instrId + "_q" + std::to_string(q) + ".png";
      renderer::writeImage(joinPath(dir, a.snapshot), renderer::makeSnapshot(*r, mesh, pose, s, cands));
      ++out.written;
    }
    out.records.push_back(std::move(rec));
  }
  return out;
}

}  // namespace justask::train
