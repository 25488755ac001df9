#pragma once
// Matterport3D navigation graphs (connectivity JSON), one scan per NavGraph.
// World frame: z-up, metres. See docs/CONVENTIONS.md.

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "justask/core/span.h"

namespace justask::navgraph {

/// A point or direction in the world frame (metres, z-up). Default-constructed: uninitialised
/// (Eigen), so write Vec3::Zero() where a zero is meant.
using Vec3 = Eigen::Vector3d;

/// One panorama of a scan.
struct Viewpoint {
  std::string id;                 ///< `image_id`
  int index = 0;                  ///< position in the connectivity file
  /// Camera-to-world transform (the file's 16 numbers are its rows, top to bottom).
  Eigen::Matrix4d pose = Eigen::Matrix4d::Zero();
  Vec3 position = Vec3::Zero();   ///< camera centre (the pose's translation column), metres
  double height = 0;              ///< camera height above the floor, metres
  bool hasHeight = false;         ///< whether the file gave `height`
  bool included = false;          ///< excluded viewpoints are not part of the graph
  /// Floor height under the camera, metres (position.z() - height; position.z() if unknown).
  double floorHeight() const { return position.z() - (hasHeight ? height : 0.0); }
};

/// A directed navigable transition (`unobstructed[from][target]`, target included) with the
/// geometry the Matterport3D simulator derives from it, in the same single precision.
struct NavEdge {
  int target = 0;          ///< viewpoint index
  float dx = 0, dy = 0;    ///< horizontal offset to the target, metres (float, as MatterSim)
  float ux = 0, uy = 0;    ///< the same offset normalised
  double elevation = 0;    ///< atan2(dz, |dxy|), radians, before subtracting the camera's
  double distance = 0;     ///< 3D distance between camera centres, metres
};

/// A graph neighbour and the edge weight to it.
struct Neighbor {
  int index = 0;      ///< viewpoint index
  double weight = 0;  ///< 3D distance, metres
};

/// An undirected graph edge between two included viewpoints.
struct GraphEdge {
  int a = 0, b = 0;    ///< viewpoint indices, a < b
  double weight = 0;   ///< 3D distance between camera centres, metres (double precision)
};

class Geodesics;

/// The immutable navigation graph of one scan. Thread-safe; geodesics are computed on first
/// use and cached.
class NavGraph {
 public:
  /// Parses connectivity JSON text. `source` names the file in error messages.
  /// Throws FormatError naming the source, the viewpoint index and the key.
  static std::shared_ptr<const NavGraph> parse(const std::string& scan, const std::string& text,
                                               const std::string& source);
  /// Loads `<dir>/<scan>_connectivity.json` style files; the scan id is taken from the
  /// file name unless given.
  static std::shared_ptr<const NavGraph> loadFile(const std::string& path,
                                                  const std::string& scan = "");
  /// Builds a graph from viewpoints and a dense row-major unobstructed (and visible)
  /// matrix of size n*n. Used by tests and graph builders.
  static std::shared_ptr<const NavGraph> fromData(const std::string& scan,
                                                  std::vector<Viewpoint> viewpoints,
                                                  std::vector<uint8_t> unobstructed,
                                                  std::vector<uint8_t> visible = {});

  ~NavGraph();
  NavGraph(const NavGraph&) = delete;
  NavGraph& operator=(const NavGraph&) = delete;

  const std::string& scan() const { return scan_; }
  /// Number of viewpoints, included or not.
  int size() const { return int(viewpoints_.size()); }
  const Viewpoint& viewpoint(int i) const { return viewpoints_[size_t(i)]; }
  const std::vector<Viewpoint>& viewpoints() const { return viewpoints_; }
  /// Index of a viewpoint id, or -1.
  int find(std::string_view id) const;
  /// Index of a viewpoint id; throws NotFound naming the scan.
  int index(std::string_view id) const;

  /// Directed navigable transitions from i (MatterSim: unobstructed[i][j] and included[j]).
  Span<NavEdge> navigable(int i) const;
  /// Undirected graph neighbours of an included viewpoint.
  Span<Neighbor> neighbors(int i) const;
  bool unobstructed(int i, int j) const { return unobstructed_[size_t(i) * size_t(size()) + size_t(j)] != 0; }
  bool visible(int i, int j) const { return visible_[size_t(i) * size_t(size()) + size_t(j)] != 0; }
  /// Undirected edges between included viewpoints (a < b).
  const std::vector<GraphEdge>& edges() const { return edges_; }
  int numIncluded() const { return numIncluded_; }
  /// Whether i and j share an undirected edge.
  bool adjacent(int i, int j) const;

  /// Geodesic (shortest-path) distance in metres; +inf when unreachable.
  double distance(int i, int j) const;
  /// Shortest path from i to j, both included; empty when unreachable.
  std::vector<int> shortestPath(int i, int j) const;
  /// The viewpoint after `from` on a shortest path to `to` (`from` itself when equal, -1
  /// when unreachable).
  int nextHop(int from, int to) const;

  /// Connectivity JSON in the published Matterport format.
  std::string toJson() const;

 private:
  NavGraph() = default;
  void finalize();
  const Geodesics& geodesics() const;

  std::string scan_;
  std::vector<Viewpoint> viewpoints_;
  std::unordered_map<std::string_view, int> byId_;
  std::vector<uint8_t> unobstructed_;  // n*n row-major
  std::vector<uint8_t> visible_;       // n*n row-major
  std::vector<NavEdge> navEdges_;
  std::vector<size_t> navOffsets_;
  std::vector<Neighbor> neighborList_;
  std::vector<size_t> neighborOffsets_;
  std::vector<GraphEdge> edges_;
  int numIncluded_ = 0;
  mutable std::once_flag geodesicsOnce_;
  mutable std::unique_ptr<Geodesics> geodesics_;
};

/// The graphs of a set of scans, e.g. all 90 Matterport3D scans.
class NavGraphSet {
 public:
  NavGraphSet() = default;
  /// Loads a folder of `<scan>_connectivity.json` files: the scans listed in `scans` or,
  /// when empty, every scan in `<dir>/scans.txt`. `path` may also be one connectivity
  /// file. Files are parsed in parallel with `threads` threads (0 = all cores).
  static NavGraphSet load(const std::string& path, const std::vector<std::string>& scans = {},
                          int threads = 0);
  /// Adds a graph; throws InvalidArgument when the scan is already present.
  void add(std::shared_ptr<const NavGraph> graph);

  int size() const { return int(graphs_.size()); }
  const NavGraph& at(int i) const { return *graphs_[size_t(i)]; }
  std::shared_ptr<const NavGraph> shared(int i) const { return graphs_[size_t(i)]; }
  /// Index of a scan, or -1.
  int find(const std::string& scan) const;
  /// The graph of a scan; throws NotFound.
  const NavGraph& get(const std::string& scan) const;
  /// Index of a scan; throws NotFound.
  int index(const std::string& scan) const;
  const std::string& source() const { return source_; }

 private:
  std::vector<std::shared_ptr<const NavGraph>> graphs_;
  std::unordered_map<std::string, int> byScan_;
  std::string source_;
};

/// Reads a scans.txt file (one scan id per line; blank lines and '#' comments ignored).
std::vector<std::string> readScanList(const std::string& path);

}  // namespace justask::navgraph
