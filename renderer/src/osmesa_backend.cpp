// placeholder: renderer issue
#include "backends.h"
#include "justask/core/error.h"
namespace justask::renderer::detail {
std::unique_ptr<Renderer> makeOsmesaRenderer(const BackendRequest&) { throw Error("OSMesa backend not built yet"); }
std::unique_ptr<Renderer> makeEglRenderer(const BackendRequest&) { throw Error("EGL backend not built yet"); }
bool eglHasGpuDevice() { return false; }
}  // namespace justask::renderer::detail
