#pragma once
// Rendering viewpoints to image files: one viewpoint (`justask render`) or every viewpoint of a
// dataset (`justask render-dataset`, resumable), as the 36 discretized views, one view, an
// equirectangular panorama or the Matterport skybox images, with depth and semantics on request.
//
// Output names (in the given folder for one viewpoint, in <out>/<scan>/ for a dataset, skyboxes
// in <out>/<scan>/matterport_skybox_images/ so that <out> is MatterSim's dataset path):
//   views:    <vp>_<i>.png (i = viewIndex), <vp>_<i>_depth.png, <vp>_<i>_semantic.png
//   one view: <vp>.png, <vp>_depth.png, <vp>_semantic.png
//   equirect: <vp>_equirect.png, <vp>_equirect_depth.png (euclidean), <vp>_equirect_semantic.png
//   skybox:   <vp>_skybox<k>_sami.jpg (k = 0..5), <vp>_skybox_small.jpg,
//             <vp>_skybox_depth_small.png (with depth; 0.25 mm units, euclidean)
// Depth PNGs are 16-bit millimetres (z-depth for views unless euclideanDepth); semantic PNGs
// show mpcat40 colours. Every file is written atomically (temporary + rename), the RGB image of
// a frame last; a dataset run skips viewpoints whose files all exist and removes the
// temporaries a killed run left, so rerunning the same job finishes it.

#include <cstddef>
#include <string>
#include <vector>

#include "justask/navgraph/nav_graph.h"
#include "justask/renderer/renderer.h"
#include "justask/renderer/snapshot.h"

namespace justask::features {

enum class RenderMode { Views, Single, Equirect, Skybox };

/// What to render at each viewpoint.
struct RenderJob {
  RenderMode mode = RenderMode::Views;
  /// Image settings (validated by the caller); width / height = the equirect size or the
  /// skybox face size in those modes. depth / semantic say which extra files are written.
  renderer::RenderSettings settings;
  double heading = 0, elevation = 0;  ///< RenderMode::Single, radians (heading clockwise from +y)
  int jpegQuality = 95;               ///< skybox JPEGs, 0..100
  renderer::BackendRequest backend;   ///< renderDataset's renderer
  bool yUp = false;                   ///< the meshes are y-up (habitat-style GLB)
};

/// The files viewpoint `vp` gets under `job` (names relative to its folder).
std::vector<std::string> renderOutputNames(const RenderJob& job, const std::string& vp);

/// Renders viewpoint `vp` with `r` (its scene already set) and writes its files into `dir`.
/// Returns the number of views rendered (an equirect or a skybox counts 6).
int renderViewpoint(renderer::Renderer& r, const navgraph::Viewpoint& vp, const RenderJob& job, const std::string& dir);

struct RenderDatasetResult {
  std::size_t scans = 0;
  std::size_t viewpoints = 0;  ///< in the chosen scans
  std::size_t rendered = 0;    ///< by this run (this rank)
  std::size_t renderedByAll = 0;  ///< by every rank of the job (rank 0; = rendered for one process)
  int ranks = 1;               ///< processes that shared the job (mpirun)
  std::size_t skipped = 0;     ///< found done
  std::size_t views = 0;       ///< rendered by this run (renderViewpoint's count)
  double seconds = 0;          ///< wall time of the rendering
  std::string rendererDescription;  ///< "" when nothing was left to render
};

/// Renders every viewpoint of `scans` (empty = DIR/connectivity/scans.txt) of the dataset
/// folder `dataset` (DIR/scans/<scan>/<scan>.glb, DIR/connectivity/<scan>_connectivity.json)
/// into <out>/<scan>/ (skyboxes: <out>/<scan>/matterport_skybox_images/), resuming: viewpoints
/// whose files all exist are skipped. A progress bar on stderr when `progress`. Throws IoError
/// naming a missing scans.txt, connectivity or mesh, InvalidArgument for no scans or one
/// listed twice, before anything is rendered. Under mpirun each rank renders an equal slice
/// of the viewpoints left (core/ranks.h; settings checked equal on every rank first).
RenderDatasetResult renderDataset(const std::string& dataset, const std::vector<std::string>& scans,
                                  const std::string& out, const RenderJob& job, bool progress = true);

/// The viewpoints an agent at `vp` looking at `heading` (radians) may move to, in the order
/// of its action indices: navgraph::CandidateIndex's candidates at the nearest 30-degree
/// heading step (EnvDrop's panoramic action space, as the asking agents number them).
std::vector<int> snapshotCandidates(const navgraph::NavGraph& graph, int vp, double heading);

/// A snapshot marker numbered `label` on the floor under viewpoint `v`'s camera centre.
renderer::SnapshotCandidate snapshotMarker(int label, const navgraph::Viewpoint& v);

/// The asking snapshot (renderer/snapshot.h) from viewpoint `vp`'s camera centre looking at
/// `heading`, `elevation` (radians), with the viewpoints `marked` numbered 1.. in that order.
/// `scene` is the renderer's scene; the renderer is given it back afterwards.
renderer::ImageRGB renderSnapshot(renderer::Renderer& r, std::shared_ptr<const scene::Scene> scene,
                                  const navgraph::NavGraph& graph, int vp, double heading, double elevation,
                                  const std::vector<int>& marked, const renderer::RenderSettings& settings,
                                  const renderer::SnapshotOptions& options, renderer::SnapshotLayout* layout = nullptr);

/// renderSnapshot of `vp` at `heading` (elevation 0) marking snapshotCandidates, written
/// atomically to <dir>/<vp>_snapshot.png. Returns the file written.
std::string renderSnapshotFile(renderer::Renderer& r, std::shared_ptr<const scene::Scene> scene,
                               const navgraph::NavGraph& graph, int vp, double heading,
                               const renderer::RenderSettings& settings, const renderer::SnapshotOptions& options,
                               const std::string& dir);

}  // namespace justask::features
