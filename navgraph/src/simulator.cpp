#include "justask/navgraph/simulator.h"

#include <cmath>

#include "justask/core/error.h"

namespace justask::navgraph {

void SimulatorConfig::validate() const {
  camera.validate();
  if (batchSize <= 0) throw InvalidArgument("batch size must be positive, got " + std::to_string(batchSize));
  if (!(minElevation <= maxElevation) || !std::isfinite(minElevation) || !std::isfinite(maxElevation)) {
    throw InvalidArgument("elevation limits must be finite with min <= max, got [" +
                          std::to_string(minElevation) + ", " + std::to_string(maxElevation) + "]");
  }
}

Simulator::Simulator(std::shared_ptr<const NavGraphSet> graphs, SimulatorConfig config)
    : graphs_(std::move(graphs)), config_(config), rng_(config.seed) {
  config_.validate();
  if (!graphs_ || graphs_->size() == 0) throw InvalidArgument("simulator needs at least one graph");
  updateFovFilter();
  states_.resize(size_t(config_.batchSize));
}

void Simulator::updateFovFilter() {
  // Unrestricted navigation: a threshold below every cosine keeps every candidate.
  cosHalfHfov_ = config_.restrictedNavigation ? config_.camera.cosHalfHfov() : -2.0;
}

void Simulator::setCamera(const CameraConfig& camera) {
  camera.validate();
  config_.camera = camera;
  updateFovFilter();
}

void Simulator::setElevationLimits(double minElevation, double maxElevation) {
  SimulatorConfig c = config_;
  c.minElevation = minElevation;
  c.maxElevation = maxElevation;
  c.validate();
  config_ = c;
}

void Simulator::checkSize(size_t n, const char* what) const {
  if (n != size_t(config_.batchSize)) {
    throw InvalidArgument(std::string(what) + ": expected " + std::to_string(config_.batchSize) +
                          " entries (the batch size), got " + std::to_string(n));
  }
}

void Simulator::setHeadingElevation(SimState& s, double heading, double elevation) const {
  if (!std::isfinite(heading) || !std::isfinite(elevation)) {
    throw InvalidArgument("heading and elevation must be finite, got " + std::to_string(heading) +
                          ", " + std::to_string(elevation));
  }
  s.heading = wrapHeading(heading);
  if (config_.discretized) {
    // Snap to the nearest of the 12 headings and the 3 elevations (limits do not apply).
    long step = std::lround(s.heading / kHeadingIncrement);
    if (step == kHeadingCount) step = 0;
    s.heading = double(step) * kHeadingIncrement;
    if (elevation < -kElevationIncrement / 2.0) {
      s.elevation = -kElevationIncrement;
      s.viewIndex = int(step);
    } else if (elevation > kElevationIncrement / 2.0) {
      s.elevation = kElevationIncrement;
      s.viewIndex = int(step) + 2 * kHeadingCount;
    } else {
      s.elevation = 0.0;
      s.viewIndex = int(step) + kHeadingCount;
    }
  } else {
    s.elevation = std::max(std::min(elevation, config_.maxElevation), config_.minElevation);
    s.viewIndex = 0;
  }
}

void Simulator::refresh(SimState& s) const {
  computeNavigable(*s.graph, s.location->index, s.heading, s.elevation, cosHalfHfov_,
                   s.navigableLocations);
}

void Simulator::newEpisode(const std::vector<std::string>& scanIds,
                           const std::vector<std::string>& viewpointIds,
                           const std::vector<double>& headings,
                           const std::vector<double>& elevations) {
  checkSize(scanIds.size(), "newEpisode scanIds");
  checkSize(viewpointIds.size(), "newEpisode viewpointIds");
  checkSize(headings.size(), "newEpisode headings");
  checkSize(elevations.size(), "newEpisode elevations");
  // Validate everything first so that a bad item leaves all states unchanged.
  std::vector<std::pair<const NavGraph*, int>> where(scanIds.size());
  for (size_t i = 0; i < scanIds.size(); ++i) {
    const NavGraph& g = graphs_->get(scanIds[i]);
    const int vp = g.index(viewpointIds[i]);
    if (!g.viewpoint(vp).included) {
      throw InvalidArgument("viewpoint '" + viewpointIds[i] + "' in scan '" + scanIds[i] +
                            "' is excluded from the navigation graph");
    }
    if (!std::isfinite(headings[i]) || !std::isfinite(elevations[i])) {
      throw InvalidArgument("newEpisode batch item " + std::to_string(i) +
                            ": heading and elevation must be finite");
    }
    where[i] = {&g, vp};
  }
  for (size_t i = 0; i < scanIds.size(); ++i) {
    SimState& s = states_[i];
    s.graph = where[i].first;
    s.location = &s.graph->viewpoint(where[i].second);
    s.step = 0;
    setHeadingElevation(s, headings[i], elevations[i]);
    refresh(s);
  }
}

void Simulator::newRandomEpisode(const std::vector<std::string>& scanIds) {
  checkSize(scanIds.size(), "newRandomEpisode scanIds");
  std::vector<std::string> vps;
  std::vector<double> headings, elevations(scanIds.size(), 0.0);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * kPi);
  for (const auto& scan : scanIds) {
    const NavGraph& g = graphs_->get(scan);
    if (g.numIncluded() == 0) throw InvalidArgument("scan '" + scan + "' has no included viewpoints");
    std::uniform_int_distribution<int> pick(0, g.size() - 1);
    int ix = pick(rng_);
    while (!g.viewpoint(ix).included) ix = (ix + 1) % g.size();
    vps.push_back(g.viewpoint(ix).id);
    headings.push_back(angle(rng_));
  }
  newEpisode(scanIds, vps, headings, elevations);
}

void Simulator::act(SimState& s, int index, double dHeading, double dElevation) {
  s.location = s.navigableLocations[size_t(index)].viewpoint;
  s.step += 1;
  double h = dHeading, e = dElevation;
  if (config_.discretized) {
    h = h > 0.0 ? kHeadingIncrement : (h < 0.0 ? -kHeadingIncrement : 0.0);
    e = e > 0.0 ? kElevationIncrement : (e < 0.0 ? -kElevationIncrement : 0.0);
  }
  setHeadingElevation(s, s.heading + h, s.elevation + e);
  refresh(s);
}

void Simulator::checkAction(size_t i, int index, double dHeading, double dElevation) const {
  const SimState& s = states_[i];
  if (!s.graph) throw InvalidArgument("makeAction called before newEpisode");
  if (index < 0 || size_t(index) >= s.navigableLocations.size()) {
    throw InvalidArgument("makeAction batch item " + std::to_string(i) + ": navigable index " +
                          std::to_string(index) + " out of range [0, " +
                          std::to_string(s.navigableLocations.size()) + ") at viewpoint '" +
                          s.location->id + "' in scan '" + s.graph->scan() + "'");
  }
  if (!std::isfinite(dHeading) || !std::isfinite(dElevation)) {
    throw InvalidArgument("makeAction batch item " + std::to_string(i) +
                          ": heading and elevation changes must be finite");
  }
}

void Simulator::makeAction(const std::vector<int>& indices, const std::vector<double>& dHeadings,
                           const std::vector<double>& dElevations) {
  checkSize(indices.size(), "makeAction indices");
  checkSize(dHeadings.size(), "makeAction headings");
  checkSize(dElevations.size(), "makeAction elevations");
  // Validate the whole batch first so that a bad item leaves all states unchanged.
  for (size_t i = 0; i < indices.size(); ++i) checkAction(i, indices[i], dHeadings[i], dElevations[i]);
  for (size_t i = 0; i < indices.size(); ++i) act(states_[i], indices[i], dHeadings[i], dElevations[i]);
}

void Simulator::makeAction(int i, int index, double dHeading, double dElevation) {
  if (i < 0 || i >= config_.batchSize) {
    throw InvalidArgument("makeAction: batch item " + std::to_string(i) + " out of range [0, " +
                          std::to_string(config_.batchSize) + ")");
  }
  checkAction(size_t(i), index, dHeading, dElevation);
  act(states_[size_t(i)], index, dHeading, dElevation);
}

}  // namespace justask::navgraph
