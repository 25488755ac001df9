#include "gl_renderer.h"

#include <GL/glcorearb.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <vector>

#include "justask/core/error.h"

namespace justask::renderer::detail {

namespace {

// Every GL function the renderer uses: loaded per context into GlFunctions.
#define JUSTASK_GL_FUNCTIONS(X)                                        \
  X(PFNGLGETSTRINGPROC, GetString)                                     \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                 \
  X(PFNGLGETERRORPROC, GetError)                                       \
  X(PFNGLVIEWPORTPROC, Viewport)                                       \
  X(PFNGLENABLEPROC, Enable)                                           \
  X(PFNGLDISABLEPROC, Disable)                                         \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                     \
  X(PFNGLCLEARBUFFERFVPROC, ClearBufferfv)                             \
  X(PFNGLCLEARBUFFERIVPROC, ClearBufferiv)                             \
  X(PFNGLDRAWBUFFERSPROC, DrawBuffers)                                 \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                                   \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                   \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                 \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                   \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                             \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                   \
  X(PFNGLBUFFERDATAPROC, BufferData)                                   \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                         \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                   \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                         \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)         \
  X(PFNGLDISABLEVERTEXATTRIBARRAYPROC, DisableVertexAttribArray)       \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                 \
  X(PFNGLVERTEXATTRIB3FPROC, VertexAttrib3f)                           \
  X(PFNGLVERTEXATTRIB2FPROC, VertexAttrib2f)                           \
  X(PFNGLGENTEXTURESPROC, GenTextures)                                 \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                           \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                                 \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                   \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                             \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                             \
  X(PFNGLTEXBUFFERPROC, TexBuffer)                                     \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                         \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                   \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                         \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)         \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)           \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                       \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                 \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                       \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                 \
  X(PFNGLCREATESHADERPROC, CreateShader)                               \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                               \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                             \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                 \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                       \
  X(PFNGLDELETESHADERPROC, DeleteShader)                               \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                             \
  X(PFNGLATTACHSHADERPROC, AttachShader)                               \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                 \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                               \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                     \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                             \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                   \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                   \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                     \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                                     \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                       \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)

struct GlFunctions {
#define JUSTASK_GL_MEMBER(type, name) type name = nullptr;
  JUSTASK_GL_FUNCTIONS(JUSTASK_GL_MEMBER)
#undef JUSTASK_GL_MEMBER
};

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;
layout(location = 3) in vec3 aColor;
uniform mat4 uViewProj;   // projection * rotation-only view: takes camera-relative points
uniform vec3 uCamera;     // world, metres
out vec3 vRel;
out vec3 vNormal;
out vec2 vUv;
out vec3 vColor;
void main() {
  vRel = aPosition - uCamera;
  vNormal = aNormal;
  vUv = aUv;
  vColor = aColor;
  gl_Position = uViewProj * vec4(vRel, 1.0);
}
)";

// The shading contract (renderer.h / camera.h): albedo = diffuse or the bilinear, repeating
// texture at (u, 1 - v) with rows uploaded top to bottom, times the vertex colour; Lit adds
// the headlight term.
const char* kFragmentShader = R"(#version 330 core
in vec3 vRel;
in vec3 vNormal;
in vec2 vUv;
in vec3 vColor;
uniform vec3 uForward;
uniform vec3 uDiffuse;
uniform int uUseTexture;
uniform int uLit;
uniform int uEuclidean;
uniform int uPrimBase;
uniform sampler2D uTexture;
uniform isamplerBuffer uSemantics;
layout(location = 0) out vec4 oColor;
layout(location = 1) out float oDepth;
layout(location = 2) out ivec2 oLabel;
const float kAmbient = AMBIENT;
void main() {
  vec3 albedo = uUseTexture != 0 ? texture(uTexture, vec2(vUv.x, 1.0 - vUv.y)).rgb : uDiffuse;
  albedo *= vColor;
  vec3 rgb = albedo;
  if (uLit != 0) {
    vec3 n = normalize(vNormal);
    vec3 v = normalize(-vRel);
    rgb = albedo * (kAmbient + (1.0 - kAmbient) * abs(dot(n, v)));
  }
  oColor = vec4(clamp(rgb, 0.0, 1.0), 1.0);
  oDepth = uEuclidean != 0 ? length(vRel) : dot(vRel, uForward);
  oLabel = texelFetch(uSemantics, uPrimBase + gl_PrimitiveID).rg;
}
)";

/// A framebuffer with colour, depth (metres), label and z-buffer renderbuffers.
struct Target {
  int width = 0, height = 0;
  GLuint fbo = 0;
  GLuint rb[4] = {0, 0, 0, 0};  ///< RGBA8, R32F, RG32I, DEPTH_COMPONENT32F
};

/// One draw call: the triangles [first, first + count) of the sorted index buffer.
struct DrawRange {
  int material = 0;
  size_t first = 0, count = 0;
  GLuint texture = 0;  ///< 0 = flat diffuse
  float diffuse[3] = {0.8f, 0.8f, 0.8f};
};

}  // namespace

GlContext*& currentGlContext() {
  thread_local GlContext* current = nullptr;
  return current;
}

struct GlRenderer::Impl {
  GlFunctions gl;
  GLuint program = 0;
  GLint uViewProj = -1, uCamera = -1, uForward = -1, uDiffuse = -1, uUseTexture = -1, uLit = -1, uEuclidean = -1,
        uPrimBase = -1, uTexture = -1, uSemantics = -1;
  GLint maxRenderbuffer = 0, maxTextureBuffer = 0, maxTexture = 0;

  // Scene state.
  std::shared_ptr<const scene::Scene> scene;
  GLuint vao = 0;
  GLuint buffers[5] = {0, 0, 0, 0, 0};  ///< positions, normals, uvs, colours, indices
  GLuint semanticBuffer = 0, semanticTexture = 0;
  std::vector<GLuint> textures;
  std::vector<DrawRange> draws;
  bool hasUvs = false, hasColors = false;

  Target single, super;  ///< 1x and n x n super-sampled targets

  void check(const char* what) {
    const GLenum e = gl.GetError();
    if (e != GL_NO_ERROR) {
      char code[16];
      std::snprintf(code, sizeof code, "0x%04x", unsigned(e));
      throw Error(std::string("OpenGL error ") + code + " in " + what);
    }
  }

  GLuint compile(GLenum type, const std::string& source) {
    const GLuint s = gl.CreateShader(type);
    const char* src = source.c_str();
    gl.ShaderSource(s, 1, &src, nullptr);
    gl.CompileShader(s);
    GLint ok = 0;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048] = {0};
      gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
      gl.DeleteShader(s);
      throw Error(std::string("GL shader does not compile: ") + log);
    }
    return s;
  }

  void buildProgram() {
    std::string fragment = kFragmentShader;
    char ambient[32];
    std::snprintf(ambient, sizeof ambient, "%.9g", double(kAmbient));
    fragment.replace(fragment.find("AMBIENT"), 7, ambient);
    const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, fragment);
    program = gl.CreateProgram();
    gl.AttachShader(program, vs);
    gl.AttachShader(program, fs);
    gl.LinkProgram(program);
    gl.DeleteShader(vs);
    gl.DeleteShader(fs);
    GLint ok = 0;
    gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048] = {0};
      gl.GetProgramInfoLog(program, sizeof log, nullptr, log);
      throw Error(std::string("GL program does not link: ") + log);
    }
    uViewProj = gl.GetUniformLocation(program, "uViewProj");
    uCamera = gl.GetUniformLocation(program, "uCamera");
    uForward = gl.GetUniformLocation(program, "uForward");
    uDiffuse = gl.GetUniformLocation(program, "uDiffuse");
    uUseTexture = gl.GetUniformLocation(program, "uUseTexture");
    uLit = gl.GetUniformLocation(program, "uLit");
    uEuclidean = gl.GetUniformLocation(program, "uEuclidean");
    uPrimBase = gl.GetUniformLocation(program, "uPrimBase");
    uTexture = gl.GetUniformLocation(program, "uTexture");
    uSemantics = gl.GetUniformLocation(program, "uSemantics");
    gl.UseProgram(program);
    gl.Uniform1i(uTexture, 0);
    gl.Uniform1i(uSemantics, 1);
    check("building the shader program");
  }

  void releaseTarget(Target& t) {
    if (t.fbo) gl.DeleteFramebuffers(1, &t.fbo);
    gl.DeleteRenderbuffers(4, t.rb);
    t = Target{};
  }

  /// Binds a target of at least... exactly width x height, (re)allocating it when the size changed.
  void bindTarget(Target& t, int width, int height) {
    if (t.fbo && (t.width != width || t.height != height)) releaseTarget(t);
    if (!t.fbo) {
      if (width > maxRenderbuffer || height > maxRenderbuffer) {
        throw InvalidArgument("render target " + std::to_string(width) + "x" + std::to_string(height) +
                              " exceeds GL_MAX_RENDERBUFFER_SIZE " + std::to_string(maxRenderbuffer) +
                              " (lower the size or the antialias factor)");
      }
      gl.GenFramebuffers(1, &t.fbo);
      gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo);
      gl.GenRenderbuffers(4, t.rb);
      const GLenum formats[4] = {GL_RGBA8, GL_R32F, GL_RG32I, GL_DEPTH_COMPONENT32F};
      const GLenum points[4] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_DEPTH_ATTACHMENT};
      for (int i = 0; i < 4; ++i) {
        gl.BindRenderbuffer(GL_RENDERBUFFER, t.rb[i]);
        gl.RenderbufferStorage(GL_RENDERBUFFER, formats[i], width, height);
        gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, points[i], GL_RENDERBUFFER, t.rb[i]);
      }
      const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
      if (status != GL_FRAMEBUFFER_COMPLETE) {
        releaseTarget(t);
        char code[16];
        std::snprintf(code, sizeof code, "0x%04x", unsigned(status));
        throw Error(std::string("GL framebuffer incomplete (status ") + code + ")");
      }
      t.width = width;
      t.height = height;
      check("allocating the framebuffer");
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo);
  }

  void releaseScene() {
    if (vao) gl.DeleteVertexArrays(1, &vao);
    vao = 0;
    gl.DeleteBuffers(5, buffers);
    std::fill(std::begin(buffers), std::end(buffers), 0u);
    if (semanticTexture) gl.DeleteTextures(1, &semanticTexture);
    if (semanticBuffer) gl.DeleteBuffers(1, &semanticBuffer);
    semanticTexture = semanticBuffer = 0;
    if (!textures.empty()) gl.DeleteTextures(GLsizei(textures.size()), textures.data());
    textures.clear();
    draws.clear();
    scene.reset();
  }

  void upload(std::shared_ptr<const scene::Scene> s) {
    releaseScene();
    if (!s) return;
    const size_t nt = s->triangleCount();
    const size_t nv = s->positions.size();
    if (s->normals.size() != nv || s->triangleMaterial.size() != nt || s->triangleSemantics.size() != nt) {
      throw InvalidArgument("scene '" + s->name + "' is not finalized (normals / per-triangle arrays missing)");
    }
    if (nt > size_t(maxTextureBuffer)) {
      throw Error("scene '" + s->name + "' has " + std::to_string(nt) + " triangles, more than this GL's " +
                  "GL_MAX_TEXTURE_BUFFER_SIZE " + std::to_string(maxTextureBuffer));
    }
    hasUvs = !s->uvs.empty() && s->uvs.size() == nv;
    hasColors = !s->colors.empty() && s->colors.size() == nv;

    // Triangles sorted by material: one draw call per material.
    std::vector<uint32_t> order(nt);
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(),
                     [&](uint32_t a, uint32_t b) { return s->triangleMaterial[a] < s->triangleMaterial[b]; });
    std::vector<uint32_t> indices(nt * 3);
    std::vector<int32_t> labels(nt * 2);
    for (size_t k = 0; k < nt; ++k) {
      const uint32_t t = order[k];
      for (int c = 0; c < 3; ++c) indices[k * 3 + size_t(c)] = s->indices[size_t(t) * 3 + size_t(c)];
      labels[k * 2] = s->triangleSemantics[t].category;
      labels[k * 2 + 1] = s->triangleSemantics[t].instance;
    }

    // Textures: GL_RGB8, rows top to bottom as stored (so t = 1 - v), bilinear, repeat, no mipmaps.
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.ActiveTexture(GL_TEXTURE0);
    std::vector<GLuint> sceneTextures(s->textures.size(), 0);
    for (size_t i = 0; i < s->textures.size(); ++i) {
      const auto& tex = s->textures[i];
      if (!tex || tex->width <= 0 || tex->height <= 0 || tex->rgb.size() < size_t(tex->width) * size_t(tex->height) * 3)
        continue;
      if (tex->width > maxTexture || tex->height > maxTexture) {
        throw Error("texture '" + tex->name + "' (" + std::to_string(tex->width) + "x" + std::to_string(tex->height) +
                    ") exceeds GL_MAX_TEXTURE_SIZE " + std::to_string(maxTexture));
      }
      GLuint id = 0;
      gl.GenTextures(1, &id);
      textures.push_back(id);
      sceneTextures[i] = id;
      gl.BindTexture(GL_TEXTURE_2D, id);
      gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, tex->width, tex->height, 0, GL_RGB, GL_UNSIGNED_BYTE, tex->rgb.data());
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
    }
    check("uploading textures");

    for (size_t k = 0; k < nt;) {
      DrawRange d;
      d.material = s->triangleMaterial[order[k]];
      d.first = k;
      while (k < nt && s->triangleMaterial[order[k]] == d.material) ++k;
      d.count = k - d.first;
      const scene::Material& m = s->materials[size_t(d.material)];
      d.diffuse[0] = m.diffuse.x();
      d.diffuse[1] = m.diffuse.y();
      d.diffuse[2] = m.diffuse.z();
      if (hasUvs && m.texture >= 0 && size_t(m.texture) < sceneTextures.size()) d.texture = sceneTextures[size_t(m.texture)];
      draws.push_back(d);
    }

    gl.GenVertexArrays(1, &vao);
    gl.BindVertexArray(vao);
    gl.GenBuffers(5, buffers);
    auto attribute = [&](int slot, const void* data, size_t bytes, int components) {
      gl.BindBuffer(GL_ARRAY_BUFFER, buffers[slot]);
      gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(bytes), data, GL_STATIC_DRAW);
      gl.VertexAttribPointer(GLuint(slot), components, GL_FLOAT, GL_FALSE, 0, nullptr);
      gl.EnableVertexAttribArray(GLuint(slot));
    };
    attribute(0, s->positions.data(), nv * sizeof(scene::Vec3f), 3);
    attribute(1, s->normals.data(), nv * sizeof(scene::Vec3f), 3);
    if (hasUvs) attribute(2, s->uvs.data(), nv * sizeof(scene::Vec2f), 2);
    if (hasColors) attribute(3, s->colors.data(), nv * sizeof(scene::Vec3f), 3);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers[4]);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(indices.size() * sizeof(uint32_t)), indices.data(),
                  GL_STATIC_DRAW);
    gl.BindVertexArray(0);

    gl.GenBuffers(1, &semanticBuffer);
    gl.BindBuffer(GL_TEXTURE_BUFFER, semanticBuffer);
    gl.BufferData(GL_TEXTURE_BUFFER, GLsizeiptr(std::max<size_t>(labels.size(), 2) * sizeof(int32_t)),
                  labels.empty() ? nullptr : labels.data(), GL_STATIC_DRAW);
    gl.GenTextures(1, &semanticTexture);
    gl.ActiveTexture(GL_TEXTURE1);
    gl.BindTexture(GL_TEXTURE_BUFFER, semanticTexture);
    gl.TexBuffer(GL_TEXTURE_BUFFER, GL_RG32I, semanticBuffer);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindBuffer(GL_TEXTURE_BUFFER, 0);
    gl.BindBuffer(GL_ARRAY_BUFFER, 0);
    check("uploading the scene");
    scene = std::move(s);
  }

  /// Draws the scene into the bound target; `buffers` selects colour / depth / label outputs.
  void draw(const CameraPose& pose, const RenderSettings& s, int width, int height, bool color, bool depth,
            bool labels) {
    gl.Viewport(0, 0, width, height);
    const GLenum drawBuffers[3] = {GLenum(color ? GL_COLOR_ATTACHMENT0 : GL_NONE),
                                   GLenum(depth ? GL_COLOR_ATTACHMENT1 : GL_NONE),
                                   GLenum(labels ? GL_COLOR_ATTACHMENT2 : GL_NONE)};
    gl.DrawBuffers(3, drawBuffers);
    const GLfloat zero[4] = {0, 0, 0, 0};
    const GLint noLabel[4] = {0, -1, 0, 0};
    const GLfloat far = 1.0f;
    if (color) gl.ClearBufferfv(GL_COLOR, 0, zero);
    if (depth) gl.ClearBufferfv(GL_COLOR, 1, zero);
    if (labels) gl.ClearBufferiv(GL_COLOR, 2, noLabel);
    gl.ClearBufferfv(GL_DEPTH, 0, &far);

    // Camera-relative coordinates: projection * rotation, the translation applied in the shader.
    CameraPose origin = pose;
    origin.position.setZero();
    const Eigen::Matrix4f view = viewMatrix(origin);
    const Eigen::Matrix4f proj = projectionMatrix(s);
    // Accumulated in double in k order (not Eigen's product, whose summation order may differ).
    Eigen::Matrix4f viewProj;
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) {
        double sum = 0;
        for (int k = 0; k < 4; ++k) sum += double(proj(r, k)) * double(view(k, c));
        viewProj(r, c) = float(sum);
      }
    }
    const CameraBasis basis = cameraBasis(pose.heading, pose.elevation);
    gl.UseProgram(program);
    gl.UniformMatrix4fv(uViewProj, 1, GL_FALSE, viewProj.data());
    gl.Uniform3f(uCamera, float(pose.position.x()), float(pose.position.y()), float(pose.position.z()));
    gl.Uniform3f(uForward, float(basis.forward.x()), float(basis.forward.y()), float(basis.forward.z()));
    gl.Uniform1i(uLit, s.shading == Shading::Lit ? 1 : 0);
    gl.Uniform1i(uEuclidean, s.euclideanDepth ? 1 : 0);
    gl.BindVertexArray(vao);
    if (!hasUvs) gl.VertexAttrib2f(2, 0.0f, 0.0f);
    if (!hasColors) gl.VertexAttrib3f(3, 1.0f, 1.0f, 1.0f);
    gl.ActiveTexture(GL_TEXTURE1);
    gl.BindTexture(GL_TEXTURE_BUFFER, semanticTexture);
    gl.ActiveTexture(GL_TEXTURE0);
    for (const DrawRange& d : draws) {
      gl.Uniform3f(uDiffuse, d.diffuse[0], d.diffuse[1], d.diffuse[2]);
      gl.Uniform1i(uUseTexture, d.texture ? 1 : 0);
      gl.Uniform1i(uPrimBase, GLint(d.first));
      gl.BindTexture(GL_TEXTURE_2D, d.texture);
      gl.DrawElements(GL_TRIANGLES, GLsizei(d.count * 3), GL_UNSIGNED_INT,
                      reinterpret_cast<const void*>(d.first * 3 * sizeof(uint32_t)));
    }
    gl.BindVertexArray(0);
    check("drawing");
  }

  /// Reads attachment `index` of the bound target (rows bottom to top).
  void read(int index, int width, int height, GLenum format, GLenum type, void* out) {
    gl.ReadBuffer(GLenum(GL_COLOR_ATTACHMENT0 + index));
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.ReadPixels(0, 0, width, height, format, type, out);
    check("reading pixels");
  }
};

GlRenderer::GlRenderer(std::unique_ptr<GlContext> context, Backend backend, const std::string& prefix,
                       const std::string& suffix)
    : context_(std::move(context)), impl_(std::make_unique<Impl>()), backend_(backend) {
  context_->makeCurrent();
  GlFunctions& gl = impl_->gl;
  std::string missing;
#define JUSTASK_GL_LOAD(type, name)                                          \
  gl.name = reinterpret_cast<type>(context_->getProcAddress("gl" #name));    \
  if (!gl.name) missing += std::string(missing.empty() ? "" : ", ") + "gl" #name;
  JUSTASK_GL_FUNCTIONS(JUSTASK_GL_LOAD)
#undef JUSTASK_GL_LOAD
  if (!missing.empty()) throw Error("OpenGL functions not found: " + missing);
  const char* renderer = reinterpret_cast<const char*>(gl.GetString(GL_RENDERER));
  const char* version = reinterpret_cast<const char*>(gl.GetString(GL_VERSION));
  glRenderer_ = renderer ? renderer : "unknown renderer";
  GLint major = 0, minor = 0;
  gl.GetIntegerv(GL_MAJOR_VERSION, &major);
  gl.GetIntegerv(GL_MINOR_VERSION, &minor);
  if (major * 10 + minor < 33) {
    throw Error("OpenGL 3.3 core needed, the context gives " + std::string(version ? version : "no version") + " (" +
                glRenderer_ + ")");
  }
  gl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &impl_->maxRenderbuffer);
  gl.GetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &impl_->maxTextureBuffer);
  gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &impl_->maxTexture);
  impl_->buildProgram();
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.Disable(GL_CULL_FACE);
  gl.Disable(GL_DITHER);
  gl.Disable(GL_BLEND);
  impl_->check("setting up the context");
  description_ = prefix + glRenderer_ + suffix;
}

GlRenderer::~GlRenderer() {
  try {
    context_->makeCurrent();
    impl_->releaseScene();
    impl_->releaseTarget(impl_->single);
    impl_->releaseTarget(impl_->super);
    if (impl_->program) impl_->gl.DeleteProgram(impl_->program);
  } catch (...) {
    // The context is gone with the renderer anyway.
  }
  impl_.reset();
  context_.reset();
}

void GlRenderer::setScene(std::shared_ptr<const scene::Scene> scene) {
  context_->makeCurrent();
  impl_->upload(std::move(scene));
}

Frame GlRenderer::render(const CameraPose& pose, const RenderSettings& s) {
  s.validate();
  if (!impl_->scene) throw Error("GL renderer: no scene (call setScene first)");
  context_->makeCurrent();
  Impl& m = *impl_;
  const int w = s.width, h = s.height, n = s.antialias;
  Frame f;
  const bool superSample = s.rgb && n > 1;
  if (superSample) {
    // RGB at n x the size: the sub-pixel centres of the contract; box-filtered here.
    const int W = w * n, H = h * n;
    m.bindTarget(m.super, W, H);
    m.draw(pose, s, W, H, true, false, false);
    std::vector<uint8_t> rgba(size_t(W) * size_t(H) * 4);
    m.read(0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    f.rgb.width = w;
    f.rgb.height = h;
    f.rgb.data.assign(size_t(w) * size_t(h) * 3, 0);
    const int samples = n * n;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        int sum[3] = {0, 0, 0};
        for (int j = 0; j < n; ++j) {
          const size_t row = size_t(H - 1 - (y * n + j)) * size_t(W);
          for (int i = 0; i < n; ++i) {
            const uint8_t* p = &rgba[(row + size_t(x * n + i)) * 4];
            sum[0] += p[0];
            sum[1] += p[1];
            sum[2] += p[2];
          }
        }
        uint8_t* o = f.rgb.at(x, y);
        for (int c = 0; c < 3; ++c) o[c] = uint8_t((2 * sum[c] + samples) / (2 * samples));
      }
    }
  }
  const bool wantColor = s.rgb && !superSample;
  if (wantColor || s.depth || s.semantic) {
    m.bindTarget(m.single, w, h);
    m.draw(pose, s, w, h, wantColor, s.depth, s.semantic);
    const size_t np = size_t(w) * size_t(h);
    if (wantColor) {
      std::vector<uint8_t> rgba(np * 4);
      m.read(0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
      f.rgb.width = w;
      f.rgb.height = h;
      f.rgb.data.resize(np * 3);
      for (int y = 0; y < h; ++y) {
        const uint8_t* src = &rgba[size_t(h - 1 - y) * size_t(w) * 4];
        uint8_t* dst = f.rgb.at(0, y);
        for (int x = 0; x < w; ++x) {
          dst[x * 3] = src[x * 4];
          dst[x * 3 + 1] = src[x * 4 + 1];
          dst[x * 3 + 2] = src[x * 4 + 2];
        }
      }
    }
    if (s.depth) {
      std::vector<float> d(np);
      m.read(1, w, h, GL_RED, GL_FLOAT, d.data());
      f.depth.width = w;
      f.depth.height = h;
      f.depth.data.resize(np);
      for (int y = 0; y < h; ++y) {
        std::memcpy(&f.depth.data[size_t(y) * size_t(w)], &d[size_t(h - 1 - y) * size_t(w)], size_t(w) * sizeof(float));
      }
    }
    if (s.semantic) {
      std::vector<int32_t> l(np * 2);
      m.read(2, w, h, GL_RG_INTEGER, GL_INT, l.data());
      f.labels.width = w;
      f.labels.height = h;
      f.labels.category.resize(np);
      f.labels.instance.resize(np);
      for (int y = 0; y < h; ++y) {
        const int32_t* src = &l[size_t(h - 1 - y) * size_t(w) * 2];
        for (int x = 0; x < w; ++x) {
          f.labels.category[size_t(y) * size_t(w) + size_t(x)] = src[x * 2];
          f.labels.instance[size_t(y) * size_t(w) + size_t(x)] = src[x * 2 + 1];
        }
      }
    }
  }
  return f;
}

}  // namespace justask::renderer::detail
