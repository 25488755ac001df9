#pragma once
// The Matterport3D simulator's (MatterSim's) Simulator class on justask: the settings and
// their rules (setters after initialize() ignored except the camera ones and the elevation
// limits, lazy initialize in newEpisode), the original's exceptions (std::invalid_argument
// and std::domain_error become Python's ValueError, std::out_of_range IndexError,
// std::runtime_error RuntimeError), and rendering into per-state BGR / depth buffers that the
// next render overwrites in place. The state machine is navgraph::Simulator; images come from
// Matterport skyboxes (renderer/skybox_view.h) or from meshes through justask's renderers.
// Pure C++ (no Python): the two modules (batch API and v0.1) wrap it.

#include <chrono>
#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "justask/navgraph/simulator.h"

namespace justask::renderer {
class Renderer;
struct SkyboxTextures;
}  // namespace justask::renderer
namespace justask::scene {
class Scene;
}

namespace justask::python {

/// MatterSim's Viewpoint: a value copied out of a state.
struct MsViewpoint {
  std::string viewpointId;
  unsigned int ix = 0;           ///< index into the scan's connectivity file
  double x = 0, y = 0, z = 0;    ///< camera centre, metres (single precision, as MatterSim)
  double rel_heading = 0;        ///< radians, positive to the right of the camera
  double rel_elevation = 0;      ///< radians, up positive, relative to the camera
  double rel_distance = 0;       ///< metres, 3D
};

/// An image buffer (rows x cols x channels of itemSize bytes), MatterSim's cv::Mat.
struct MsImage {
  int rows = 0, cols = 0, channels = 0, itemSize = 1;
  std::vector<uint8_t> bytes;
  void allocate(int r, int c, int ch, int item) {
    rows = r, cols = c, channels = ch, itemSize = item;
    bytes.assign(size_t(r) * size_t(c) * size_t(ch) * size_t(item), 0);
  }
};

/// Accumulating wall-clock timer (MatterSim's Timer).
class MsTimer {
 public:
  void start() {
    if (!running_) begin_ = Clock::now(), running_ = true;
  }
  void stop() {
    if (running_) total_ += std::chrono::duration<double>(Clock::now() - begin_).count();
    running_ = false;
  }
  void reset() { total_ = 0, running_ = false; }
  double seconds() const {
    return total_ + (running_ ? std::chrono::duration<double>(Clock::now() - begin_).count() : 0.0);
  }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point begin_;
  double total_ = 0;
  bool running_ = false;
};

class MatterSimCore {
 public:
  MatterSimCore();
  ~MatterSimCore();
  MatterSimCore(const MatterSimCore&) = delete;
  MatterSimCore& operator=(const MatterSimCore&) = delete;

  // Settings: ignored after initialize() unless noted.
  void setDatasetPath(const std::string& path);
  void setNavGraphPath(const std::string& path);
  void setCameraResolution(int width, int height);  ///< any time (the FOV filter); images keep their size
  void setCameraVFOV(double vfov);                  ///< any time (the FOV filter); radians
  bool setElevationLimits(double min, double max);  ///< any time; false (and unchanged) unless -pi/2 < min < 0 < max < pi/2
  void setRenderingEnabled(bool value);
  void setDiscretizedViewingAngles(bool value);
  void setRestrictedNavigation(bool value);
  void setPreloadingEnabled(bool value);
  void setDepthEnabled(bool value);
  void setBatchSize(unsigned int size);
  void setCacheSize(unsigned int size);
  void setSeed(int seed);

  /// Allocates the states and their images (zeros); loads the graphs only when preloading.
  void initialize();
  bool initialized() const { return initialized_; }
  /// Lists shorter than the batch raise std::out_of_range; longer ones are cut to it.
  /// Unknown scan: std::out_of_range; unknown or excluded viewpoint: std::invalid_argument.
  /// An empty viewpoint id starts at a random viewpoint (the v0.1 rule).
  void newEpisode(const std::vector<std::string>& scanIds, const std::vector<std::string>& viewpointIds,
                  const std::vector<double>& headings, const std::vector<double>& elevations);
  /// MatterSim's random start: viewpoints from the seeded generator, headings from a fresh
  /// default-seeded one (the same headings at every call), elevation 0.
  void newRandomEpisode(const std::vector<std::string>& scanIds);
  /// Before initialize(): std::runtime_error; an index out of range: std::domain_error
  /// "MatterSim: Invalid action index: I in environment E of B" (no state changes then).
  void makeAction(const std::vector<int64_t>& indices, const std::vector<double>& headings,
                  const std::vector<double>& elevations);
  void close();
  void resetTimers();
  std::string timingInfo() const;

  unsigned int batchSize() const { return batchSize_; }
  bool renderingEnabled() const { return rendering_; }
  bool depthEnabled() const { return depth_; }
  /// Whether state i has had an episode.
  bool started(size_t i) const;
  const navgraph::SimState& state(size_t i) const;
  std::shared_ptr<MsImage> rgb(size_t i) const { return rgb_.at(i); }
  std::shared_ptr<MsImage> depth(size_t i) const { return depthImages_.at(i); }
  /// MatterSim's Viewpoint of a navigable location (or of the location: relative values 0).
  static MsViewpoint viewpoint(const navgraph::NavigableLocation& loc);
  static MsViewpoint location(const navgraph::SimState& s);

 private:
  void ensureSimulator();
  void render();
  void renderState(size_t i);
  std::shared_ptr<const renderer::SkyboxTextures> skybox(const navgraph::SimState& s);
  void checkLength(size_t n, const char* what) const;

  // Settings (MatterSim's defaults).
  std::string datasetPath_ = "./data/v1/scans/";
  std::string navGraphPath_ = "./connectivity";
  int width_ = 320, height_ = 240;
  double vfov_ = 0.8;
  double minElevation_ = -0.94, maxElevation_ = 0.94;
  bool rendering_ = true, discretized_ = false, restricted_ = true, preload_ = false, depth_ = false;
  unsigned int batchSize_ = 1, cacheSize_ = 200;
  int seed_ = 1;
  bool initialized_ = false;

  // Set at initialize().
  int renderWidth_ = 0, renderHeight_ = 0;
  double renderVfov_ = 0;
  std::vector<std::shared_ptr<MsImage>> rgb_, depthImages_;

  std::shared_ptr<const navgraph::NavGraphSet> graphs_;
  std::unique_ptr<navgraph::Simulator> sim_;
  std::vector<bool> started_;
  std::default_random_engine generator_;

  // Rendering sources.
  enum class Source { Skybox, Mesh };
  std::map<std::string, Source> sources_;  // by scan
  std::unordered_map<std::string, std::shared_ptr<const renderer::SkyboxTextures>> skyboxes_;
  std::list<std::string> skyboxOrder_;  // least recently used last
  std::unique_ptr<renderer::Renderer> renderer_;
  std::map<std::string, std::shared_ptr<const scene::Scene>> scenes_;
  std::string rendererScan_;
  std::vector<float> depthScratch_;

  MsTimer preloadTimer_, loadTimer_, renderTimer_, readTimer_, processTimer_, wallTimer_;
  unsigned long frames_ = 0;
};

}  // namespace justask::python
