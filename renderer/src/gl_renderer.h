#pragma once
// Private: the OpenGL 3.3 core renderer shared by the OSMesa and EGL backends. It owns one
// context (through GlContext), loads every GL function it uses into its own function table
// through the context's getProcAddress (no libGL / libOpenGL is linked: libOSMesa exports gl*
// symbols of its own), and makes its context current in every call, so that several renderers
// can live in one thread. Rendering follows the shading contract of renderer.h: one draw call
// per material into an FBO with three colour targets (RGBA8 colour, R32F depth in metres,
// RG32I category / instance); semantic ids come from a texture buffer indexed by
// gl_PrimitiveID.

#include <memory>
#include <string>

#include "justask/renderer/renderer.h"

namespace justask::renderer::detail {

/// A GL function pointer as returned by OSMesaGetProcAddress / eglGetProcAddress.
using GlProc = void (*)();

/// One OpenGL 3.3 core context with a way to make it current and to look up functions.
class GlContext {
 public:
  virtual ~GlContext() = default;
  /// Makes the context current in this thread (cheap when it already is). Throws Error.
  virtual void makeCurrent() = 0;
  /// The function `name` (e.g. "glDrawElements"), or nullptr.
  virtual GlProc getProcAddress(const char* name) = 0;
};

/// The GlContext last made current in this thread by any backend (nullptr: none). OSMesa and
/// EGL share Mesa's dispatch, so each backend's own "is current" query can be stale once the
/// other made a context current; makeCurrent() compares with this token instead.
GlContext*& currentGlContext();

class GlRenderer : public Renderer {
 public:
  /// Loads the functions, checks the GL version (3.3 or more) and compiles the shaders.
  /// `prefix` and `suffix` frame GL_RENDERER in description(), e.g. "osmesa (" and ")".
  /// Throws Error naming what is missing.
  GlRenderer(std::unique_ptr<GlContext> context, Backend backend, const std::string& prefix,
             const std::string& suffix);
  ~GlRenderer() override;
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  std::string description() const override { return description_; }
  Backend backend() const override { return backend_; }
  void setScene(std::shared_ptr<const scene::Scene> scene) override;
  Frame render(const CameraPose& pose, const RenderSettings& settings) override;

  /// GL_RENDERER of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  const std::string& glRendererName() const { return glRenderer_; }

 private:
  struct Impl;
  std::unique_ptr<GlContext> context_;
  std::unique_ptr<Impl> impl_;
  Backend backend_;
  std::string glRenderer_;
  std::string description_;
};

}  // namespace justask::renderer::detail
