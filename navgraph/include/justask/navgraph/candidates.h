#pragma once
// Candidate views of the panoramic action space (EnvDrop style): for a viewpoint and a
// base heading, every navigable viewpoint seen from any of the 36 discretized views,
// assigned to the view where it is nearest the view centre.

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "justask/navgraph/camera.h"
#include "justask/navgraph/nav_graph.h"

namespace justask::navgraph {

/// One navigable viewpoint of the panoramic action space.
struct CandidateView {
  const Viewpoint* viewpoint = nullptr;  ///< the candidate
  int viewIndex = 0;       ///< the view (0..35) it is nearest the centre of (EnvDrop `pointId`)
  int navigableIndex = 0;  ///< its index in that view's navigable list (EnvDrop `idx`)
  double heading = 0;      ///< radians in [-pi, pi), relative to the base heading
  double elevation = 0;    ///< radians, relative to the horizon
  double absHeading = 0;   ///< radians, world heading of the candidate (EnvDrop `normalized_heading`)
  double centreDistance = 0;  ///< sqrt(relHeading^2 + relElevation^2) within its view, radians
  double distance = 0;     ///< 3D distance, metres
  const std::string& id() const { return viewpoint->id; }
};

using CandidateList = std::vector<CandidateView>;

/// The heading index (0..11, 30 degrees each) nearest a heading in radians.
int nearestHeadingIndex(double heading);

/// Computes candidate views on demand and caches them per (scan, viewpoint, heading index).
/// Queries are thread-safe; a cached query is an atomic load and an index.
class CandidateIndex {
 public:
  /// `camera` is the camera of the 36 views (EnvDrop: 640x480, 60 degrees).
  explicit CandidateIndex(std::shared_ptr<const NavGraphSet> graphs, CameraConfig camera = {});
  ~CandidateIndex();

  /// Candidates of viewpoint `vp` of scan number `scan` (NavGraphSet index), relative to
  /// base heading `headingIndex` * 30 degrees (0..11). Order: first sighting over views
  /// 0..35, as EnvDrop.
  const CandidateList& get(int scan, int vp, int headingIndex) const;
  /// The same by ids; throws NotFound / InvalidArgument.
  const CandidateList& get(const std::string& scan, const std::string& vp, int headingIndex) const;
  /// Computes candidates without the cache (what a cold query costs).
  static CandidateList compute(const NavGraph& graph, int vp, int headingIndex,
                               const CameraConfig& camera);
  const NavGraphSet& graphs() const { return *graphs_; }

 private:
  struct Entry;
  const Entry& entry(int scan, int vp) const;

  std::shared_ptr<const NavGraphSet> graphs_;
  CameraConfig camera_;
  std::vector<std::unique_ptr<std::atomic<const Entry*>[]>> slots_;
  mutable std::mutex mutex_;
  mutable std::vector<std::unique_ptr<const Entry>> owned_;
};

}  // namespace justask::navgraph
