#pragma once
// One renderer interface, three backends: OpenGL 3.3 core through OSMesa (CPU) and through
// EGL (GPU or Mesa's software device), and Embree ray casting on the CPU.

#include <memory>
#include <string>
#include <vector>

#include "justask/renderer/camera.h"
#include "justask/renderer/image.h"
#include "justask/scene/scene.h"

namespace justask::renderer {

enum class Backend { Auto, OSMesa, EGL, Embree };

/// "auto", "osmesa", "egl", "embree"; throws InvalidArgument listing the names.
Backend parseBackend(const std::string& name);
std::string backendName(Backend b);

/// Which backend to create and on which device.
struct BackendRequest {
  Backend backend = Backend::Auto;
  int eglDevice = -1;   ///< EGL device index (EGL_EXT_device_enumeration order), -1 = first usable
  int cudaDevice = -1;  ///< choose the EGL device with this CUDA id (EGL_NV_device_cuda), -1 = any
  int threads = 0;      ///< Embree: worker threads, 0 = all cores
};

/// Renders views of one scene. Not thread-safe: one renderer per thread.
class Renderer {
 public:
  virtual ~Renderer() = default;
  /// The backend actually in use, e.g. "egl (device 0: NVIDIA ...)", "osmesa (llvmpipe)".
  virtual std::string description() const = 0;
  virtual Backend backend() const = 0;
  /// Uploads / indexes a scene; later renders show it.
  virtual void setScene(std::shared_ptr<const scene::Scene> scene) = 0;
  /// Renders one view. Throws InvalidArgument on bad settings, Error without a scene.
  virtual Frame render(const CameraPose& pose, const RenderSettings& settings) = 0;
  /// Renders several views of the same settings (backends may batch them).
  virtual std::vector<Frame> renderMany(const std::vector<CameraPose>& poses, const RenderSettings& settings);
};

/// Creates a renderer. Auto: EGL on a GPU device, else the fastest CPU path (Embree).
/// An explicitly requested backend that cannot start throws Error with the reason; EGL falls
/// back from a device to Mesa's surfaceless platform and then to OSMesa, logging the reason
/// on stderr.
std::unique_ptr<Renderer> createRenderer(const BackendRequest& request = {});

/// One line per backend: whether it works here and why not (`justask doctor`).
struct BackendReport {
  Backend backend;
  bool works = false;
  std::string detail;  ///< device / renderer string, or the reason it does not work
};
std::vector<BackendReport> probeBackends();

/// One EGL device in EGL_EXT_device_enumeration order (`justask doctor`).
struct EglDeviceInfo {
  int index = 0;
  bool software = false;   ///< Mesa's software device (EGL_MESA_device_software)
  int cudaDevice = -1;     ///< EGL_CUDA_DEVICE_NV (EGL_NV_device_cuda), -1 = not a CUDA device
  std::string drmFile;     ///< EGL_DRM_DEVICE_FILE_EXT, "" when not reported
  std::string extensions;  ///< the device's extension string
  bool works = false;      ///< an OpenGL 3.3 core context could be made on it
  std::string detail;      ///< GL_RENDERER when it works, else the reason
};
/// Enumerates the EGL devices and tries a context on each. Throws Error when libEGL lacks
/// EGL_EXT_device_enumeration / EGL_EXT_platform_device.
std::vector<EglDeviceInfo> listEglDevices();

}  // namespace justask::renderer
