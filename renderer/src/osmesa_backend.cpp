// The OSMesa backend: an OpenGL 3.3 core context on Mesa's CPU rasteriser (llvmpipe) with a
// tiny pbuffer; all rendering goes to the GlRenderer's framebuffer objects.

#include <GL/osmesa.h>

#include <vector>

#include "backends.h"
#include "gl_renderer.h"
#include "justask/core/error.h"

namespace justask::renderer::detail {

namespace {

class OsmesaContext : public GlContext {
 public:
  OsmesaContext() {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    context_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!context_) {
      throw Error("OSMesaCreateContextAttribs gives no OpenGL 3.3 core context (libOSMesa too old, or built "
                  "without llvmpipe?)");
    }
    buffer_.assign(size_t(kSize) * kSize * 4, 0);
    makeCurrent();
  }
  ~OsmesaContext() override {
    if (currentGlContext() == this) {
      OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
      currentGlContext() = nullptr;
    }
    OSMesaDestroyContext(context_);
  }
  OsmesaContext(const OsmesaContext&) = delete;
  OsmesaContext& operator=(const OsmesaContext&) = delete;

  void makeCurrent() override {
    if (currentGlContext() == this) return;
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, kSize, kSize)) {
      throw Error("OSMesaMakeCurrent failed");
    }
    currentGlContext() = this;
  }
  GlProc getProcAddress(const char* name) override { return reinterpret_cast<GlProc>(OSMesaGetProcAddress(name)); }

 private:
  static constexpr int kSize = 4;  ///< pbuffer side, pixels (never drawn to)
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<Renderer> makeOsmesaRenderer(const BackendRequest&) {
  return std::make_unique<GlRenderer>(std::make_unique<OsmesaContext>(), Backend::OSMesa, "osmesa (", ")");
}

}  // namespace justask::renderer::detail
