// `justask navgraph build`: a Matterport connectivity graph for any mesh (scene issue).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "commands.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/timer.h"
#include "justask/navgraph/graph_builder.h"
#include "justask/navgraph/graph_stats.h"
#include "justask/scene/mesh_io.h"
#include "justask/scene/robot.h"

namespace justask::app {

namespace {

struct BuildArgs {
  std::string scene;
  std::string out;
  std::string scan;
  std::string robot;
  bool yUp = false;
  bool twoSided = false;
  navgraph::GraphBuildOptions options;
};

bool isFolderTarget(const std::string& out) {
  namespace fs = std::filesystem;
  return fs::is_directory(out) || (!out.empty() && (out.back() == '/' || out.back() == '\\'));
}

// Appends `scan` to `<dir>/scans.txt` unless it is listed already.
void addToScanList(const std::string& dir, const std::string& scan) {
  const std::string path = joinPath(dir, "scans.txt");
  std::string text;
  if (std::filesystem::exists(path)) text = readFile(path);
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    const auto e = line.find_last_not_of(" \t\r");
    if (line.substr(b, e - b + 1) == scan) return;
  }
  if (!text.empty() && text.back() != '\n') text += '\n';
  writeFileAtomic(path, text + scan + "\n");
}

void runBuild(const BuildArgs& a) {
  Stopwatch clock;
  scene::LoadOptions lo;
  lo.yUp = a.yUp;
  const std::shared_ptr<const scene::Scene> sc = scene::loadScene(a.scene, lo);
  const double loadSeconds = clock.seconds();
  const scene::Robot robot = a.robot.empty() ? scene::defaultRobot() : scene::loadRobot(a.robot);
  const std::string scan = a.scan.empty() ? sc->name : a.scan;
  if (scan.empty()) throw InvalidArgument("navgraph build: give --scan (the mesh file has no name)");
  navgraph::GraphBuildOptions o = a.options;
  o.orientedFloors = !a.twoSided;
  o.progress = true;
  const navgraph::GraphBuildResult r = navgraph::buildNavGraph(sc, robot, o, scan);

  std::string path = a.out;
  const bool folder = isFolderTarget(a.out);
  if (folder) path = joinPath(a.out, scan + "_connectivity.json");
  writeFileAtomic(path, r.graph->toJson());
  if (folder) addToScanList(a.out, scan);

  navgraph::NavGraphSet set;
  set.add(r.graph);
  std::cout << "scan " << scan << ": " << sc->triangleCount() << " triangles from " << a.scene << "\n";
  std::cout << navgraph::formatGraphStats(navgraph::computeGraphStats(set));
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "walkable %.1f m^2 in %d region(s) (%d dropped), %d cells; candidate edges %d, pruned %d, "
                "repair viewpoints %d, stranded viewpoints dropped %d\n"
                "time: load %.2f s, build %.2f s (grid %.2f, sampling %.2f, edges %.2f, visibility %.2f)\n",
                r.walkableArea, r.regions, r.droppedRegions, r.walkableCells, r.candidateEdges, r.prunedEdges,
                r.repairViewpoints, r.strandedViewpoints, loadSeconds, r.seconds, r.gridSeconds, r.samplingSeconds, r.edgeSeconds,
                r.visibleSeconds);
  std::cout << buf << "wrote " << path << "\n";
}

}  // namespace

void addNavgraphBuildCommand(CLI::App& navgraph) {
  auto* cmd = navgraph.add_subcommand("build", "Build a Matterport connectivity graph for a mesh (OBJ, PLY, GLB)");
  auto a = std::make_shared<BuildArgs>();
  cmd->add_option("--scene", a->scene, "Mesh file (z-up metres unless --y-up)")->required();
  cmd->add_option("--out", a->out,
                  "Connectivity file to write, or a folder: <out>/<scan>_connectivity.json plus scans.txt")
      ->required();
  cmd->add_option("--scan", a->scan, "Scan id (default: the mesh file's stem)");
  cmd->add_option("--robot", a->robot, "Robot URDF (default: the built-in robot, camera at 1.5 m)");
  cmd->add_flag("--y-up", a->yUp, "The mesh is y-up (habitat-style GLB)");
  cmd->add_flag("--two-sided", a->twoSided, "Ignore the winding of floor triangles (meshes with unreliable winding)");
  cmd->add_option("--spacing", a->options.spacing, "Target distance between viewpoints, metres")->capture_default_str();
  cmd->add_option("--max-edge", a->options.maxEdge, "Longest edge, metres")->capture_default_str();
  cmd->add_option("--cell", a->options.cell, "Walkability grid cell, metres")->capture_default_str();
  cmd->add_option("--seed", a->options.seed, "Seed of the sampling and the viewpoint ids")->capture_default_str();
  cmd->add_option("--threads", a->options.threads, "Worker threads, 0 = all cores")->capture_default_str();
  cmd->callback([a] { runBuild(*a); });
}

}  // namespace justask::app
