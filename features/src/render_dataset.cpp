#include "justask/features/render_dataset.h"

#include <filesystem>
#include <memory>

#include "dataset_scans.h"
#include "justask/core/file_util.h"
#include "justask/core/progress.h"
#include "justask/core/timer.h"
#include "justask/renderer/image.h"
#include "justask/navgraph/candidates.h"
#include "justask/renderer/panorama.h"
#include "justask/renderer/snapshot.h"
#include "justask/scene/mesh_io.h"

namespace justask::features {

namespace {

namespace fs = std::filesystem;
using namespace justask::renderer;

/// Writes one frame's files as `<stem>.png` etc. The RGB image last.
void writeFrame(const std::string& dir, const std::string& stem, const Frame& f, const RenderSettings& s) {
  if (s.depth) writeDepthPng(joinPath(dir, stem + "_depth.png"), f.depth);
  if (s.semantic) writeImage(joinPath(dir, stem + "_semantic.png"), colorizeLabels(f.labels));
  writeImage(joinPath(dir, stem + ".png"), f.rgb);
}

bool allExist(const std::string& dir, const std::vector<std::string>& names) {
  for (const auto& n : names) {
    if (!fs::exists(joinPath(dir, n))) return false;
  }
  return true;
}

/// One scan of a dataset job: where its files go and which viewpoints are still to render.
struct ScanJob {
  DatasetScan scan;
  std::string dir;
  std::vector<int> todo;
};

}  // namespace

std::vector<std::string> renderOutputNames(const RenderJob& job, const std::string& vp) {
  std::vector<std::string> names;
  auto add = [&](const std::string& stem) {
    names.push_back(stem + ".png");
    if (job.settings.depth) names.push_back(stem + "_depth.png");
    if (job.settings.semantic) names.push_back(stem + "_semantic.png");
  };
  switch (job.mode) {
    case RenderMode::Views:
      for (int i = 0; i < 36; ++i) add(vp + "_" + std::to_string(i));
      break;
    case RenderMode::Single: add(vp); break;
    case RenderMode::Equirect: add(vp + "_equirect"); break;
    case RenderMode::Skybox: names = skyboxFileNames(vp, job.settings.depth); break;
  }
  return names;
}

int renderViewpoint(Renderer& r, const navgraph::Viewpoint& vp, const RenderJob& job, const std::string& dir) {
  const RenderSettings& s = job.settings;
  switch (job.mode) {
    case RenderMode::Views: {
      const std::vector<Frame> frames = renderDiscretizedViews(r, vp.position, s);
      for (size_t i = 0; i < frames.size(); ++i) writeFrame(dir, vp.id + "_" + std::to_string(i), frames[i], s);
      return int(frames.size());
    }
    case RenderMode::Single: {
      writeFrame(dir, vp.id, r.render(CameraPose{vp.position, job.heading, job.elevation}, s), s);
      return 1;
    }
    case RenderMode::Equirect: {
      writeFrame(dir, vp.id + "_equirect", renderEquirect(r, vp.position, s.width, s.height, s), s);
      return 6;
    }
    case RenderMode::Skybox: {
      writeSkybox(dir, vp.id, renderSkybox(r, vp.pose, s.width, s), job.jpegQuality);
      return 6;
    }
  }
  return 0;
}

RenderDatasetResult renderDataset(const std::string& dataset, const std::vector<std::string>& scans,
                                  const std::string& out, const RenderJob& job, bool progress) {
  const auto names = datasetScanNames(dataset, scans, "render-dataset");
  RenderDatasetResult res;
  res.scans = names.size();
  std::vector<ScanJob> jobs;
  for (auto& sc : loadDatasetScans(dataset, names, "render-dataset")) {
    ScanJob j;
    j.dir = joinPath(out, sc.id);
    if (job.mode == RenderMode::Skybox) j.dir = joinPath(j.dir, "matterport_skybox_images");
    for (int i = 0; i < sc.graph->size(); ++i) {
      ++res.viewpoints;
      if (allExist(j.dir, renderOutputNames(job, sc.graph->viewpoint(i).id))) {
        ++res.skipped;
      } else {
        j.todo.push_back(i);
      }
    }
    j.scan = std::move(sc);
    jobs.push_back(std::move(j));
  }
  Stopwatch clock;
  std::unique_ptr<Renderer> renderer;
  if (res.skipped < res.viewpoints) renderer = createRenderer(job.backend);
  ProgressBar bar("render " + std::to_string(res.viewpoints) + " viewpoints", res.viewpoints, progress);
  size_t done = res.skipped;
  bar.update(done);
  for (const ScanJob& j : jobs) {
    removeStaleTemporaries(j.dir);
    if (j.todo.empty()) continue;
    scene::LoadOptions lo;
    lo.yUp = job.yUp;
    renderer->setScene(scene::loadScene(j.scan.mesh, lo));
    for (int i : j.todo) {
      res.views += size_t(renderViewpoint(*renderer, j.scan.graph->viewpoint(i), job, j.dir));
      ++res.rendered;
      bar.update(++done);
    }
  }
  bar.finish();
  res.seconds = clock.seconds();
  if (renderer) res.rendererDescription = renderer->description();
  return res;
}

std::string renderSnapshotFile(Renderer& r, std::shared_ptr<const scene::Scene> scene, const navgraph::NavGraph& graph,
                               int vp, double heading, const RenderSettings& settings, const SnapshotOptions& options,
                               const std::string& dir) {
  const std::string file = joinPath(dir, graph.viewpoint(vp).id + "_snapshot.png");
  writeImage(file, renderSnapshot(r, std::move(scene), graph, vp, heading, 0.0, snapshotCandidates(graph, vp, heading),
                                  settings, options));
  return file;
}

std::vector<int> snapshotCandidates(const navgraph::NavGraph& graph, int vp, double heading) {
  std::vector<int> out;
  for (const auto& c : navgraph::CandidateIndex::compute(graph, vp, navgraph::nearestHeadingIndex(heading),
                                                         navgraph::CameraConfig{}))
    out.push_back(c.viewpoint->index);
  return out;
}

SnapshotCandidate snapshotMarker(int label, const navgraph::Viewpoint& v) {
  return {label, Eigen::Vector3d(v.position.x(), v.position.y(), v.floorHeight()), v.id};
}

ImageRGB renderSnapshot(Renderer& r, std::shared_ptr<const scene::Scene> scene, const navgraph::NavGraph& graph, int vp,
                        double heading, double elevation, const std::vector<int>& marked,
                        const RenderSettings& settings, const SnapshotOptions& options, SnapshotLayout* layout) {
  std::vector<SnapshotCandidate> cands;
  for (const int i : marked) cands.push_back(snapshotMarker(int(cands.size()) + 1, graph.viewpoint(i)));
  const CameraPose pose{graph.viewpoint(vp).position, heading, elevation};
  ImageRGB im = makeSnapshot(r, scene, pose, settings, cands, options, layout);
  r.setScene(std::move(scene));  // makeSnapshot left the scene with its markers
  return im;
}

}  // namespace justask::features
