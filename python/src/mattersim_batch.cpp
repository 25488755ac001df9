// `import MatterSim`: the batch API of the Matterport3D simulator's Python binding, on justask.
// States are live views of the simulator's batch item (as the original's shared SimState):
// their fields show the state after the latest newEpisode / makeAction, and rgb / depth are the
// simulator's buffers, overwritten in place at each render.

#include <memory>

#include "mattersim_bindings.h"

namespace justask::python {
namespace {

using Core = std::shared_ptr<MatterSimCore>;

/// One batch item of a simulator.
struct BatchState {
  Core core;
  size_t i = 0;
  bool started() const { return core->started(i); }
};

py::object navigable(const BatchState& s) {
  py::list out;
  if (!s.started()) return std::move(out);
  const navgraph::SimState& st = s.core->state(s.i);
  for (const auto& loc : st.navigableLocations) out.append(MatterSimCore::viewpoint(loc));
  return std::move(out);
}

class BatchSimulator {
 public:
  BatchSimulator() : core_(std::make_shared<MatterSimCore>()) {}
  MatterSimCore& core() { return *core_; }
  void initialize() {
    core_->initialize();
    makeStates();
  }
  void newEpisode(const std::vector<std::string>& scans, const std::vector<std::string>& vps,
                  const std::vector<double>& headings, const std::vector<double>& elevations) {
    for (const auto& vp : vps) {
      // The batch API has no random start: an empty id is an unknown viewpoint.
      if (vp.empty()) throw std::invalid_argument("MatterSim: Could not find viewpointId: , is viewpoint id valid?");
    }
    core_->newEpisode(scans, vps, headings, elevations);
    makeStates();
  }
  void newRandomEpisode(const std::vector<std::string>& scans) {
    core_->newRandomEpisode(scans);
    makeStates();
  }
  void makeAction(const std::vector<int64_t>& indices, const std::vector<double>& headings,
                  const std::vector<double>& elevations) {
    core_->makeAction(actionIndices(indices), headings, elevations);
  }
  py::list getState() {
    makeStates();
    return py::list(states_);  // a new list of the same state objects
  }

 private:
  void makeStates() {
    if (!core_->initialized() || states_.size() == core_->batchSize()) return;
    states_ = py::list();
    for (size_t i = 0; i < core_->batchSize(); ++i) states_.append(BatchState{core_, i});
  }
  Core core_;
  py::list states_;
};

}  // namespace
}  // namespace justask::python

using namespace justask::python;

PYBIND11_MODULE(MatterSim, m) {
  m.doc() =
      "The Matterport3D simulator's Python API (batch version) on justask. Angles in radians: heading "
      "clockwise from world +y, elevation up positive; positions in metres, world z-up.";
  bindViewpoint(m, false);
  bindImage(m);
  py::class_<BatchState>(m, "SimState", "One batch item's state (live: shows the latest step)")
      .def_property_readonly("scanId", [](const BatchState& s) { return s.started() ? s.core->state(s.i).scanId() : std::string(); })
      .def_property_readonly("step", [](const BatchState& s) { return s.started() ? unsigned(s.core->state(s.i).step) : 0u; })
      .def_property_readonly("viewIndex", [](const BatchState& s) { return s.started() ? unsigned(s.core->state(s.i).viewIndex) : 0u; },
                             "0..35 in discretized mode (heading index + 12 * elevation index), 0 otherwise")
      .def_property_readonly("heading", [](const BatchState& s) { return s.started() ? s.core->state(s.i).heading : 0.0; },
                             "radians in [0, 2pi), clockwise from world +y")
      .def_property_readonly("elevation", [](const BatchState& s) { return s.started() ? s.core->state(s.i).elevation : 0.0; },
                             "radians, up positive")
      .def_property_readonly("location", [](const BatchState& s) -> py::object {
        if (!s.started()) return py::none();
        return py::cast(MatterSimCore::location(s.core->state(s.i)));
      })
      .def_property_readonly("navigableLocations", &navigable,
                             "index 0 is the current viewpoint; the rest by angular distance from the view centre")
      .def_property_readonly("rgb", [](const BatchState& s) { return s.core->rgb(s.i); },
                             "(H, W, 3) uint8, BGR, rows top to bottom; overwritten at the next render")
      .def_property_readonly("depth", [](const BatchState& s) { return s.core->depth(s.i); },
                             "(H, W, 1) uint16 z-depth in 0.25 mm units (metres * 4000); 0 = nothing");
  py::class_<BatchSimulator> sim(m, "Simulator");
  sim.def(py::init<>());
  bindSharedSimulatorMethods(sim);
  sim.def("setRestrictedNavigation", [](BatchSimulator& s, bool v) { s.core().setRestrictedNavigation(v); })
      .def("setPreloadingEnabled", [](BatchSimulator& s, bool v) { s.core().setPreloadingEnabled(v); })
      .def("setDepthEnabled", [](BatchSimulator& s, bool v) { s.core().setDepthEnabled(v); })
      .def("setBatchSize", [](BatchSimulator& s, unsigned int v) { s.core().setBatchSize(v); })
      .def("setCacheSize", [](BatchSimulator& s, unsigned int v) { s.core().setCacheSize(v); })
      .def("initialize", &BatchSimulator::initialize)
      .def("newRandomEpisode", &BatchSimulator::newRandomEpisode)
      .def("resetTimers", [](BatchSimulator& s) { s.core().resetTimers(); })
      .def("timingInfo", [](BatchSimulator& s) { return s.core().timingInfo(); });
}
