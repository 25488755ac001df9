#pragma once
// Private: the backend factories and probes behind createRenderer() / probeBackends().

#include <memory>
#include <string>

#include "justask/renderer/renderer.h"

namespace justask::renderer::detail {

/// Each factory throws justask::Error with the reason when the backend cannot start here.
std::unique_ptr<Renderer> makeOsmesaRenderer(const BackendRequest& request);
/// EGL on a device (request.eglDevice / cudaDevice), falling back to Mesa's surfaceless
/// platform; throws when neither gives a context.
std::unique_ptr<Renderer> makeEglRenderer(const BackendRequest& request);
std::unique_ptr<Renderer> makeEmbreeRenderer(const BackendRequest& request);

/// Whether an EGL device backed by a real GPU (not Mesa's software device) is present.
bool eglHasGpuDevice();

}  // namespace justask::renderer::detail
