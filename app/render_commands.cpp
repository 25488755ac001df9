// `justask render` (one viewpoint) and `justask render-dataset` (every viewpoint of a
// dataset, resumable): flags to a features::RenderJob (features/render_dataset.h says what is
// written where).

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "justask/core/error.h"
#include "justask/core/ranks.h"
#include "justask/core/string_util.h"
#include "justask/core/timer.h"
#include "justask/features/render_dataset.h"
#include "justask/navgraph/nav_graph.h"
#include "justask/renderer/renderer.h"
#include "justask/scene/mesh_io.h"
#include "justask/scene/robot.h"

namespace justask::app {

namespace {

namespace fs = std::filesystem;
using namespace justask::renderer;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

using Mode = features::RenderMode;

struct RenderArgs {
  std::string scene, graph, viewpoint, dataset, out, backend = "auto", scans, robot;
  int views = 36;
  bool equirect = false, skybox = false, depth = false, semantic = false, unlit = false, euclidean = false,
       yUp = false;
  double heading = 0, elevation = 0;  // degrees
  int width = 0, height = 0;          // 0 = the mode's default
  double vfov = 60;                   // degrees
  int antialias = 1;
  int jpegQuality = 95;
  bool snapshot = false;                  // the asking snapshot instead (render only)
  std::string snapshotKind = "panorama";  // panorama | view
  // Which options were given.
  CLI::Option* viewsOpt = nullptr;
  CLI::Option* headingOpt = nullptr;
  CLI::Option* elevationOpt = nullptr;
  CLI::Option* widthOpt = nullptr;
  CLI::Option* heightOpt = nullptr;
  CLI::Option* vfovOpt = nullptr;

  Mode mode() const {
    int n = 0;
    Mode m = Mode::Views;
    if (viewsOpt && viewsOpt->count()) ++n;
    if (equirect) {
      ++n;
      m = Mode::Equirect;
    }
    if (skybox) {
      ++n;
      m = Mode::Skybox;
    }
    if ((headingOpt && headingOpt->count()) || (elevationOpt && elevationOpt->count())) {
      ++n;
      m = Mode::Single;
    }
    if (n > 1) throw InvalidArgument("give only one of --views, --equirect, --skybox and --heading / --elevation");
    return m;
  }
};

/// The image size of the chosen mode: the robot's camera or 640x480 for views, 2048x1024 for an
/// equirect, 1024 for skybox faces (square); explicit --width / --height win.
void imageSize(const RenderArgs& a, Mode mode, int& w, int& h) {
  const bool wGiven = a.widthOpt && a.widthOpt->count(), hGiven = a.heightOpt && a.heightOpt->count();
  if (mode == Mode::Equirect) w = 2048, h = 1024;
  if (mode == Mode::Skybox) w = h = 1024;
  if (wGiven) w = a.width;
  if (hGiven) h = a.height;
  if (mode == Mode::Skybox) {
    if (wGiven && hGiven && a.width != a.height) {
      throw InvalidArgument("skybox faces are square: --width " + std::to_string(a.width) + " and --height " +
                            std::to_string(a.height) + " differ");
    }
    if (hGiven && !wGiven) w = h;
    h = w;
  }
}

/// The job of the chosen mode, validated: bad sizes and FOVs fail here, before anything is
/// loaded.
features::RenderJob makeJob(const RenderArgs& a) {
  features::RenderJob job;
  const Mode mode = a.mode();
  job.mode = mode;
  if (mode == Mode::Views && a.views != 36) {
    throw InvalidArgument("--views must be 36 (the discretized panorama), got " + std::to_string(a.views));
  }
  if (mode == Mode::Skybox && a.semantic) throw InvalidArgument("--semantic is not available with --skybox");
  RenderSettings& s = job.settings;
  int w = 640, h = 480;
  double vfovDeg = a.vfov;
  if (!a.robot.empty()) {
    // The robot's camera gives the views' defaults; explicit options still win.
    const scene::Robot robot = scene::loadRobot(a.robot);
    w = robot.imageWidth;
    h = robot.imageHeight;
    if (!(a.vfovOpt && a.vfovOpt->count())) vfovDeg = robot.vfov / kDegToRad;
  }
  imageSize(a, mode, w, h);
  s.width = w;
  s.height = h;
  s.vfov = vfovDeg * kDegToRad;
  s.depth = a.depth;
  s.semantic = a.semantic;
  s.euclideanDepth = a.euclidean;
  s.antialias = a.antialias;
  s.shading = a.unlit ? Shading::Unlit : Shading::Lit;
  s.validate();
  if (a.jpegQuality < 0 || a.jpegQuality > 100) {
    throw InvalidArgument("--jpeg-quality must be in [0, 100], got " + std::to_string(a.jpegQuality));
  }
  job.jpegQuality = a.jpegQuality;
  job.heading = a.heading * kDegToRad;
  job.elevation = a.elevation * kDegToRad;
  job.backend.backend = parseBackend(a.backend);
  job.yUp = a.yUp;
  return job;
}

void addOptions(CLI::App* cmd, RenderArgs& a) {
  a.viewsOpt = cmd->add_option("--views", a.views, "The discretized panorama: 36 views in viewIndex order (default)");
  cmd->add_flag("--equirect", a.equirect, "Equirectangular panorama (default 2048x1024)");
  cmd->add_flag("--skybox", a.skybox,
                "Matterport skybox images for the original simulator (faces --width, default 1024)");
  a.headingOpt = cmd->add_option("--heading", a.heading, "One view at this heading, degrees clockwise from +y");
  a.elevationOpt = cmd->add_option("--elevation", a.elevation, "One view at this elevation, degrees, up positive");
  cmd->add_flag("--depth", a.depth, "Also depth, 16-bit millimetre PNG");
  cmd->add_flag("--euclidean", a.euclidean, "Depth of views as distance to the camera centre (default z-depth)");
  cmd->add_flag("--semantic", a.semantic, "Also mpcat40 category colours");
  a.widthOpt = cmd->add_option("--width", a.width, "Image width, pixels (views 640, equirect 2048, skybox face 1024)");
  a.heightOpt = cmd->add_option("--height", a.height, "Image height, pixels (views 480, equirect 1024)");
  a.vfovOpt = cmd->add_option("--vfov", a.vfov, "Vertical field of view of views, degrees")->capture_default_str();
  cmd->add_option("--robot", a.robot, "URDF robot whose camera (size, FOV) the views use by default");
  cmd->add_option("--antialias", a.antialias, "Samples per pixel side")->capture_default_str();
  cmd->add_option("--backend", a.backend, "auto, osmesa, egl or embree")->capture_default_str();
  cmd->add_flag("--unlit", a.unlit, "Albedo only (photographic meshes)");
  cmd->add_flag("--y-up", a.yUp, "The mesh is y-up (habitat-style GLB)");
  cmd->add_option("--jpeg-quality", a.jpegQuality, "Quality of skybox JPEGs")->capture_default_str();
  cmd->add_option("--out", a.out, "Output folder")->required();
}

void runRender(const RenderArgs& a) {
  const features::RenderJob job = makeJob(a);
  const auto graph = navgraph::NavGraph::loadFile(a.graph);
  const navgraph::Viewpoint& vp = graph->viewpoint(graph->index(a.viewpoint));
  auto renderer = createRenderer(job.backend);
  scene::LoadOptions lo;
  lo.yUp = a.yUp;
  const auto mesh = scene::loadScene(a.scene, lo);
  renderer->setScene(mesh);
  Stopwatch clock;
  if (a.snapshot) {
    SnapshotOptions so;
    so.kind = parseSnapshotKind(a.snapshotKind);
    const std::string file = features::renderSnapshotFile(*renderer, mesh, *graph,
                                                          graph->index(a.viewpoint), job.heading, job.settings, so, a.out);
    std::printf("asking snapshot (%s) of %s in %.2f s -> %s\n", a.snapshotKind.c_str(), vp.id.c_str(), clock.seconds(),
                file.c_str());
    return;
  }
  const int views = features::renderViewpoint(*renderer, vp, job, a.out);
  std::printf("rendered %s of scan %s with %s: %d view(s) in %.2f s -> %s\n", vp.id.c_str(), graph->scan().c_str(),
              renderer->description().c_str(), views, clock.seconds(), a.out.c_str());
}

void runRenderDataset(const RenderArgs& a) {
  const features::RenderJob job = makeJob(a);
  const auto r = features::renderDataset(a.dataset, splitList(a.scans), a.out, job);
  if (ranks().rank != 0) return;  // rank 0 speaks for the job
  const std::string by = r.ranks > 1 ? " by " + std::to_string(r.ranks) + " ranks" : "";
  const double views = r.rendered > 0 ? double(r.views) * double(r.renderedByAll) / double(r.rendered) : 0.0;
  std::printf("%zu viewpoints of %zu scans: %zu rendered%s, %zu already done; %.0f views in %.1f s (%.1f views/s)%s%s\n",
              r.viewpoints, r.scans, r.renderedByAll, by.c_str(), r.skipped, views, r.seconds,
              r.seconds > 0 ? views / r.seconds : 0.0, r.rendererDescription.empty() ? "" : " with ",
              r.rendererDescription.c_str());
}

}  // namespace

void addRenderCommands(CLI::App& app) {
  auto* render = app.add_subcommand("render", "Render one viewpoint: 36 views, one view, an equirect or a skybox");
  auto a = std::make_shared<RenderArgs>();
  render->add_option("--scene", a->scene, "Mesh of the scan (GLB, OBJ, PLY)")->required();
  render->add_option("--graph", a->graph, "The scan's connectivity JSON")->required();
  render->add_option("--viewpoint", a->viewpoint, "Viewpoint id (camera centre = its position)")->required();
  addOptions(render, *a);
  render->add_flag("--snapshot", a->snapshot,
                   "The asking snapshot at --heading instead: every candidate of the viewpoint numbered "
                   "(<viewpoint>_snapshot.png)");
  render->add_option("--snapshot-kind", a->snapshotKind,
                     "panorama (a 360-degree strip with every candidate above the view) or view (the view only)")
      ->capture_default_str();
  render->callback([a] { runRender(*a); });

  auto* ds = app.add_subcommand("render-dataset",
                                "Render every viewpoint of a dataset (DIR/scans/<scan>/<scan>.glb, DIR/connectivity); "
                                "resumable");
  auto d = std::make_shared<RenderArgs>();
  ds->add_option("--dataset", d->dataset, "Dataset folder made by `justask dataset generate`")->required();
  ds->add_option("--scans", d->scans, "Comma-separated scans (default: connectivity/scans.txt)");
  addOptions(ds, *d);
  ds->callback([d] { runRenderDataset(*d); });
}

}  // namespace justask::app
