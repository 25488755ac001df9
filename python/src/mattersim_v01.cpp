// `import MatterSim` from python/v01: the single-agent API of the Matterport3D simulator's
// v0.1 (what EnvDrop and Recurrent-VLN-BERT drive): init(), newEpisode(scan, viewpoint,
// heading, elevation), makeAction(index, heading, elevation), getState() returning one state,
// a copy taken at the call (rgb a fresh (H, W, 3) uint8 BGR array, None without rendering),
// and `location.point` (x, y, z).

#include <pybind11/numpy.h>

#include <cstring>

#include "mattersim_bindings.h"

namespace justask::python {
namespace {

/// A snapshot of the state (v0.1's SimStatePython).
struct V01State {
  std::string scanId;
  unsigned int step = 0, viewIndex = 0;
  double heading = 0, elevation = 0;
  py::object rgb = py::none();
  py::object location = py::none();
  py::list navigableLocations;
};

class V01Simulator {
 public:
  MatterSimCore& core() { return core_; }
  void newEpisode(const std::string& scan, const std::string& vp, double heading, double elevation) {
    core_.newEpisode({scan}, {vp}, {heading}, {elevation});
  }
  void makeAction(int64_t index, double heading, double elevation) {
    // v0.1 took a signed index: a negative one is an invalid index (ValueError).
    core_.makeAction({index}, {heading}, {elevation});
  }
  V01State getState() {
    V01State out;
    if (!core_.started(0)) return out;
    const navgraph::SimState& s = core_.state(0);
    out.scanId = s.scanId();
    out.step = unsigned(s.step);
    out.viewIndex = unsigned(s.viewIndex);
    out.heading = s.heading;
    out.elevation = s.elevation;
    out.location = py::cast(MatterSimCore::location(s));
    for (const auto& loc : s.navigableLocations) out.navigableLocations.append(MatterSimCore::viewpoint(loc));
    if (core_.renderingEnabled()) {
      const MsImage& im = *core_.rgb(0);
      py::array_t<uint8_t> a({im.rows, im.cols, 3});
      std::memcpy(a.mutable_data(), im.bytes.data(), im.bytes.size());
      out.rgb = std::move(a);
    }
    return out;
  }

 private:
  MatterSimCore core_;
};

}  // namespace
}  // namespace justask::python

using namespace justask::python;

PYBIND11_MODULE(MatterSim, m) {
  m.doc() =
      "The Matterport3D simulator's v0.1 single-agent Python API on justask. Angles in radians: heading "
      "clockwise from world +y, elevation up positive; positions in metres, world z-up.";
  bindViewpoint(m, true);
  py::class_<V01State>(m, "SimState", "The state when getState() was called (a copy)")
      .def_readonly("scanId", &V01State::scanId)
      .def_readonly("step", &V01State::step)
      .def_readonly("viewIndex", &V01State::viewIndex)
      .def_readonly("heading", &V01State::heading)
      .def_readonly("elevation", &V01State::elevation)
      .def_readonly("rgb", &V01State::rgb, "(H, W, 3) uint8 BGR copy, or None without rendering")
      .def_readonly("location", &V01State::location)
      .def_readonly("navigableLocations", &V01State::navigableLocations);
  py::class_<V01Simulator> sim(m, "Simulator");
  sim.def(py::init<>()).def("init", [](V01Simulator& s) { s.core().initialize(); });
  bindSharedSimulatorMethods(sim);
}
