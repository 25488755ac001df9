#include "justask/features/render_dataset.h"

#include <filesystem>
#include <memory>
#include <sstream>

#include "dataset_scans.h"
#include "justask/core/file_util.h"
#include "justask/core/ranks.h"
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
  // Under mpirun: the same job on every rank, then an equal slice each of what is left, in
  // scan order. Every rank has looked at the files (and removed dead writers' temporaries)
  // before any rank writes.
  const RankInfo& rk = ranks();
  res.ranks = rk.size;
  {
    std::ostringstream settings;
    settings << "mode " << int(job.mode) << "\nsize " << job.settings.width << "x" << job.settings.height << " vfov "
             << job.settings.vfov << " rgb " << job.settings.rgb << " depth " << job.settings.depth << " semantic "
             << job.settings.semantic << " euclidean " << job.settings.euclideanDepth << " antialias "
             << job.settings.antialias << " shading " << int(job.settings.shading) << "\nview " << job.heading << " "
             << job.elevation << " jpeg " << job.jpegQuality << " y-up " << job.yUp << "\nout " << out << "\nscans";
    for (const auto& n : names) settings << " " << n;
    settings << "\nviewpoints " << res.viewpoints << "\n";
    requireSameSettings("render-dataset", settings.str());
  }
  for (const ScanJob& j : jobs) removeStaleTemporaries(j.dir);
  barrier();
  std::vector<std::pair<size_t, int>> left;  // job, viewpoint
  for (size_t k = 0; k < jobs.size(); ++k)
    for (int i : jobs[k].todo) left.emplace_back(k, i);
  const auto [from, to] = rankSlice(left.size());

  Stopwatch clock;
  ProgressBar bar("render " + std::to_string(res.viewpoints) + " viewpoints" +
                      (rk.size > 1 ? " (" + std::to_string(rk.size) + " ranks)" : ""),
                  res.viewpoints, progress && rk.rank == 0);
  bar.update(res.skipped);
  RankProgress shared;
  std::exception_ptr failure;
  try {
    std::unique_ptr<Renderer> renderer;
    if (from < to) renderer = createRenderer(job.backend);
    size_t loaded = jobs.size();
    for (size_t k = from; k < to; ++k) {
      const ScanJob& j = jobs[left[k].first];
      if (left[k].first != loaded) {
        scene::LoadOptions lo;
        lo.yUp = job.yUp;
        renderer->setScene(scene::loadScene(j.scan.mesh, lo));
        loaded = left[k].first;
      }
      res.views += size_t(renderViewpoint(*renderer, j.scan.graph->viewpoint(left[k].second), job, j.dir));
      ++res.rendered;
      shared.add(1);
      if (rk.rank == 0) bar.update(res.skipped + size_t(shared.total()));
    }
    if (renderer) res.rendererDescription = renderer->description();
  } catch (...) {
    failure = std::current_exception();
  }
  agreeOnOutcome("render-dataset", failure);
  shared.finish();
  res.renderedByAll = size_t(shared.total());
  bar.update(res.skipped + res.renderedByAll);
  bar.finish();
  res.seconds = clock.seconds();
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
