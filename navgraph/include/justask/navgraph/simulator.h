#pragma once
// A batched simulator with the Matterport3D simulator's state machine (no rendering):
// newEpisode / newRandomEpisode / makeAction / getState, discretized and continuous modes.

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "justask/navgraph/camera.h"
#include "justask/navgraph/nav_graph.h"
#include "justask/navgraph/navigable.h"

namespace justask::navgraph {

/// Simulator settings. Defaults: the R2R camera (640x480, 60 degrees), continuous mode
/// like MatterSim's default, elevation limits +-0.94 rad.
struct SimulatorConfig {
  CameraConfig camera;
  bool discretized = false;     ///< 36-view mode: 30-degree steps, snapped angles
  double minElevation = -0.94;  ///< radians, continuous mode only
  double maxElevation = 0.94;   ///< radians, continuous mode only
  /// MatterSim's setRestrictedNavigation: only viewpoints within the horizontal FOV are
  /// navigable (true, the default); false offers every unobstructed included neighbour.
  bool restrictedNavigation = true;
  int batchSize = 1;            ///< number of parallel episodes
  uint64_t seed = 1;            ///< for newRandomEpisode
  /// Throws InvalidArgument naming the bad setting.
  void validate() const;
};

/// The state of one episode. `navigableLocations[0]` is the current viewpoint.
struct SimState {
  const NavGraph* graph = nullptr;     ///< the scan's graph (owned by the simulator's set)
  const Viewpoint* location = nullptr; ///< current viewpoint
  int step = 0;                        ///< number of makeAction calls since newEpisode
  double heading = 0;                  ///< radians in [0, 2pi), clockwise from +y
  double elevation = 0;                ///< radians, up positive
  int viewIndex = 0;                   ///< 0..35 in discretized mode, 0 in continuous mode
  std::vector<NavigableLocation> navigableLocations;
  const std::string& scanId() const { return graph->scan(); }
};

class Simulator {
 public:
  Simulator(std::shared_ptr<const NavGraphSet> graphs, SimulatorConfig config);

  const SimulatorConfig& config() const { return config_; }
  /// Changes the camera (what the FOV filter sees) from the next newEpisode / makeAction on,
  /// as MatterSim's camera setters do after initialize(). Throws InvalidArgument.
  void setCamera(const CameraConfig& camera);
  /// Changes the continuous-mode elevation limits (radians) from the next state on.
  /// Throws InvalidArgument unless finite with min <= max.
  void setElevationLimits(double minElevation, double maxElevation);
  int batchSize() const { return config_.batchSize; }

  /// Starts one episode per batch item. Every vector has batchSize entries; angles in
  /// radians. Throws NotFound for an unknown scan or viewpoint, InvalidArgument for an
  /// excluded viewpoint or a wrong vector size.
  void newEpisode(const std::vector<std::string>& scanIds, const std::vector<std::string>& viewpointIds,
                  const std::vector<double>& headings, const std::vector<double>& elevations);
  /// Starts episodes at random included viewpoints with a random heading, elevation 0.
  void newRandomEpisode(const std::vector<std::string>& scanIds);
  /// One action per batch item: index into navigableLocations (0 = stay), heading and
  /// elevation change in radians (discretized mode: only the sign counts).
  /// Throws InvalidArgument for an index out of range; no state changes then.
  void makeAction(const std::vector<int>& indices, const std::vector<double>& dHeadings,
                  const std::vector<double>& dElevations);
  /// Single-episode convenience for batch item `i`.
  void makeAction(int i, int index, double dHeading, double dElevation);

  const std::vector<SimState>& getState() const { return states_; }
  const NavGraphSet& graphs() const { return *graphs_; }

 private:
  void updateFovFilter();
  void checkSize(size_t n, const char* what) const;
  void checkAction(size_t i, int index, double dHeading, double dElevation) const;
  void setHeadingElevation(SimState& s, double heading, double elevation) const;
  void refresh(SimState& s) const;
  void act(SimState& s, int index, double dHeading, double dElevation);

  std::shared_ptr<const NavGraphSet> graphs_;
  SimulatorConfig config_;
  double cosHalfHfov_;
  std::vector<SimState> states_;
  std::mt19937_64 rng_;
};

}  // namespace justask::navgraph
