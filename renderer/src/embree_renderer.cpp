// placeholder: renderer issue
#include "backends.h"
#include "justask/core/error.h"
namespace justask::renderer::detail {
std::unique_ptr<Renderer> makeEmbreeRenderer(const BackendRequest&) { throw Error("Embree backend not built yet"); }
}  // namespace justask::renderer::detail
