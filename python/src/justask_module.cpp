// justask._core: the toolkit's libraries for Python (the `justask` package wraps it; its
// docstrings say the units and frames). Every function is one library call plus the
// conversion of its inputs and outputs to numpy arrays; nothing here computes on its own.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "justask/core/error.h"
#include "justask/features/extractor.h"
#include "justask/features/feature_store.h"
#include "justask/features/precompute.h"
#include "justask/features/render_dataset.h"
#include "justask/navgraph/camera.h"
#include "justask/navgraph/nav_graph.h"
#include "justask/navgraph/navigable.h"
#include "justask/renderer/image.h"
#include "justask/renderer/panorama.h"
#include "justask/renderer/renderer.h"
#include "justask/renderer/skybox_view.h"
#include "justask/scene/mesh_io.h"
#include "justask/scene/procedural_house.h"
#include "justask/scene/scene_export.h"
#include "justask/tasks/dataset.h"
#include "justask/tasks/metrics.h"
#include "justask/tasks/r2r_tasks.h"
#include "justask/tasks/trajectory.h"

namespace py = pybind11;
using namespace justask;

namespace {

// pybind11 holders cannot be const: graphs are immutable through their own const API.
using Graph = std::shared_ptr<navgraph::NavGraph>;

// ---- arrays ----------------------------------------------------------------------------------

py::array_t<uint8_t> rgbArray(const renderer::ImageRGB& im) {
  py::array_t<uint8_t> a({im.height, im.width, 3});
  std::memcpy(a.mutable_data(), im.data.data(), im.data.size());
  return a;
}

renderer::ImageRGB imageFromArray(const py::array_t<uint8_t, py::array::c_style | py::array::forcecast>& a) {
  if (a.ndim() != 3 || a.shape(2) != 3) throw InvalidArgument("an image must be (H, W, 3) uint8 RGB");
  renderer::ImageRGB im;
  im.height = int(a.shape(0));
  im.width = int(a.shape(1));
  im.data.assign(a.data(), a.data() + a.size());
  return im;
}

py::dict frameDict(const renderer::Frame& f) {
  py::dict d;
  if (!f.rgb.data.empty()) d["rgb"] = rgbArray(f.rgb);
  if (!f.depth.data.empty()) {
    py::array_t<float> a({f.depth.height, f.depth.width});
    std::memcpy(a.mutable_data(), f.depth.data.data(), f.depth.data.size() * sizeof(float));
    d["depth"] = a;
  }
  if (!f.labels.category.empty()) {
    py::array_t<int32_t> c({f.labels.height, f.labels.width}), i({f.labels.height, f.labels.width});
    std::memcpy(c.mutable_data(), f.labels.category.data(), f.labels.category.size() * sizeof(int32_t));
    std::memcpy(i.mutable_data(), f.labels.instance.data(), f.labels.instance.size() * sizeof(int32_t));
    d["category"] = c;
    d["instance"] = i;
  }
  return d;
}

// Stacks the frames' arrays: rgb (N, H, W, 3), depth / category / instance (N, H, W).
py::dict stackFrames(const std::vector<renderer::Frame>& frames) {
  py::dict out;
  py::list parts;
  for (const auto& f : frames) parts.append(frameDict(f));
  py::module_ np = py::module_::import("numpy");
  for (const char* key : {"rgb", "depth", "category", "instance"}) {
    if (frames.empty() || !parts[0].cast<py::dict>().contains(key)) continue;
    py::list items;
    for (auto p : parts) items.append(p.cast<py::dict>()[key]);
    out[key] = np.attr("stack")(items);
  }
  return out;
}

// ---- graphs ----------------------------------------------------------------------------------

int vpIndex(const navgraph::NavGraph& g, const py::object& v) {
  if (py::isinstance<py::int_>(v)) {
    const int i = v.cast<int>();
    if (i < 0 || i >= g.size()) throw InvalidArgument("viewpoint index " + std::to_string(i) + " out of range");
    return i;
  }
  return g.index(v.cast<std::string>());
}

std::vector<std::string> pathIds(const navgraph::NavGraph& g, const std::vector<int>& path) {
  std::vector<std::string> out;
  for (int i : path) out.push_back(g.viewpoint(i).id);
  return out;
}

// ---- renderer --------------------------------------------------------------------------------

struct PyRenderer {
  std::unique_ptr<renderer::Renderer> r;
  std::shared_ptr<const scene::Scene> scene;
};

renderer::RenderSettings settingsOf(int width, int height, double vfov, bool rgb, bool depth, bool semantic,
                                    bool unlit, bool euclidean, int antialias) {
  renderer::RenderSettings s;
  s.width = width;
  s.height = height;
  s.vfov = vfov;
  s.rgb = rgb;
  s.depth = depth;
  s.semantic = semantic;
  s.shading = unlit ? renderer::Shading::Unlit : renderer::Shading::Lit;
  s.euclideanDepth = euclidean;
  s.antialias = antialias;
  s.validate();
  return s;
}

// The one place that fills the renderer's camera from Python values.
renderer::CameraPose poseOf(const std::array<double, 3>& p, double heading, double elevation) {
  renderer::CameraPose c;
  c.position = {p[0], p[1], p[2]};
  c.heading = heading;
  c.elevation = elevation;
  return c;
}

PyRenderer& withScene(PyRenderer& r) {
  if (!r.scene) throw Error("no scene: call set_scene first");
  return r;
}

Eigen::Matrix4d poseFromArray(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
  if (a.size() != 16) throw InvalidArgument("a pose is a 4x4 (or 16-value row-major) array");
  Eigen::Matrix4d p;
  for (int k = 0; k < 16; ++k) p(k / 4, k % 4) = a.data()[k];
  return p;
}

// ---- scenes ----------------------------------------------------------------------------------

py::array_t<float> vec3Array(const std::vector<scene::Vec3f>& v) {
  py::array_t<float> a({py::ssize_t(v.size()), py::ssize_t(3)});
  for (size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) a.mutable_data()[3 * i + size_t(k)] = v[i][k];
  return a;
}

py::list boundsList(const scene::Bounds& b) {
  py::list out;
  out.append(py::make_tuple(b.min[0], b.min[1], b.min[2]));
  out.append(py::make_tuple(b.max[0], b.max[1], b.max[2]));
  return out;
}

// A scene as numpy arrays: vertices, triangles, per-triangle semantic ids, rooms and levels.
py::dict sceneDict(const scene::Scene& s) {
  py::dict d;
  d["scan"] = s.name;
  d["positions"] = vec3Array(s.positions);
  d["normals"] = vec3Array(s.normals);
  const size_t t = s.indices.size() / 3;
  py::array_t<uint32_t> tri({py::ssize_t(t), py::ssize_t(3)});
  std::memcpy(tri.mutable_data(), s.indices.data(), s.indices.size() * sizeof(uint32_t));
  d["triangles_index"] = tri;
  d["triangles"] = t;
  const std::vector<py::ssize_t> shape{py::ssize_t(t)};
  py::array_t<int32_t> cat(shape), inst(shape), room(shape);
  for (size_t i = 0; i < t; ++i) {
    const scene::SemanticIds ids = i < s.triangleSemantics.size() ? s.triangleSemantics[i] : scene::SemanticIds{};
    cat.mutable_data()[i] = ids.category;
    inst.mutable_data()[i] = ids.instance;
    room.mutable_data()[i] = ids.room;
  }
  d["category"] = cat;
  d["instance"] = inst;
  d["room"] = room;
  py::list rooms;
  for (const auto& r : s.rooms) {
    py::dict e;
    e["index"] = r.index;
    e["type"] = r.type;
    e["code"] = std::string(1, r.code);
    e["level"] = r.level;
    e["bounds"] = boundsList(r.box);
    rooms.append(e);
  }
  d["rooms"] = rooms;
  d["levels"] = s.levels.size();
  d["bounds"] = boundsList(s.bounds);
  return d;
}

// ---- tasks -----------------------------------------------------------------------------------

// A JSON value as Python objects (numbers keep NaN, which JSON text cannot).
py::object toPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& v : j) l.append(toPython(v));
      return std::move(l);
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = toPython(it.value());
      return std::move(d);
    }
    default: break;
  }
  throw Error("cannot convert a JSON " + std::string(j.type_name()) + " to Python");
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "justask's C++ libraries (see the justask package for the documented API)";

  // Errors: justask's types to Python's (IoError -> OSError, bad input -> ValueError).
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const NotFound& e) {
      PyErr_SetString(PyExc_KeyError, e.what());
    } catch (const InvalidArgument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const FormatError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const Error& e) {
      error(e.what());
    }
  });

  // ---- navigation graphs ----
  py::class_<navgraph::NavGraph, Graph>(m, "NavGraph")
      .def_static("load", [](const std::string& path, const std::string& scan) { return std::const_pointer_cast<navgraph::NavGraph>(navgraph::NavGraph::loadFile(path, scan)); },
                  py::arg("path"), py::arg("scan") = "")
      .def_property_readonly("scan", &navgraph::NavGraph::scan)
      .def("__len__", &navgraph::NavGraph::size)
      .def_property_readonly("viewpoint_ids", [](const navgraph::NavGraph& g) {
        std::vector<std::string> ids;
        for (const auto& v : g.viewpoints()) ids.push_back(v.id);
        return ids;
      })
      .def_property_readonly("positions", [](const navgraph::NavGraph& g) {
        py::array_t<double> a({g.size(), 3});
        auto w = a.mutable_unchecked<2>();
        for (int i = 0; i < g.size(); ++i)
          for (int k = 0; k < 3; ++k) w(i, k) = g.viewpoint(i).position[k];
        return a;
      })
      .def_property_readonly("poses", [](const navgraph::NavGraph& g) {
        py::array_t<double> a({g.size(), 4, 4});
        double* w = a.mutable_data();
        for (int i = 0; i < g.size(); ++i)
          for (int k = 0; k < 16; ++k) w[i * 16 + k] = g.viewpoint(i).pose(k / 4, k % 4);
        return a;
      })
      .def_property_readonly("heights", [](const navgraph::NavGraph& g) {
        py::array_t<double> a(g.size());
        for (int i = 0; i < g.size(); ++i) a.mutable_data()[i] = g.viewpoint(i).height;
        return a;
      })
      .def_property_readonly("included", [](const navgraph::NavGraph& g) {
        py::array_t<bool> a(g.size());
        for (int i = 0; i < g.size(); ++i) a.mutable_data()[i] = g.viewpoint(i).included;
        return a;
      })
      .def_property_readonly("edges", [](const navgraph::NavGraph& g) {
        const auto& e = g.edges();
        py::array_t<int32_t> a({py::ssize_t(e.size()), py::ssize_t(2)});
        py::array_t<double> w(py::ssize_t(e.size()));
        for (size_t i = 0; i < e.size(); ++i) {
          a.mutable_data()[2 * i] = e[i].a;
          a.mutable_data()[2 * i + 1] = e[i].b;
          w.mutable_data()[i] = e[i].weight;
        }
        return py::make_tuple(a, w);
      })
      .def("index", [](const navgraph::NavGraph& g, const std::string& id) { return g.index(id); })
      .def("distance", [](const navgraph::NavGraph& g, const py::object& a, const py::object& b) {
        return g.distance(vpIndex(g, a), vpIndex(g, b));
      })
      .def("distances", [](const navgraph::NavGraph& g) {
        py::array_t<double> a({g.size(), g.size()});
        auto w = a.mutable_unchecked<2>();
        for (int i = 0; i < g.size(); ++i)
          for (int j = 0; j < g.size(); ++j) w(i, j) = g.distance(i, j);
        return a;
      })
      .def("shortest_path", [](const navgraph::NavGraph& g, const py::object& a, const py::object& b) {
        return pathIds(g, g.shortestPath(vpIndex(g, a), vpIndex(g, b)));
      })
      .def("neighbors", [](const navgraph::NavGraph& g, const py::object& v) {
        std::vector<std::string> out;
        for (const auto& n : g.neighbors(vpIndex(g, v))) out.push_back(g.viewpoint(n.index).id);
        return out;
      })
      .def("navigable", [](const navgraph::NavGraph& g, const py::object& v, double heading, double elevation,
                           int width, int height, double vfov) {
        const navgraph::CameraConfig cam{width, height, vfov};
        cam.validate();
        std::vector<navgraph::NavigableLocation> locs;
        navgraph::computeNavigable(g, vpIndex(g, v), heading, elevation, cam.cosHalfHfov(), locs);
        py::list out;
        for (const auto& l : locs) out.append(py::make_tuple(l.id(), l.relHeading, l.relElevation, l.relDistance));
        return out;
      }, py::arg("viewpoint"), py::arg("heading"), py::arg("elevation"), py::arg("width") = 640,
         py::arg("height") = 480, py::arg("vfov") = navgraph::kPi / 3.0)
      .def("to_json", &navgraph::NavGraph::toJson);

  m.def("read_scan_list", &navgraph::readScanList);

  // ---- rendering ----
  py::class_<PyRenderer>(m, "Renderer")
      .def(py::init([](const std::string& backend, int threads) {
             renderer::BackendRequest req;
             req.backend = renderer::parseBackend(backend);
             req.threads = threads;
             auto r = std::make_unique<PyRenderer>();
             r->r = renderer::createRenderer(req);
             return r;
           }),
           py::arg("backend") = "auto", py::arg("threads") = 0)
      .def_property_readonly("description", [](const PyRenderer& r) { return r.r->description(); })
      .def("set_scene", [](PyRenderer& r, const std::string& path, bool yUp) {
        scene::LoadOptions lo;
        lo.yUp = yUp;
        r.scene = scene::loadScene(path, lo);
        r.r->setScene(r.scene);
      }, py::arg("path"), py::arg("y_up") = false)
      .def("render", [](PyRenderer& r, const std::array<double, 3>& p, double h, double e, int w, int hh, double vfov,
                        bool rgb, bool depth, bool semantic, bool unlit, bool euclidean, int aa) {
        const auto s = settingsOf(w, hh, vfov, rgb, depth, semantic, unlit, euclidean, aa);
        renderer::Frame f;
        {
          py::gil_scoped_release nogil;
          f = withScene(r).r->render(poseOf(p, h, e), s);
        }
        return frameDict(f);
      })
      .def("render_views", [](PyRenderer& r, const std::array<double, 3>& p, int w, int hh, double vfov, bool rgb,
                              bool depth, bool semantic, bool unlit, bool euclidean, int aa) {
        const auto s = settingsOf(w, hh, vfov, rgb, depth, semantic, unlit, euclidean, aa);
        std::vector<renderer::Frame> frames;
        {
          py::gil_scoped_release nogil;
          frames = renderer::renderDiscretizedViews(*withScene(r).r, Eigen::Vector3d(p[0], p[1], p[2]), s);
        }
        return stackFrames(frames);
      })
      .def("render_equirect", [](PyRenderer& r, const std::array<double, 3>& p, int w, int hh, bool rgb, bool depth,
                                 bool semantic, bool unlit, int aa) {
        auto s = settingsOf(w, hh, 1.0, rgb, depth, semantic, unlit, true, aa);
        renderer::Frame f;
        {
          py::gil_scoped_release nogil;
          f = renderer::renderEquirect(*withScene(r).r, Eigen::Vector3d(p[0], p[1], p[2]), w, hh, s);
        }
        return frameDict(f);
      })
      .def("render_snapshot", [](PyRenderer& r, const navgraph::NavGraph& g, const py::object& v, double heading,
                                 double elevation, const py::object& candidates, const std::string& kind, int w,
                                 int hh, double vfov) {
        const int at = vpIndex(g, v);
        std::vector<int> marked;
        if (candidates.is_none()) {
          marked = features::snapshotCandidates(g, at, heading);
        } else {
          for (const auto& c : candidates) marked.push_back(vpIndex(g, py::reinterpret_borrow<py::object>(c)));
        }
        renderer::SnapshotOptions o;
        o.kind = renderer::parseSnapshotKind(kind);
        const auto s = settingsOf(w, hh, vfov, true, false, false, false, false, 1);
        renderer::SnapshotLayout layout;
        renderer::ImageRGB im;
        {
          py::gil_scoped_release nogil;
          im = features::renderSnapshot(*withScene(r).r, r.scene, g, at, heading, elevation, marked, s, o, &layout);
        }
        py::list markers;
        const auto& drawn = o.kind == renderer::SnapshotKind::Panorama ? layout.markers : layout.viewMarkers;
        for (const auto& mk : drawn) {
          py::dict d;
          d["label"] = mk.label;
          d["viewpoint"] = g.viewpoint(marked.at(size_t(mk.label - 1))).id;
          d["x"] = mk.x;
          d["y"] = mk.y;
          d["radius"] = mk.radius;
          d["visible"] = mk.visible;
          markers.append(d);
        }
        py::dict d;
        d["rgb"] = rgbArray(im);
        d["markers"] = markers;
        return d;
      }, py::arg("graph"), py::arg("viewpoint"), py::arg("heading"), py::arg("elevation") = 0.0,
         py::arg("candidates") = py::none(), py::arg("kind") = "panorama", py::arg("width") = 640,
         py::arg("height") = 480, py::arg("vfov") = navgraph::kPi / 3.0)
      .def("render_skybox", [](PyRenderer& r, const py::array_t<double, py::array::c_style | py::array::forcecast>& pose,
                               int size, bool depth, bool unlit) {
        auto s = settingsOf(size, size, 1.0, true, depth, false, unlit, true, 1);
        const auto sky = renderer::renderSkybox(*withScene(r).r, poseFromArray(pose), size, s);
        py::list faces;
        for (const auto& f : sky.faces) faces.append(rgbArray(f));
        py::dict d;
        d["rgb"] = py::module_::import("numpy").attr("stack")(faces);
        if (depth) {
          py::array_t<float> a({6, size, size});
          for (int k = 0; k < 6; ++k)
            std::memcpy(a.mutable_data() + size_t(k) * size_t(size) * size_t(size), sky.depth[size_t(k)].data.data(),
                        size_t(size) * size_t(size) * sizeof(float));
          d["depth"] = a;
        }
        return d;
      });

  m.def("skybox_view", [](const std::string& dir, const std::string& pano,
                          const py::array_t<double, py::array::c_style | py::array::forcecast>& pose, double heading,
                          double elevation, int width, int height, double vfov, bool depth) {
    const auto sky = renderer::loadSkyboxTextures(dir, pano, renderer::poseRotation(poseFromArray(pose)), depth);
    py::array_t<uint8_t> bgr({height, width, 3});
    py::dict d;
    if (depth) {
      py::array_t<uint16_t> dm({height, width});
      renderer::renderSkyboxView(sky, heading, elevation, width, height, vfov, bgr.mutable_data(), dm.mutable_data());
      d["depth"] = dm;
    } else {
      renderer::renderSkyboxView(sky, heading, elevation, width, height, vfov, bgr.mutable_data(), nullptr);
    }
    d["bgr"] = bgr;
    return d;
  });

  m.def("colorize_labels", [](const py::array_t<int32_t, py::array::c_style | py::array::forcecast>& cat) {
    if (cat.ndim() != 2) throw InvalidArgument("categories must be (H, W)");
    renderer::LabelMap l;
    l.height = int(cat.shape(0));
    l.width = int(cat.shape(1));
    l.category.assign(cat.data(), cat.data() + cat.size());
    l.instance.assign(size_t(cat.size()), -1);
    return rgbArray(renderer::colorizeLabels(l));
  });
  m.def("read_image", [](const std::string& path) { return rgbArray(renderer::readImage(path)); });
  m.def("read_depth", [](const std::string& path) {
    const renderer::DepthMap d = renderer::readDepthPng(path);
    py::array_t<float> a({d.height, d.width});
    std::memcpy(a.mutable_data(), d.data.data(), d.data.size() * sizeof(float));
    return a;
  });
  m.def("write_image", [](const std::string& path, const py::array_t<uint8_t, py::array::c_style | py::array::forcecast>& a,
                          int quality) { renderer::writeImage(path, imageFromArray(a), quality); },
        py::arg("path"), py::arg("image"), py::arg("jpeg_quality") = 95);

  // ---- features ----
  m.def("read_features", [](const std::string& path) {
    const features::FeatureStore store = features::loadFeatureStore(path);
    py::dict out;
    for (const auto& [key, e] : store.entries()) {
      const int d = store.dim();
      py::array_t<float> a({features::kViewsPerViewpoint, d});
      std::memcpy(a.mutable_data(), e.values(), e.size() * sizeof(float));
      out[py::str(key)] = a;
    }
    return out;
  });
  m.def("write_features", [](const std::string& path, const py::dict& items, int imageW, int imageH, double vfov,
                             const std::string& precision) {
    features::FeatureStore store;
    for (auto kv : items) {
      // Keys are (scan, viewpoint) tuples or "<scan>_<viewpoint>" strings.
      features::ViewpointFeatures f;
      if (py::isinstance<py::tuple>(kv.first)) {
        auto t = kv.first.cast<py::tuple>();
        f.scan = t[0].cast<std::string>();
        f.viewpoint = t[1].cast<std::string>();
      } else {
        const std::string key = kv.first.cast<std::string>();
        const size_t u = key.find('_');
        if (u == std::string::npos) throw InvalidArgument("feature key '" + key + "' is not <scan>_<viewpoint>");
        f.scan = key.substr(0, u);
        f.viewpoint = key.substr(u + 1);
      }
      auto a = kv.second.cast<py::array_t<float, py::array::c_style | py::array::forcecast>>();
      f.data.assign(a.data(), a.data() + a.size());
      f.imageW = imageW;
      f.imageH = imageH;
      f.vfov = vfov;
      store.put(std::move(f));
    }
    if (precision != "float32" && precision != "float16") {
      throw InvalidArgument("precision must be float32 or float16, got '" + precision + "'");
    }
    features::saveFeatureStore(store, path,
                               precision == "float16" ? features::Precision::Float16 : features::Precision::Float32);
  });

  py::class_<features::FeatureExtractor>(m, "FeatureExtractor")
      .def(py::init([](const std::string& model, int batch, int threads) {
             features::ExtractorOptions o = features::modelExtractorOptions(model.empty() ? features::defaultCnnPath() : model);
             o.batch = batch;
             o.threads = threads;
             return std::make_unique<features::FeatureExtractor>(o);
           }),
           py::arg("model") = "", py::arg("batch") = 36, py::arg("threads") = 0)
      .def_property_readonly("dim", &features::FeatureExtractor::dim)
      .def("extract", [](features::FeatureExtractor& x, const py::array_t<uint8_t, py::array::c_style | py::array::forcecast>& a) {
        if (a.ndim() != 4 || a.shape(3) != 3) throw InvalidArgument("images must be (N, H, W, 3) uint8 RGB");
        std::vector<renderer::ImageRGB> ims(size_t(a.shape(0)));
        const size_t each = size_t(a.shape(1) * a.shape(2) * 3);
        for (size_t i = 0; i < ims.size(); ++i) {
          ims[i].height = int(a.shape(1));
          ims[i].width = int(a.shape(2));
          ims[i].data.assign(a.data() + i * each, a.data() + (i + 1) * each);
        }
        const std::vector<float> f = x.extract(ims);
        py::array_t<float> out({py::ssize_t(ims.size()), py::ssize_t(x.dim())});
        std::memcpy(out.mutable_data(), f.data(), f.size() * sizeof(float));
        return out;
      });

  // ---- procedural houses and datasets ----
  m.def("generate_house", [](uint64_t seed, const std::string& out, bool furnish) {
    scene::HouseOptions o;
    o.seed = seed;
    o.furnish = furnish;
    const auto s = scene::generateHouse(o);
    if (!out.empty()) scene::writeGlb(*s, out);
    return sceneDict(*s);
  }, py::arg("seed") = 1, py::arg("out") = "", py::arg("furnish") = true);

  m.def("load_scene", [](const std::string& path, bool yUp) {
    scene::LoadOptions lo;
    lo.yUp = yUp;
    return sceneDict(*scene::loadScene(path, lo));
  }, py::arg("path"), py::arg("y_up") = false);

  m.def("generate_dataset", [](const std::string& out, int houses, int unseen, int paths, uint64_t seed, int threads,
                               bool progress) {
    tasks::DatasetOptions o;
    o.out = out;
    o.unseenHouses = unseen;
    o.trainHouses = houses - unseen;
    o.pathsPerHouse = paths;
    o.seed = seed;
    o.threads = threads;
    o.progress = progress;
    tasks::DatasetSummary s;
    {
      py::gil_scoped_release nogil;
      s = tasks::generateDataset(o);
    }
    py::dict d;
    d["houses"] = s.houses;
    d["viewpoints"] = s.viewpoints;
    d["edges"] = s.edges;
    d["rooms"] = s.rooms;
    d["objects"] = s.objects;
    d["triangles"] = s.triangles;
    d["paths"] = std::vector<int>(s.paths, s.paths + 4);
    d["instructions"] = std::vector<int>(s.instructions, s.instructions + 4);
    d["seconds"] = s.seconds;
    d["summary"] = tasks::formatDatasetSummary(s);
    return d;
  }, py::arg("out"), py::arg("houses") = 30, py::arg("unseen") = 6, py::arg("paths") = 60, py::arg("seed") = 1,
     py::arg("threads") = 0, py::arg("progress") = false);

  // ---- evaluation ----
  m.def("evaluate", [](const std::string& graphs, const std::string& tasksPath, const std::string& trajectoriesJson,
                       double threshold, bool requireAll) {
    const navgraph::NavGraphSet set = navgraph::NavGraphSet::load(graphs);
    const tasks::TaskSet ts = tasks::TaskSet::load(tasksPath, &set);
    const auto trajs = tasks::parseTrajectories(trajectoriesJson, "<trajectories>");
    const tasks::Evaluator ev(set, ts, threshold);
    const auto scores = ev.scoreAll(trajs, requireAll);
    py::list eps;
    for (const auto& s : scores) eps.append(toPython(tasks::scoreJson(s)));
    return py::make_tuple(toPython(tasks::summaryJson(tasks::Evaluator::summarize(scores))), eps);
  });
}
