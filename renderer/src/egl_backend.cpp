// The EGL backend: an OpenGL 3.3 core context on an EGL device (EGL_EXT_device_enumeration +
// EGL_EXT_platform_device), chosen by index or by CUDA id (EGL_NV_device_cuda), else the first
// device that gives a context (hardware devices before Mesa's software device); Mesa's
// surfaceless platform as the last resort. No window system: surfaceless contexts
// (EGL_KHR_surfaceless_context) or a tiny pbuffer, and the GlRenderer's framebuffer objects.

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <vector>

#include "backends.h"
#include "gl_renderer.h"
#include "justask/core/error.h"

namespace justask::renderer {

namespace detail {

namespace {

std::string eglErrorName(EGLint e) {
  switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE: return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP: return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW: return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE: return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST: return "EGL_CONTEXT_LOST";
    default: {
      char b[16];
      std::snprintf(b, sizeof b, "0x%04x", unsigned(e));
      return b;
    }
  }
}

std::string lastEglError() { return eglErrorName(eglGetError()); }

bool hasExtension(const char* list, const char* name) {
  if (!list) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

/// The EGL extension entry points of the device and platform extensions.
struct EglApi {
  PFNEGLQUERYDEVICESEXTPROC queryDevices = nullptr;
  PFNEGLQUERYDEVICESTRINGEXTPROC queryDeviceString = nullptr;
  PFNEGLQUERYDEVICEATTRIBEXTPROC queryDeviceAttrib = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC getPlatformDisplay = nullptr;
  bool deviceEnumeration = false;  ///< devices can be listed and opened
  bool surfaceless = false;        ///< EGL_MESA_platform_surfaceless
  std::string why;                 ///< why deviceEnumeration is false
};

const EglApi& eglApi() {
  static const EglApi api = [] {
    EglApi a;
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!client) {
      a.why = "libEGL gives no client extensions (" + lastEglError() + ")";
      return a;
    }
    a.queryDevices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    a.queryDeviceString =
        reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
    a.queryDeviceAttrib =
        reinterpret_cast<PFNEGLQUERYDEVICEATTRIBEXTPROC>(eglGetProcAddress("eglQueryDeviceAttribEXT"));
    a.getPlatformDisplay =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    const bool enumeration = hasExtension(client, "EGL_EXT_device_enumeration") || hasExtension(client, "EGL_EXT_device_base");
    const bool platform = hasExtension(client, "EGL_EXT_platform_device");
    a.surfaceless = hasExtension(client, "EGL_MESA_platform_surfaceless") && a.getPlatformDisplay;
    if (!enumeration) a.why = "libEGL lacks EGL_EXT_device_enumeration";
    else if (!platform) a.why = "libEGL lacks EGL_EXT_platform_device";
    else if (!a.queryDevices || !a.queryDeviceString || !a.getPlatformDisplay) a.why = "EGL device functions not found";
    else a.deviceEnumeration = true;
    return a;
  }();
  return api;
}

std::vector<EGLDeviceEXT> eglDevices() {
  const EglApi& api = eglApi();
  if (!api.deviceEnumeration) return {};
  EGLint n = 0;
  if (!api.queryDevices(0, nullptr, &n) || n <= 0) return {};
  std::vector<EGLDeviceEXT> devices(static_cast<size_t>(n));
  if (!api.queryDevices(n, devices.data(), &n)) return {};
  devices.resize(size_t(n));
  return devices;
}

std::string deviceExtensions(EGLDeviceEXT d) {
  const char* s = eglApi().queryDeviceString(d, EGL_EXTENSIONS);
  return s ? s : "";
}

bool isSoftwareDevice(EGLDeviceEXT d) { return hasExtension(deviceExtensions(d).c_str(), "EGL_MESA_device_software"); }

int cudaDeviceOf(EGLDeviceEXT d) {
  if (!hasExtension(deviceExtensions(d).c_str(), "EGL_NV_device_cuda") || !eglApi().queryDeviceAttrib) return -1;
  EGLAttrib v = -1;
  if (!eglApi().queryDeviceAttrib(d, EGL_CUDA_DEVICE_NV, &v)) return -1;
  return int(v);
}

/// eglInitialize / eglTerminate counted per display: displays of one device are shared, so
/// one renderer's end must not terminate another's.
class DisplayRefs {
 public:
  static void acquire(EGLDisplay d) {
    std::lock_guard<std::mutex> lock(mutex());
    ++counts()[d];
  }
  static void release(EGLDisplay d) {
    std::lock_guard<std::mutex> lock(mutex());
    auto it = counts().find(d);
    if (it == counts().end()) return;
    if (--it->second == 0) {
      counts().erase(it);
      eglTerminate(d);
    }
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static std::map<EGLDisplay, int>& counts() {
    static std::map<EGLDisplay, int> c;
    return c;
  }
};

class EglContext : public GlContext {
 public:
  /// Initialises `display` and makes an OpenGL 3.3 core context on it. Throws Error.
  explicit EglContext(EGLDisplay display) : display_(display) {
    if (display_ == EGL_NO_DISPLAY) throw Error("no display (" + lastEglError() + ")");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display_, &major, &minor)) throw Error("eglInitialize failed (" + lastEglError() + ")");
    DisplayRefs::acquire(display_);
    try {
      create();
    } catch (...) {
      destroy();
      throw;
    }
  }
  ~EglContext() override { destroy(); }
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void makeCurrent() override {
    if (currentGlContext() == this) return;
    eglBindAPI(EGL_OPENGL_API);
    // Another backend (OSMesa) may have switched Mesa's dispatch while EGL still reports this
    // context as current; release first so that EGL really binds it again.
    if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (!eglMakeCurrent(display_, surface_, surface_, context_)) {
      throw Error("eglMakeCurrent failed (" + lastEglError() + ")");
    }
    currentGlContext() = this;
  }
  GlProc getProcAddress(const char* name) override { return reinterpret_cast<GlProc>(eglGetProcAddress(name)); }

 private:
  void create() {
    if (!eglBindAPI(EGL_OPENGL_API)) throw Error("no desktop OpenGL on this display (eglBindAPI: " + lastEglError() + ")");
    const char* ext = eglQueryString(display_, EGL_EXTENSIONS);
    const bool surfaceless = hasExtension(ext, "EGL_KHR_surfaceless_context");
    EGLConfig config = nullptr;
    EGLint count = 0;
    for (EGLint surfaceType : {EGLint(EGL_PBUFFER_BIT), EGLint(0)}) {
      const EGLint attribs[] = {EGL_SURFACE_TYPE, surfaceType, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
      if (eglChooseConfig(display_, attribs, &config, 1, &count) && count > 0) break;
      count = 0;
      if (!surfaceless) break;  // a pbuffer is needed
    }
    if (count <= 0) throw Error("no EGL config with desktop OpenGL (" + lastEglError() + ")");
    const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                     EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, contextAttribs);
    if (context_ == EGL_NO_CONTEXT) {
      throw Error("eglCreateContext gives no OpenGL 3.3 core context (" + lastEglError() + ")");
    }
    if (!surfaceless) {
      const EGLint pbuffer[] = {EGL_WIDTH, 4, EGL_HEIGHT, 4, EGL_NONE};
      surface_ = eglCreatePbufferSurface(display_, config, pbuffer);
      if (surface_ == EGL_NO_SURFACE) {
        throw Error("no EGL_KHR_surfaceless_context and eglCreatePbufferSurface failed (" + lastEglError() + ")");
      }
    }
    makeCurrent();
  }

  void destroy() {
    if (context_ != EGL_NO_CONTEXT) {
      if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display_, context_);
      context_ = EGL_NO_CONTEXT;
    }
    if (currentGlContext() == this) currentGlContext() = nullptr;
    if (surface_ != EGL_NO_SURFACE) {
      eglDestroySurface(display_, surface_);
      surface_ = EGL_NO_SURFACE;
    }
    if (display_ != EGL_NO_DISPLAY) {
      DisplayRefs::release(display_);
      display_ = EGL_NO_DISPLAY;
    }
  }

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  EGLSurface surface_ = EGL_NO_SURFACE;
};

std::unique_ptr<GlRenderer> rendererOnDevice(const std::vector<EGLDeviceEXT>& devices, int index) {
  EGLDisplay d = eglApi().getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[size_t(index)], nullptr);
  return std::make_unique<GlRenderer>(std::make_unique<EglContext>(d), Backend::EGL,
                                      "egl (device " + std::to_string(index) + ": ", ")");
}

std::unique_ptr<GlRenderer> rendererSurfaceless() {
  EGLDisplay d = eglApi().getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, nullptr, nullptr);
  return std::make_unique<GlRenderer>(std::make_unique<EglContext>(d), Backend::EGL, "egl (surfaceless: ", ")");
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : "; ") + x;
  return s;
}

}  // namespace

std::unique_ptr<Renderer> makeEglRenderer(const BackendRequest& request) {
  const EglApi& api = eglApi();
  const std::vector<EGLDeviceEXT> devices = eglDevices();
  const int n = int(devices.size());
  std::vector<std::string> reasons;

  if (request.eglDevice >= 0) {
    if (!api.deviceEnumeration) throw Error("EGL device " + std::to_string(request.eglDevice) + " requested, but " + api.why);
    if (request.eglDevice >= n) {
      throw InvalidArgument("EGL device " + std::to_string(request.eglDevice) + " requested, but there " +
                            (n == 1 ? "is 1 EGL device" : "are " + std::to_string(n) + " EGL devices") +
                            (n > 0 ? " (0.." + std::to_string(n - 1) + ")" : ""));
    }
    try {
      return rendererOnDevice(devices, request.eglDevice);
    } catch (const Error& e) {
      throw Error("EGL device " + std::to_string(request.eglDevice) + ": " + e.what());
    }
  }

  if (request.cudaDevice >= 0) {
    if (!api.deviceEnumeration) throw Error("CUDA device " + std::to_string(request.cudaDevice) + " requested, but " + api.why);
    std::string ids;
    for (int i = 0; i < n; ++i) {
      const int cuda = cudaDeviceOf(devices[size_t(i)]);
      if (cuda < 0) continue;
      ids += (ids.empty() ? "" : ", ") + std::to_string(cuda);
      if (cuda != request.cudaDevice) continue;
      try {
        return rendererOnDevice(devices, i);
      } catch (const Error& e) {
        throw Error("EGL device " + std::to_string(i) + " (CUDA device " + std::to_string(cuda) + "): " + e.what());
      }
    }
    throw InvalidArgument("no EGL device has CUDA id " + std::to_string(request.cudaDevice) +
                          (ids.empty() ? " (no EGL device reports EGL_NV_device_cuda)" : " (CUDA ids: " + ids + ")"));
  }

  // The first device that gives a context, hardware devices first. `--backend auto` wants a
  // GPU only: the CPU paths are better served by Embree.
  const bool gpuOnly = request.backend == Backend::Auto;
  if (!api.deviceEnumeration) reasons.push_back(api.why);
  else if (n == 0) reasons.push_back("no EGL devices");
  for (bool software : {false, true}) {
    for (int i = 0; i < n; ++i) {
      if (isSoftwareDevice(devices[size_t(i)]) != software) continue;
      if (software && gpuOnly) {
        reasons.push_back("device " + std::to_string(i) + ": Mesa's software device (no GPU)");
        continue;
      }
      try {
        return rendererOnDevice(devices, i);
      } catch (const Error& e) {
        reasons.push_back("device " + std::to_string(i) + ": " + e.what());
      }
    }
  }
  if (!gpuOnly) {
    if (api.surfaceless) {
      try {
        return rendererSurfaceless();
      } catch (const Error& e) {
        reasons.push_back(std::string("surfaceless platform: ") + e.what());
      }
    } else {
      reasons.push_back("libEGL lacks EGL_MESA_platform_surfaceless");
    }
  }
  throw Error("no EGL context with OpenGL 3.3 core: " + joined(reasons));
}

bool eglHasGpuDevice() {
  for (EGLDeviceEXT d : eglDevices()) {
    if (!isSoftwareDevice(d)) return true;
  }
  return false;
}

}  // namespace detail

std::vector<EglDeviceInfo> listEglDevices() {
  const detail::EglApi& api = detail::eglApi();
  if (!api.deviceEnumeration) throw Error(api.why);
  const std::vector<EGLDeviceEXT> devices = detail::eglDevices();
  std::vector<EglDeviceInfo> out;
  for (size_t i = 0; i < devices.size(); ++i) {
    EglDeviceInfo info;
    info.index = int(i);
    info.extensions = detail::deviceExtensions(devices[i]);
    info.software = detail::hasExtension(info.extensions.c_str(), "EGL_MESA_device_software");
    info.cudaDevice = detail::cudaDeviceOf(devices[i]);
    if (detail::hasExtension(info.extensions.c_str(), "EGL_EXT_device_drm")) {
      const char* f = api.queryDeviceString(devices[i], EGL_DRM_DEVICE_FILE_EXT);
      if (f) info.drmFile = f;
    }
    try {
      info.detail = detail::rendererOnDevice(devices, int(i))->glRendererName();
      info.works = true;
    } catch (const Error& e) {
      info.detail = e.what();
    }
    out.push_back(info);
  }
  return out;
}

}  // namespace justask::renderer
