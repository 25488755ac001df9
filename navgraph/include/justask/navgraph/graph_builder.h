#pragma once
// Builds a Matterport-style navigation graph for any scene: viewpoints on walkable floor and
// stair treads about `spacing` apart, edges where the robot can travel straight, `visible`
// from line of sight. World frame: z-up, metres.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "justask/navgraph/nav_graph.h"
#include "justask/scene/ray_caster.h"
#include "justask/scene/robot.h"
#include "justask/scene/scene.h"

namespace justask::navgraph {

struct GraphBuildOptions {
  double spacing = 2.0;   ///< target distance between neighbouring viewpoints, metres
  double maxEdge = 5.0;   ///< longest edge considered, metres (3D, between camera centres)
  double cell = 0.25;     ///< walkability grid cell, metres (keep it below 2 x robot radius)
  uint64_t seed = 1;      ///< seeds the sampling start and the viewpoint ids
  /// Sampling stops when every walkable cell is within coverFactor * spacing (geodesic, over
  /// the walkability grid) of a viewpoint.
  double coverFactor = 0.9;
  int lloydIterations = 6;      ///< geodesic Lloyd relaxation steps after farthest-point sampling
  /// Floors must face up by their winding (counter-clockwise seen from above), as in
  /// Matterport, glTF and the procedural houses: the tops of ceilings and the insides of
  /// solids are then not floor. Turn off for meshes with unreliable winding.
  bool orientedFloors = true;
  double minRegionArea = 3.0;   ///< m^2: smaller isolated walkable regions (furniture tops) are dropped
  double maxCeiling = 8.0;      ///< metres: a walkable cell is roofed when an upward ray hits within this
  double minRoofedFraction = 0.5;  ///< regions with a smaller roofed share are dropped (roof tops)
  /// Pruning (longest edges first, only between viewpoints that both have more than
  /// pruneAboveDegree edges): edge a-c is dropped when a viewpoint b with shorter edges a-b and
  /// b-c sees a and c at an angle of at least pruneAngle degrees (b lies near the segment).
  double pruneAngle = 160.0;
  int pruneAboveDegree = 5;
  /// Then the longest edges of viewpoints with more than maxDegree edges are dropped, while
  /// both ends keep more than max(2, pruneAboveDegree) edges and the graph stays connected.
  int maxDegree = 8;
  bool repair = true;           ///< add viewpoints along walkable paths that join graph pieces of one region
  int maxStranded = 2;          ///< pieces of at most this many viewpoints that repair could not join to
                                ///< their region's largest piece are dropped (pockets between furniture)
  int threads = 0;              ///< worker threads, 0 = all cores (the result does not depend on it)
  bool progress = false;        ///< progress bar on stderr
};

struct GraphBuildResult {
  std::shared_ptr<const NavGraph> graph;
  std::vector<scene::Vec3f> floors;   ///< per viewpoint: the floor point under the camera, metres
  std::vector<int> viewpointRegion;   ///< per viewpoint: its walkable region
  int walkableCells = 0;              ///< standable grid cells (all levels)
  double walkableArea = 0;            ///< m^2, in kept regions
  int regions = 0;                    ///< kept walkable regions
  int droppedRegions = 0;             ///< too small or unroofed
  int candidateEdges = 0;             ///< viewpoint pairs within maxEdge that passed the sweep
  int prunedEdges = 0;                ///< candidate edges removed by pruning
  int repairViewpoints = 0;           ///< viewpoints added to join graph pieces
  int strandedViewpoints = 0;         ///< viewpoints dropped in small pieces repair could not join
  int components = 0;                 ///< connected components of the final graph
  double seconds = 0;                 ///< total build time
  double gridSeconds = 0, samplingSeconds = 0, edgeSeconds = 0, visibleSeconds = 0;
};

/// Builds the graph of `scan` over `scene` for `robot`. Deterministic: the same scene and
/// options give an identical graph (and toJson bytes), whatever the thread count.
GraphBuildResult buildNavGraph(std::shared_ptr<const scene::Scene> scene, const scene::Robot& robot,
                               const GraphBuildOptions& options, const std::string& scan);
/// The same over an existing ray caster (no BVH rebuild).
GraphBuildResult buildNavGraph(const scene::RayCaster& rays, const scene::Robot& robot,
                               const GraphBuildOptions& options, const std::string& scan);

/// The 32-hex-digit viewpoint id of viewpoint `index` (deterministic from scan, seed, index).
std::string builtViewpointId(const std::string& scan, uint64_t seed, int index);

}  // namespace justask::navgraph
