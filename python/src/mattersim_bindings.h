#pragma once
// What the two MatterSim modules (batch API, v0.1 API) share: the Viewpoint class, the image
// buffer class (buffer protocol, MatterSim's cv::Mat) and argument conversion.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <string>
#include <vector>

#include "mattersim_core.h"

namespace justask::python {

namespace py = pybind11;

/// Binds MatterSim's `ViewPoint` (viewpointId, ix, x, y, z, rel_heading, rel_elevation,
/// rel_distance), plus `point` (x, y, z) when `withPoint` (the v0.1 field).
inline void bindViewpoint(py::module_& m, bool withPoint) {
  auto c = py::class_<MsViewpoint>(m, "ViewPoint", "A viewpoint relative to the agent's camera (metres, radians)")
               .def_readonly("viewpointId", &MsViewpoint::viewpointId)
               .def_readonly("ix", &MsViewpoint::ix, "index in the scan's connectivity file")
               .def_readonly("rel_heading", &MsViewpoint::rel_heading, "radians, positive to the right")
               .def_readonly("rel_elevation", &MsViewpoint::rel_elevation, "radians, up positive")
               .def_readonly("rel_distance", &MsViewpoint::rel_distance, "metres (3D)")
               .def("__repr__", [](const MsViewpoint& v) {
                 return "<ViewPoint " + v.viewpointId + " ix=" + std::to_string(v.ix) + ">";
               });
  if (withPoint) {
    c.def_property_readonly(
        "point", [](const MsViewpoint& v) { return py::make_tuple(v.x, v.y, v.z); },
        "camera centre (x, y, z), metres, world z-up");
  } else {
    c.def_readonly("x", &MsViewpoint::x, "metres, world frame z-up")
        .def_readonly("y", &MsViewpoint::y)
        .def_readonly("z", &MsViewpoint::z);
  }
}

/// Binds the image buffer: `np.array(buf, copy=False)` is rows x cols x channels of uint8
/// (rgb, BGR order) or uint16 (depth), sharing the simulator's memory.
inline void bindImage(py::module_& m) {
  py::class_<MsImage, std::shared_ptr<MsImage>>(m, "Mat", py::buffer_protocol())
      .def_buffer([](MsImage& im) -> py::buffer_info {
        const auto item = py::ssize_t(im.itemSize);
        return py::buffer_info(im.bytes.data(), item,
                               im.itemSize == 2 ? py::format_descriptor<uint16_t>::format()
                                                : py::format_descriptor<uint8_t>::format(),
                               3, {py::ssize_t(im.rows), py::ssize_t(im.cols), py::ssize_t(im.channels)},
                               {item * im.channels * im.cols, item * im.channels, item});
      })
      .def_property_readonly("shape", [](const MsImage& im) { return py::make_tuple(im.rows, im.cols, im.channels); });
}

/// Action indices: MatterSim takes unsigned ints, so a negative one is a TypeError.
inline std::vector<int64_t> actionIndices(const std::vector<int64_t>& indices) {
  for (int64_t i : indices) {
    if (i < 0) throw py::type_error("makeAction(): an action index must be a non-negative integer, got " + std::to_string(i));
  }
  return indices;
}

/// The Simulator methods both APIs have, on a class whose `core()` is its MatterSimCore.
template <typename Sim>
void bindSharedSimulatorMethods(py::class_<Sim>& c) {
  c.def("setDatasetPath", [](Sim& s, const std::string& p) { s.core().setDatasetPath(p); })
      .def("setNavGraphPath", [](Sim& s, const std::string& p) { s.core().setNavGraphPath(p); })
      .def("setCameraResolution", [](Sim& s, int w, int h) { s.core().setCameraResolution(w, h); })
      .def("setCameraVFOV", [](Sim& s, double v) { s.core().setCameraVFOV(v); })
      .def("setRenderingEnabled", [](Sim& s, bool v) { s.core().setRenderingEnabled(v); })
      .def("setDiscretizedViewingAngles", [](Sim& s, bool v) { s.core().setDiscretizedViewingAngles(v); })
      .def("setElevationLimits", [](Sim& s, double a, double b) { return s.core().setElevationLimits(a, b); })
      .def("setSeed", [](Sim& s, int v) { s.core().setSeed(v); })
      .def("newEpisode", &Sim::newEpisode)
      .def("getState", &Sim::getState)
      .def("makeAction", &Sim::makeAction)
      .def("close", [](Sim& s) { s.core().close(); });
}

}  // namespace justask::python
