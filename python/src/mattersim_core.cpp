#include "mattersim_core.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/renderer/panorama.h"
#include "justask/renderer/renderer.h"
#include "justask/renderer/skybox_view.h"
#include "justask/scene/mesh_io.h"

namespace justask::python {

namespace fs = std::filesystem;

namespace {

constexpr double kHalfPi = 1.57079632679489661923;
constexpr double kDepthUnitsPerMetre = 4000.0;  // MatterSim's depth: 0.25 mm units

// The one place that turns a viewpoint into the renderer's camera (CameraPose's fields).
renderer::CameraPose cameraAt(const navgraph::Viewpoint& vp, double heading, double elevation) {
  renderer::CameraPose pose;
  pose.position = vp.position;
  pose.heading = heading;
  pose.elevation = elevation;
  return pose;
}

std::string skyboxDir(const std::string& dataset, const std::string& scan) {
  return joinPath(joinPath(dataset, scan), "matterport_skybox_images");
}

std::string meshPath(const std::string& dataset, const std::string& scan) {
  return joinPath(joinPath(joinPath(dataset, "scans"), scan), scan + ".glb");
}

}  // namespace

MatterSimCore::MatterSimCore() = default;
MatterSimCore::~MatterSimCore() = default;

void MatterSimCore::setDatasetPath(const std::string& path) {
  if (!initialized_) datasetPath_ = path;
}
void MatterSimCore::setNavGraphPath(const std::string& path) {
  if (!initialized_) navGraphPath_ = path;
}
void MatterSimCore::setCameraResolution(int width, int height) {
  width_ = width;
  height_ = height;
  if (sim_) sim_->setCamera({width_, height_, vfov_});
}
void MatterSimCore::setCameraVFOV(double vfov) {
  vfov_ = vfov;
  if (sim_) sim_->setCamera({width_, height_, vfov_});
}
bool MatterSimCore::setElevationLimits(double min, double max) {
  if (!(min < 0.0 && min > -kHalfPi && max > 0.0 && max < kHalfPi)) return false;
  minElevation_ = min;
  maxElevation_ = max;
  if (sim_) sim_->setElevationLimits(min, max);
  return true;
}
void MatterSimCore::setRenderingEnabled(bool value) {
  if (!initialized_) rendering_ = value;
}
void MatterSimCore::setDiscretizedViewingAngles(bool value) {
  if (!initialized_) discretized_ = value;
}
void MatterSimCore::setRestrictedNavigation(bool value) {
  if (!initialized_) restricted_ = value;
}
void MatterSimCore::setPreloadingEnabled(bool value) {
  if (!initialized_) preload_ = value;
}
void MatterSimCore::setDepthEnabled(bool value) {
  if (!initialized_) depth_ = value;
}
void MatterSimCore::setBatchSize(unsigned int size) {
  if (!initialized_) batchSize_ = size;
}
void MatterSimCore::setCacheSize(unsigned int size) {
  if (!initialized_) cacheSize_ = size;
}
void MatterSimCore::setSeed(int seed) {
  if (!initialized_) seed_ = seed;
}

void MatterSimCore::initialize() {
  if (initialized_) return;
  if (batchSize_ == 0) throw std::invalid_argument("MatterSim: batch size must be positive, got 0");
  if (width_ <= 0 || height_ <= 0) {
    throw std::invalid_argument("MatterSim: camera resolution must be positive, got " + std::to_string(width_) +
                                "x" + std::to_string(height_));
  }
  renderWidth_ = width_;
  renderHeight_ = height_;
  renderVfov_ = vfov_;
  rgb_.clear();
  depthImages_.clear();
  for (unsigned int i = 0; i < batchSize_; ++i) {
    rgb_.push_back(std::make_shared<MsImage>());
    rgb_.back()->allocate(height_, width_, 3, 1);
    depthImages_.push_back(std::make_shared<MsImage>());
    depthImages_.back()->allocate(height_, width_, 1, 2);
  }
  started_.assign(batchSize_, false);
  initialized_ = true;
  if (preload_ && rendering_) {
    // Load every skybox now, for predictable timing later.
    preloadTimer_.start();
    ensureSimulator();
    for (int g = 0; g < graphs_->size(); ++g) {
      const navgraph::NavGraph& graph = graphs_->at(g);
      if (!fs::is_directory(skyboxDir(datasetPath_, graph.scan()))) continue;
      for (const navgraph::Viewpoint& vp : graph.viewpoints()) {
        navgraph::SimState s;
        s.graph = &graph;
        s.location = &vp;
        skybox(s);
      }
    }
    preloadTimer_.stop();
  }
}

void MatterSimCore::ensureSimulator() {
  if (sim_) return;
  const std::string list = joinPath(navGraphPath_, "scans.txt");
  if (!fs::exists(list)) {
    throw std::invalid_argument("MatterSim: Could not open list of scans at: " + list + ", is path valid?");
  }
  try {
    graphs_ = std::make_shared<const navgraph::NavGraphSet>(navgraph::NavGraphSet::load(navGraphPath_));
  } catch (const Error& e) {
    throw std::invalid_argument(std::string("MatterSim: Could not open navigation graph files: ") + e.what());
  }
  navgraph::SimulatorConfig c;
  c.camera = {width_, height_, vfov_};
  c.discretized = discretized_;
  c.restrictedNavigation = restricted_;
  c.minElevation = minElevation_;
  c.maxElevation = maxElevation_;
  c.batchSize = int(batchSize_);
  c.seed = uint64_t(seed_);
  try {
    sim_ = std::make_unique<navgraph::Simulator>(graphs_, c);
  } catch (const InvalidArgument& e) {
    throw std::invalid_argument(std::string("MatterSim: ") + e.what());
  }
  generator_.seed(std::default_random_engine::result_type(seed_));
}

void MatterSimCore::checkLength(size_t n, const char* what) const {
  if (n < batchSize_) {
    throw std::out_of_range(std::string("MatterSim: ") + what + " has " + std::to_string(n) +
                            " entries, the batch size is " + std::to_string(batchSize_));
  }
}

void MatterSimCore::newEpisode(const std::vector<std::string>& scanIds, const std::vector<std::string>& viewpointIds,
                               const std::vector<double>& headings, const std::vector<double>& elevations) {
  wallTimer_.start();
  processTimer_.start();
  if (!initialized_) initialize();
  ensureSimulator();
  checkLength(scanIds.size(), "scanIds");
  checkLength(viewpointIds.size(), "viewpointIds");
  checkLength(headings.size(), "headings");
  checkLength(elevations.size(), "elevations");
  const size_t n = batchSize_;
  std::vector<std::string> scans(scanIds.begin(), scanIds.begin() + long(n));
  std::vector<std::string> vps(viewpointIds.begin(), viewpointIds.begin() + long(n));
  for (size_t i = 0; i < n; ++i) {
    const int g = graphs_->find(scans[i]);
    if (g < 0) {
      throw std::out_of_range("MatterSim: Unknown scanId: " + scans[i] + " (not in " +
                              joinPath(navGraphPath_, "scans.txt") + ")");
    }
    const navgraph::NavGraph& graph = graphs_->at(g);
    if (vps[i].empty()) {
      std::uniform_int_distribution<int> pick(0, graph.size() - 1);
      int ix = pick(generator_);
      const int first = ix;
      while (!graph.viewpoint(ix).included) {
        ix = (ix + 1) % graph.size();
        if (ix == first) throw std::logic_error("MatterSim: ScanId: " + scans[i] + " has no included viewpoints!");
      }
      vps[i] = graph.viewpoint(ix).id;
    }
    const int vp = graph.find(vps[i]);
    if (vp < 0) {
      throw std::invalid_argument("MatterSim: Could not find viewpointId: " + vps[i] + ", is viewpoint id valid?");
    }
    if (!graph.viewpoint(vp).included) {
      throw std::invalid_argument("MatterSim: ViewpointId: " + vps[i] + ", is excluded from the connectivity graph.");
    }
  }
  try {
    sim_->newEpisode(scans, vps, std::vector<double>(headings.begin(), headings.begin() + long(n)),
                     std::vector<double>(elevations.begin(), elevations.begin() + long(n)));
  } catch (const InvalidArgument& e) {
    throw std::invalid_argument(std::string("MatterSim: ") + e.what());
  }
  started_.assign(n, true);
  if (rendering_) render();
  processTimer_.stop();
}

void MatterSimCore::newRandomEpisode(const std::vector<std::string>& scanIds) {
  if (!initialized_) initialize();
  ensureSimulator();
  std::vector<std::string> vps;
  std::vector<double> headings;
  std::default_random_engine headingGenerator;  // default-seeded at every call, as MatterSim
  std::uniform_real_distribution<double> angle(0.0, 2.0 * navgraph::kPi);
  for (const std::string& scan : scanIds) {
    const int g = graphs_->find(scan);
    if (g < 0) throw std::out_of_range("MatterSim: Unknown scanId: " + scan);
    const navgraph::NavGraph& graph = graphs_->at(g);
    std::uniform_int_distribution<int> pick(0, graph.size() - 1);
    int ix = pick(generator_);
    const int first = ix;
    while (!graph.viewpoint(ix).included) {
      ix = (ix + 1) % graph.size();
      if (ix == first) throw std::logic_error("MatterSim: ScanId: " + scan + " has no included viewpoints!");
    }
    vps.push_back(graph.viewpoint(ix).id);
    headings.push_back(angle(headingGenerator));
  }
  newEpisode(scanIds, vps, headings, std::vector<double>(scanIds.size(), 0.0));
}

void MatterSimCore::makeAction(const std::vector<int64_t>& indices, const std::vector<double>& headings,
                               const std::vector<double>& elevations) {
  processTimer_.start();
  if (!initialized_) throw std::runtime_error("MatterSim: newEpisode must be called before makeAction");
  checkLength(indices.size(), "index");
  checkLength(headings.size(), "heading");
  checkLength(elevations.size(), "elevation");
  const size_t n = batchSize_;
  std::vector<int> idx(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t available = started(i) ? sim_->getState()[i].navigableLocations.size() : 0;
    if (indices[i] < 0 || uint64_t(indices[i]) >= available) {
      std::ostringstream msg;
      msg << "MatterSim: Invalid action index: " << indices[i] << " in environment " << i << " of " << batchSize_;
      throw std::domain_error(msg.str());
    }
    idx[i] = int(indices[i]);
  }
  try {
    sim_->makeAction(idx, std::vector<double>(headings.begin(), headings.begin() + long(n)),
                     std::vector<double>(elevations.begin(), elevations.begin() + long(n)));
  } catch (const InvalidArgument& e) {
    throw std::invalid_argument(std::string("MatterSim: ") + e.what());
  }
  if (rendering_) render();
  processTimer_.stop();
}

bool MatterSimCore::started(size_t i) const { return sim_ && i < started_.size() && started_[i]; }

const navgraph::SimState& MatterSimCore::state(size_t i) const { return sim_->getState().at(i); }

MsViewpoint MatterSimCore::viewpoint(const navgraph::NavigableLocation& loc) {
  MsViewpoint v;
  const navgraph::Viewpoint& p = *loc.viewpoint;
  v.viewpointId = p.id;
  v.ix = unsigned(p.index);
  // MatterSim keeps camera positions in single precision.
  v.x = double(float(p.position.x()));
  v.y = double(float(p.position.y()));
  v.z = double(float(p.position.z()));
  v.rel_heading = loc.relHeading;
  v.rel_elevation = loc.relElevation;
  v.rel_distance = loc.relDistance;
  return v;
}

MsViewpoint MatterSimCore::location(const navgraph::SimState& s) {
  return viewpoint(navgraph::NavigableLocation{s.location, 0.0, 0.0, 0.0});
}

std::shared_ptr<const renderer::SkyboxTextures> MatterSimCore::skybox(const navgraph::SimState& s) {
  const std::string key = s.scanId() + "_" + s.location->id;
  auto it = skyboxes_.find(key);
  if (it != skyboxes_.end()) {
    skyboxOrder_.remove(key);
    skyboxOrder_.push_front(key);
    return it->second;
  }
  const std::string dir = skyboxDir(datasetPath_, s.scanId());
  std::shared_ptr<const renderer::SkyboxTextures> sky;
  try {
    sky = std::make_shared<const renderer::SkyboxTextures>(renderer::loadSkyboxTextures(
        dir, s.location->id, renderer::poseRotation(s.location->pose), depth_));
  } catch (const Error& e) {
    throw std::invalid_argument(std::string("MatterSim: Could not open skybox files at: ") +
                                joinPath(dir, s.location->id + "_skybox_small.jpg") + " (" + e.what() + ")");
  }
  skyboxes_[key] = sky;
  skyboxOrder_.push_front(key);
  // Preloaded images stay; otherwise keep the cacheSize most recently used viewpoints.
  while (!preload_ && skyboxOrder_.size() > std::max<size_t>(cacheSize_, 1)) {
    skyboxes_.erase(skyboxOrder_.back());
    skyboxOrder_.pop_back();
  }
  return sky;
}

void MatterSimCore::render() {
  frames_ += batchSize_;
  for (size_t i = 0; i < batchSize_; ++i) renderState(i);
}

void MatterSimCore::renderState(size_t i) {
  const navgraph::SimState& s = sim_->getState()[i];
  auto src = sources_.find(s.scanId());
  if (src == sources_.end()) {
    // The Matterport skyboxes where the dataset has them, else the scan's mesh.
    Source chosen = Source::Skybox;
    if (!fs::is_directory(skyboxDir(datasetPath_, s.scanId())) && fs::exists(meshPath(datasetPath_, s.scanId()))) {
      chosen = Source::Mesh;
    }
    src = sources_.emplace(s.scanId(), chosen).first;
  }
  MsImage& rgb = *rgb_[i];
  MsImage& depth = *depthImages_[i];
  if (src->second == Source::Skybox) {
    loadTimer_.start();
    const auto sky = skybox(s);
    loadTimer_.stop();
    renderTimer_.start();
    renderer::renderSkyboxView(*sky, s.heading, s.elevation, renderWidth_, renderHeight_, renderVfov_,
                               rgb.bytes.data(),
                               depth_ ? reinterpret_cast<uint16_t*>(depth.bytes.data()) : nullptr,
                               /*threads=*/1);  // one thread per simulator, as the original's one context
    renderTimer_.stop();
    return;
  }
  loadTimer_.start();
  if (!renderer_) {
    try {
      renderer_ = renderer::createRenderer();
    } catch (const Error& e) {
      throw std::runtime_error(std::string("MatterSim: cannot start a renderer: ") + e.what());
    }
  }
  if (rendererScan_ != s.scanId()) {
    auto sc = scenes_.find(s.scanId());
    if (sc == scenes_.end()) {
      try {
        sc = scenes_.emplace(s.scanId(), scene::loadScene(meshPath(datasetPath_, s.scanId()))).first;
      } catch (const Error& e) {
        throw std::invalid_argument(std::string("MatterSim: Could not open the mesh of scan ") + s.scanId() + ": " +
                                    e.what());
      }
    }
    renderer_->setScene(sc->second);
    rendererScan_ = s.scanId();
  }
  loadTimer_.stop();
  renderTimer_.start();
  renderer::RenderSettings settings;
  settings.width = renderWidth_;
  settings.height = renderHeight_;
  settings.vfov = renderVfov_;
  settings.depth = depth_;
  const renderer::Frame f = renderer_->render(cameraAt(*s.location, s.heading, s.elevation), settings);
  renderTimer_.stop();
  readTimer_.start();
  const size_t n = size_t(renderWidth_) * size_t(renderHeight_);
  const uint8_t* in = f.rgb.data.data();
  uint8_t* out = rgb.bytes.data();
  for (size_t p = 0; p < n; ++p) {
    out[3 * p] = in[3 * p + 2];
    out[3 * p + 1] = in[3 * p + 1];
    out[3 * p + 2] = in[3 * p];
  }
  if (depth_) {
    uint16_t* d = reinterpret_cast<uint16_t*>(depth.bytes.data());
    for (size_t p = 0; p < n; ++p) {
      const double v = double(f.depth.data[p]) * kDepthUnitsPerMetre + 0.5;
      d[p] = uint16_t(std::min(65535.0, std::max(0.0, v)));
    }
  }
  readTimer_.stop();
}

void MatterSimCore::close() {
  if (!initialized_) return;
  renderer_.reset();
  rendererScan_.clear();
  scenes_.clear();
  skyboxes_.clear();
  skyboxOrder_.clear();
  initialized_ = false;
}

void MatterSimCore::resetTimers() {
  loadTimer_.reset();
  renderTimer_.reset();
  readTimer_.reset();
  processTimer_.reset();
  wallTimer_.reset();
}

std::string MatterSimCore::timingInfo() const {
  std::ostringstream oss;
  const float f = float(frames_);
  const float wt = float(wallTimer_.seconds() * 1000.0), pt = float(processTimer_.seconds() * 1000.0);
  oss << "Preloading images: " << preloadTimer_.seconds() / 60.0 << " minutes" << std::endl;
  oss << "Rendered " << f << " frames" << std::endl;
  oss << "Wall time: " << wt << " ms, (" << f / wt * 1000 << " fps)" << std::endl;
  oss << "Process time: " << pt << " ms, (" << f / pt * 1000 << " fps)" << std::endl;
  oss << "\tImage loading: " << loadTimer_.seconds() * 1000.0 << " ms" << std::endl;
  oss << "\tRendering: " << renderTimer_.seconds() * 1000.0 << " ms" << std::endl;
  oss << "\tReading rendered image: " << readTimer_.seconds() * 1000.0 << " ms" << std::endl;
  return oss.str();
}

}  // namespace justask::python
