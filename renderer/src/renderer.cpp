#include "justask/renderer/renderer.h"

#include <cstdio>

#include "backends.h"
#include "justask/core/error.h"

namespace justask::renderer {

Backend parseBackend(const std::string& name) {
  if (name == "auto") return Backend::Auto;
  if (name == "osmesa") return Backend::OSMesa;
  if (name == "egl") return Backend::EGL;
  if (name == "embree") return Backend::Embree;
  throw InvalidArgument("unknown backend '" + name + "' (expected auto, osmesa, egl or embree)");
}

std::string backendName(Backend b) {
  switch (b) {
    case Backend::Auto: return "auto";
    case Backend::OSMesa: return "osmesa";
    case Backend::EGL: return "egl";
    case Backend::Embree: return "embree";
  }
  return "?";
}

std::vector<Frame> Renderer::renderMany(const std::vector<CameraPose>& poses, const RenderSettings& settings) {
  std::vector<Frame> out;
  out.reserve(poses.size());
  for (const auto& p : poses) out.push_back(render(p, settings));
  return out;
}

std::unique_ptr<Renderer> createRenderer(const BackendRequest& request) {
  switch (request.backend) {
    case Backend::OSMesa: return detail::makeOsmesaRenderer(request);
    case Backend::EGL: {
      try {
        return detail::makeEglRenderer(request);
      } catch (const InvalidArgument&) {
        throw;  // a device that does not exist is the caller's mistake, not a reason to fall back
      } catch (const Error& e) {
        std::fprintf(stderr, "justask: EGL unavailable (%s); falling back to OSMesa\n", e.what());
        return detail::makeOsmesaRenderer(request);
      }
    }
    case Backend::Embree: return detail::makeEmbreeRenderer(request);
    case Backend::Auto: {
      // A GPU through EGL when there is one; else the CPU ray caster, which is faster than
      // software rasterisation on these scenes (see `justask bench render`).
      if (request.eglDevice >= 0 || request.cudaDevice >= 0 || detail::eglHasGpuDevice()) {
        try {
          return detail::makeEglRenderer(request);
        } catch (const Error& e) {
          std::fprintf(stderr, "justask: EGL GPU device unavailable (%s); using Embree\n", e.what());
        }
      }
      return detail::makeEmbreeRenderer(request);
    }
  }
  throw InvalidArgument("unknown backend");
}

std::vector<BackendReport> probeBackends() {
  std::vector<BackendReport> out;
  for (Backend b : {Backend::EGL, Backend::OSMesa, Backend::Embree}) {
    BackendReport r;
    r.backend = b;
    try {
      std::unique_ptr<Renderer> x;
      BackendRequest req;
      req.backend = b;
      if (b == Backend::EGL) x = detail::makeEglRenderer(req);
      if (b == Backend::OSMesa) x = detail::makeOsmesaRenderer(req);
      if (b == Backend::Embree) x = detail::makeEmbreeRenderer(req);
      r.works = true;
      r.detail = x->description();
    } catch (const std::exception& e) {
      r.detail = e.what();
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace justask::renderer
