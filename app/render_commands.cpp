// `justask render` (one viewpoint) and `justask render-dataset` (every viewpoint of a
// dataset, resumable): the 36 discretized views, one view, an equirectangular panorama or
// the Matterport skybox images, with depth and semantics on request.
//
// Output names (in --out for `render`, in <out>/<scan>/ for `render-dataset`, skyboxes in
// <out>/<scan>/matterport_skybox_images/ so that <out> is MatterSim's dataset path):
//   views:    <vp>_<i>.png (i = viewIndex), <vp>_<i>_depth.png, <vp>_<i>_semantic.png
//   one view: <vp>.png, <vp>_depth.png, <vp>_semantic.png
//   equirect: <vp>_equirect.png, <vp>_equirect_depth.png (euclidean), <vp>_equirect_semantic.png
//   skybox:   <vp>_skybox<k>_sami.jpg (k = 0..5), <vp>_skybox_small.jpg,
//             <vp>_skybox_depth_small.png (with --depth; 0.25 mm units, euclidean)
// Depth PNGs are 16-bit millimetres (z-depth for views unless --euclidean); semantic PNGs
// show mpcat40 colours.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "justask/scene/robot.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/progress.h"
#include "justask/core/timer.h"
#include "justask/navgraph/nav_graph.h"
#include "justask/renderer/panorama.h"
#include "justask/renderer/renderer.h"
#include "justask/scene/mesh_io.h"

namespace justask::app {

namespace {

namespace fs = std::filesystem;
using namespace justask::renderer;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

enum class Mode { Views, Single, Equirect, Skybox };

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

/// Settings of the chosen mode (width / height = equirect size or skybox face size there),
/// validated: bad sizes and FOVs fail here, before anything is loaded.
RenderSettings makeSettings(const RenderArgs& a, Mode mode) {
  if (mode == Mode::Views && a.views != 36) {
    throw InvalidArgument("--views must be 36 (the discretized panorama), got " + std::to_string(a.views));
  }
  if (mode == Mode::Skybox && a.semantic) throw InvalidArgument("--semantic is not available with --skybox");
  const bool wGiven = a.widthOpt && a.widthOpt->count(), hGiven = a.heightOpt && a.heightOpt->count();
  RenderSettings s;
  int w = 640, h = 480;
  double vfovDeg = a.vfov;
  if (!a.robot.empty()) {
    // The robot's camera gives the views' defaults; explicit options still win.
    const scene::Robot robot = scene::loadRobot(a.robot);
    w = robot.imageWidth;
    h = robot.imageHeight;
    if (!(a.vfovOpt && a.vfovOpt->count())) vfovDeg = robot.vfov / kDegToRad;
  }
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
  s.width = w;
  s.height = h;
  s.vfov = vfovDeg * kDegToRad;
  s.rgb = true;
  s.depth = a.depth;
  s.semantic = a.semantic;
  s.euclideanDepth = a.euclidean;
  s.antialias = a.antialias;
  s.shading = a.unlit ? Shading::Unlit : Shading::Lit;
  s.validate();
  if (a.jpegQuality < 0 || a.jpegQuality > 100) {
    throw InvalidArgument("--jpeg-quality must be in [0, 100], got " + std::to_string(a.jpegQuality));
  }
  return s;
}

/// The files one viewpoint gets (names relative to its folder).
std::vector<std::string> outputNames(const RenderArgs& a, Mode mode, const std::string& vp) {
  std::vector<std::string> names;
  auto add = [&](const std::string& stem) {
    names.push_back(stem + ".png");
    if (a.depth) names.push_back(stem + "_depth.png");
    if (a.semantic) names.push_back(stem + "_semantic.png");
  };
  switch (mode) {
    case Mode::Views:
      for (int i = 0; i < 36; ++i) add(vp + "_" + std::to_string(i));
      break;
    case Mode::Single: add(vp); break;
    case Mode::Equirect: add(vp + "_equirect"); break;
    case Mode::Skybox: names = skyboxFileNames(vp, a.depth); break;
  }
  return names;
}

/// Writes one frame's files as `<stem>.png` etc. The RGB image last.
void writeFrame(const std::string& dir, const std::string& stem, const Frame& f, const RenderArgs& a) {
  if (a.depth) writeDepthPng(joinPath(dir, stem + "_depth.png"), f.depth);
  if (a.semantic) writeImage(joinPath(dir, stem + "_semantic.png"), colorizeLabels(f.labels));
  writeImage(joinPath(dir, stem + ".png"), f.rgb);
}

/// Renders and writes one viewpoint; returns the number of views rendered (faces count 6).
int renderViewpoint(Renderer& r, const navgraph::Viewpoint& vp, const RenderArgs& a, Mode mode,
                    const RenderSettings& s, const std::string& dir) {
  const double x = vp.position.x, y = vp.position.y, z = vp.position.z;
  switch (mode) {
    case Mode::Views: {
      const std::vector<Frame> frames = renderDiscretizedViews(r, x, y, z, s);
      for (size_t i = 0; i < frames.size(); ++i) writeFrame(dir, vp.id + "_" + std::to_string(i), frames[i], a);
      return int(frames.size());
    }
    case Mode::Single: {
      const Frame f = r.render(CameraPose{x, y, z, a.heading * kDegToRad, a.elevation * kDegToRad}, s);
      writeFrame(dir, vp.id, f, a);
      return 1;
    }
    case Mode::Equirect: {
      const Frame f = renderEquirect(r, x, y, z, s.width, s.height, s);
      writeFrame(dir, vp.id + "_equirect", f, a);
      return 6;
    }
    case Mode::Skybox: {
      const Skybox sky = renderSkybox(r, vp.pose, s.width, s);
      writeSkybox(dir, vp.id, sky, a.jpegQuality);
      return 6;
    }
  }
  return 0;
}

std::unique_ptr<Renderer> makeRenderer(const RenderArgs& a) {
  BackendRequest req;
  req.backend = parseBackend(a.backend);
  return createRenderer(req);
}

bool allExist(const std::string& dir, const std::vector<std::string>& names) {
  for (const auto& n : names) {
    if (!fs::exists(joinPath(dir, n))) return false;
  }
  return true;
}

/// Removes temporary files that a killed run left behind (`<name>.tmp.<pid>.<n>`).
void removeStaleTemporaries(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file(ec) && name.find(".tmp.") != std::string::npos) fs::remove(e.path(), ec);
  }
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
  const Mode mode = a.mode();
  const RenderSettings s = makeSettings(a, mode);
  const auto graph = navgraph::NavGraph::loadFile(a.graph);
  const navgraph::Viewpoint& vp = graph->viewpoint(graph->index(a.viewpoint));
  auto renderer = makeRenderer(a);
  scene::LoadOptions lo;
  lo.yUp = a.yUp;
  renderer->setScene(scene::loadScene(a.scene, lo));
  Stopwatch clock;
  const int views = renderViewpoint(*renderer, vp, a, mode, s, a.out);
  std::printf("rendered %s of scan %s with %s: %d view(s) in %.2f s -> %s\n", vp.id.c_str(), graph->scan().c_str(),
              renderer->description().c_str(), views, clock.seconds(), a.out.c_str());
}

void runRenderDataset(const RenderArgs& a) {
  const Mode mode = a.mode();
  const RenderSettings s = makeSettings(a, mode);
  const std::string connDir = joinPath(a.dataset, "connectivity");
  std::vector<std::string> scans;
  if (!a.scans.empty()) {
    size_t b = 0;
    while (b <= a.scans.size()) {
      const size_t e = std::min(a.scans.find(',', b), a.scans.size());
      if (e > b) scans.push_back(a.scans.substr(b, e - b));
      b = e + 1;
    }
  } else {
    scans = navgraph::readScanList(joinPath(connDir, "scans.txt"));
  }
  if (scans.empty()) throw InvalidArgument(a.dataset + ": no scans to render");

  struct Job {
    std::string scan, mesh, dir;
    std::shared_ptr<const navgraph::NavGraph> graph;
    std::vector<int> todo;
  };
  std::vector<Job> jobs;
  size_t total = 0, done = 0;
  for (const auto& scan : scans) {
    Job j;
    j.scan = scan;
    j.graph = navgraph::NavGraph::loadFile(joinPath(connDir, scan + "_connectivity.json"), scan);
    j.mesh = joinPath(joinPath(joinPath(a.dataset, "scans"), scan), scan + ".glb");
    if (!fs::exists(j.mesh)) throw IoError(j.mesh + ": mesh of scan '" + scan + "' not found");
    j.dir = joinPath(a.out, scan);
    if (mode == Mode::Skybox) j.dir = joinPath(j.dir, "matterport_skybox_images");
    for (int i = 0; i < j.graph->size(); ++i) {
      ++total;
      if (allExist(j.dir, outputNames(a, mode, j.graph->viewpoint(i).id))) {
        ++done;
      } else {
        j.todo.push_back(i);
      }
    }
    jobs.push_back(std::move(j));
  }
  const size_t skipped = done;
  Stopwatch clock;
  size_t views = 0;
  std::unique_ptr<Renderer> renderer;
  if (done < total) renderer = makeRenderer(a);
  ProgressBar bar("render " + std::to_string(total) + " viewpoints", total);
  bar.update(done);
  for (const Job& j : jobs) {
    if (j.todo.empty()) continue;
    removeStaleTemporaries(j.dir);
    scene::LoadOptions lo;
    lo.yUp = a.yUp;
    renderer->setScene(scene::loadScene(j.mesh, lo));
    for (int i : j.todo) {
      views += size_t(renderViewpoint(*renderer, j.graph->viewpoint(i), a, mode, s, j.dir));
      bar.update(++done);
    }
  }
  bar.finish();
  const double sec = clock.seconds();
  std::printf("%zu viewpoints of %zu scans: %zu rendered, %zu already done; %zu views in %.1f s (%.1f views/s)%s%s\n",
              total, scans.size(), total - skipped, skipped, views, sec, sec > 0 ? double(views) / sec : 0.0,
              renderer ? " with " : "", renderer ? renderer->description().c_str() : "");
}

}  // namespace

void addRenderCommands(CLI::App& app) {
  auto* render = app.add_subcommand("render", "Render one viewpoint: 36 views, one view, an equirect or a skybox");
  auto a = std::make_shared<RenderArgs>();
  render->add_option("--scene", a->scene, "Mesh of the scan (GLB, OBJ, PLY)")->required();
  render->add_option("--graph", a->graph, "The scan's connectivity JSON")->required();
  render->add_option("--viewpoint", a->viewpoint, "Viewpoint id (camera centre = its position)")->required();
  addOptions(render, *a);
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
