// The Embree ray-cast backend: primary rays in packets of 16 (4x4 pixel blocks) through
// scene::RayCaster::intersect16, shaded per the renderer's shading contract (camera.h,
// docs: interpolated normals / UVs / colours, bilinear REPEAT texture sampling, Lit / Unlit),
// multithreaded over 16x16-pixel tiles with a persistent worker pool.

#include <embree3/rtcore_config.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "backends.h"
#include "justask/core/error.h"
#include "justask/scene/ray_caster.h"

namespace justask::renderer::detail {

namespace {

using scene::PacketHit16;
using scene::RayPacket16;
using scene::Vec3f;

constexpr int kTile = 16;   // tile side, pixels (a multiple of the 4x4 packet block)
constexpr int kBlock = 4;   // packet block side, pixels

/// Runs work items on `threads` threads (the caller's included), one batch at a time.
class WorkerPool {
 public:
  explicit WorkerPool(int threads) {
    for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { loop(); });
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : workers_) t.join();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return int(workers_.size()) + 1; }

  /// Calls fn(i) for every i in [0, count), spread over the threads; returns when all are done.
  /// The first exception thrown by fn is rethrown here.
  void run(size_t count, const std::function<void(size_t)>& fn) {
    if (count == 0) return;
    if (workers_.empty() || count == 1) {
      for (size_t i = 0; i < count; ++i) fn(i);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      fn_ = &fn;
      count_ = count;
      next_.store(0);
      active_ = int(workers_.size());
      error_ = nullptr;
      ++generation_;
    }
    wake_.notify_all();
    work();
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return active_ == 0; });
    fn_ = nullptr;
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void work() {
    for (;;) {
      const size_t i = next_.fetch_add(1);
      if (i >= count_) return;
      try {
        (*fn_)(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!error_) error_ = std::current_exception();
        next_.store(count_);
      }
    }
  }
  void loop() {
    uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      work();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        --active_;
      }
      done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(size_t)>* fn_ = nullptr;
  size_t count_ = 0;
  std::atomic<size_t> next_{0};
  int active_ = 0;
  uint64_t generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

/// A material flattened for shading.
struct ShadeMaterial {
  float r = 0.8f, g = 0.8f, b = 0.8f;  ///< diffuse, linear [0, 1]
  const uint8_t* texels = nullptr;     ///< RGB8 rows top to bottom, or null (flat colour)
  int width = 0, height = 0;           ///< texture size, texels
};

/// One view to render: the camera and the output frame.
struct ViewJob {
  Vec3f origin = Vec3f::Zero();   ///< camera centre, metres
  Vec3f forward = Vec3f::Zero();  ///< unit
  Vec3f corner = Vec3f::Zero();   ///< ray direction through image position (0, 0) (top-left corner)
  Vec3f stepX = Vec3f::Zero(), stepY = Vec3f::Zero();  ///< change of the ray direction per pixel to the right / down
  Frame* frame = nullptr;
};

/// round(clamp(c, 0, 1) * 255) (c >= 0 after clamping, so adding 0.5 and truncating rounds).
uint8_t toByte(float c) { return uint8_t(int(std::min(std::max(c, 0.0f), 1.0f) * 255.0f + 0.5f)); }

/// What shading needs of one triangle, in one cache line: vertex normals and UVs in index order.
struct alignas(64) TriShade {
  float n[9];       ///< n0, n1, n2
  float uv[6];      ///< uv0, uv1, uv2 (zero without UVs)
  int32_t material;  ///< index into the flattened materials
};
static_assert(sizeof(TriShade) == 64, "one cache line per triangle");

class EmbreeRenderer final : public Renderer {
 public:
  explicit EmbreeRenderer(int threads) : pool_(threads) {}

  std::string description() const override {
    return "embree (Embree " RTC_VERSION_STRING ", ray packets of 16, " + std::to_string(pool_.threads()) +
           " threads)";
  }
  Backend backend() const override { return Backend::Embree; }

  void setScene(std::shared_ptr<const scene::Scene> s) override {
    if (!s) throw InvalidArgument("Embree renderer: null scene");
    const size_t nv = s->positions.size(), nt = s->triangleCount();
    const std::string what = "Embree renderer: scene '" + (s->source.empty() ? s->name : s->source) + "' ";
    if (s->normals.size() != nv || s->triangleMaterial.size() != nt || s->triangleSemantics.size() != nt ||
        (!s->uvs.empty() && s->uvs.size() != nv) || (!s->colors.empty() && s->colors.size() != nv)) {
      throw InvalidArgument(what + "has inconsistent attribute arrays (call Scene::finalize())");
    }
    for (size_t t = 0; t < nt; ++t) {
      if (s->triangleMaterial[t] < 0 || size_t(s->triangleMaterial[t]) >= s->materials.size()) {
        throw InvalidArgument(what + "triangle " + std::to_string(t) + ": material index out of range");
      }
    }
    auto caster = std::make_unique<scene::RayCaster>(s, scene::RayKernels::Native);
    std::vector<ShadeMaterial> mats;
    mats.reserve(s->materials.size());
    for (const auto& m : s->materials) {
      ShadeMaterial sm;
      sm.r = m.diffuse.x();
      sm.g = m.diffuse.y();
      sm.b = m.diffuse.z();
      if (m.texture >= 0 && size_t(m.texture) < s->textures.size() && !s->uvs.empty()) {
        const auto& t = s->textures[size_t(m.texture)];
        if (t && t->width > 0 && t->height > 0 && t->rgb.size() >= size_t(t->width) * size_t(t->height) * 3) {
          sm.texels = t->rgb.data();
          sm.width = t->width;
          sm.height = t->height;
        }
      }
      mats.push_back(sm);
    }
    std::vector<TriShade> tris(nt);
    std::vector<float> colors(s->colors.empty() ? 0 : nt * 9);
    for (size_t t = 0; t < nt; ++t) {
      TriShade& ts = tris[t];
      for (size_t c = 0; c < 3; ++c) {
        const uint32_t i = s->indices[3 * t + c];
        const Vec3f& n = s->normals[i];
        ts.n[3 * c] = n.x();
        ts.n[3 * c + 1] = n.y();
        ts.n[3 * c + 2] = n.z();
        ts.uv[2 * c] = s->uvs.empty() ? 0.0f : s->uvs[i].x();
        ts.uv[2 * c + 1] = s->uvs.empty() ? 0.0f : s->uvs[i].y();
        if (!colors.empty()) {
          colors[t * 9 + 3 * c] = s->colors[i].x();
          colors[t * 9 + 3 * c + 1] = s->colors[i].y();
          colors[t * 9 + 3 * c + 2] = s->colors[i].z();
        }
      }
      ts.material = s->triangleMaterial[t];
    }
    caster_ = std::move(caster);
    triangles_ = std::move(tris);
    colors_ = std::move(colors);
    materials_ = std::move(mats);
    scene_ = std::move(s);
  }

  Frame render(const CameraPose& pose, const RenderSettings& settings) override {
    std::vector<Frame> frames = renderMany({pose}, settings);
    return std::move(frames.front());
  }

  std::vector<Frame> renderMany(const std::vector<CameraPose>& poses, const RenderSettings& s) override {
    s.validate();
    if (!caster_) throw Error("Embree renderer: no scene (call setScene first)");
    std::vector<Frame> frames(poses.size());
    std::vector<ViewJob> jobs(poses.size());
    const double tanV = std::tan(s.vfov / 2.0);
    const double tanH = tanV * double(s.width) / double(s.height);
    for (size_t k = 0; k < poses.size(); ++k) {
      const CameraPose& p = poses[k];
      if (!(p.position.allFinite() && std::isfinite(p.heading) &&
            std::isfinite(p.elevation))) {
        throw InvalidArgument("camera pose must be finite");
      }
      const CameraBasis b = cameraBasis(p.heading, p.elevation);
      ViewJob& j = jobs[k];
      j.origin = p.position.cast<float>();
      j.forward = b.forward.cast<float>();
      // pixelRay(): forward + ((2 px / W - 1) tanH) right + ((1 - 2 py / H) tanV) up, in double.
      j.corner = (b.forward - tanH * b.right + tanV * b.up).cast<float>();
      j.stepX = (2.0 * tanH / double(s.width) * b.right).cast<float>();
      j.stepY = (-2.0 * tanV / double(s.height) * b.up).cast<float>();
      Frame& f = frames[k];
      const size_t n = size_t(s.width) * size_t(s.height);
      if (s.rgb) f.rgb = ImageRGB{s.width, s.height, std::vector<uint8_t>(n * 3, 0)};
      if (s.depth) f.depth = DepthMap{s.width, s.height, std::vector<float>(n, 0.0f)};
      if (s.semantic) f.labels = LabelMap{s.width, s.height, std::vector<int32_t>(n, 0), std::vector<int32_t>(n, -1)};
      j.frame = &f;
    }
    const int tilesX = (s.width + kTile - 1) / kTile, tilesY = (s.height + kTile - 1) / kTile;
    const size_t perView = size_t(tilesX) * size_t(tilesY);
    pool_.run(perView * jobs.size(), [&](size_t item) {
      const size_t tile = item % perView;
      renderTile(jobs[item / perView], s, int(tile % size_t(tilesX)) * kTile, int(tile / size_t(tilesX)) * kTile);
    });
    return frames;
  }

 private:
  /// Fills a packet for the 4x4 block at (x0, y0) with sub-pixel offset (ox, oy).
  void fillPacket(const ViewJob& j, const RenderSettings& s, int x0, int y0, float ox, float oy,
                  RayPacket16& p) const {
    for (int k = 0; k < 16; ++k) {
      const int x = x0 + (k & 3), y = y0 + (k >> 2);
      const float px = float(x) + ox, py = float(y) + oy;
      const Vec3f d = j.corner + j.stepX * px + j.stepY * py;
      p.orgX[k] = j.origin.x();
      p.orgY[k] = j.origin.y();
      p.orgZ[k] = j.origin.z();
      p.dirX[k] = d.x();
      p.dirY[k] = d.y();
      p.dirZ[k] = d.z();
      p.tnear[k] = s.nearPlane;
      p.tfar[k] = s.farPlane;
      p.valid[k] = x < s.width && y < s.height ? -1 : 0;
    }
  }

  /// Shaded colour of lane k of a hit packet (per the shading contract), linear RGB in [0, 1].
  void shade(const RayPacket16& p, const PacketHit16& h, int k, Shading shading, float rgb[3]) const {
    const size_t tri = size_t(h.triangle[k]);
    const TriShade& ts = triangles_[tri];
    const float b1 = h.u[k], b2 = h.v[k], b0 = 1.0f - b1 - b2;
    const ShadeMaterial& m = materials_[size_t(ts.material)];
    float r = m.r, g = m.g, b = m.b;
    if (m.texels) {
      // Bilinear, REPEAT, texel centres at +0.5, rows top to bottom (t = 1 - v).
      float u = b0 * ts.uv[0] + b1 * ts.uv[2] + b2 * ts.uv[4];
      float v = 1.0f - (b0 * ts.uv[1] + b1 * ts.uv[3] + b2 * ts.uv[5]);
      u -= std::floor(u);
      v -= std::floor(v);
      const float tx = u * float(m.width) - 0.5f, ty = v * float(m.height) - 0.5f;
      const float fx0 = std::floor(tx), fy0 = std::floor(ty);
      const float fx = tx - fx0, fy = ty - fy0;
      int x0 = int(fx0), y0 = int(fy0);  // in [-1, size - 1]
      if (x0 < 0) x0 += m.width;
      if (y0 < 0) y0 += m.height;
      if (x0 >= m.width) x0 -= m.width;
      if (y0 >= m.height) y0 -= m.height;
      const int x1 = x0 + 1 >= m.width ? 0 : x0 + 1, y1 = y0 + 1 >= m.height ? 0 : y0 + 1;
      const size_t w = size_t(m.width);
      const uint8_t* a00 = m.texels + (size_t(y0) * w + size_t(x0)) * 3;
      const uint8_t* a10 = m.texels + (size_t(y0) * w + size_t(x1)) * 3;
      const uint8_t* a01 = m.texels + (size_t(y1) * w + size_t(x0)) * 3;
      const uint8_t* a11 = m.texels + (size_t(y1) * w + size_t(x1)) * 3;
      constexpr float kInv = 1.0f / 255.0f;
      const float w00 = (1 - fx) * (1 - fy) * kInv, w10 = fx * (1 - fy) * kInv, w01 = (1 - fx) * fy * kInv,
                  w11 = fx * fy * kInv;
      r = w00 * float(a00[0]) + w10 * float(a10[0]) + w01 * float(a01[0]) + w11 * float(a11[0]);
      g = w00 * float(a00[1]) + w10 * float(a10[1]) + w01 * float(a01[1]) + w11 * float(a11[1]);
      b = w00 * float(a00[2]) + w10 * float(a10[2]) + w01 * float(a01[2]) + w11 * float(a11[2]);
    }
    if (!colors_.empty()) {
      const float* c = &colors_[tri * 9];
      r *= b0 * c[0] + b1 * c[3] + b2 * c[6];
      g *= b0 * c[1] + b1 * c[4] + b2 * c[7];
      b *= b0 * c[2] + b1 * c[5] + b2 * c[8];
    }
    if (shading == Shading::Lit) {
      const float nx = b0 * ts.n[0] + b1 * ts.n[3] + b2 * ts.n[6];
      const float ny = b0 * ts.n[1] + b1 * ts.n[4] + b2 * ts.n[7];
      const float nz = b0 * ts.n[2] + b1 * ts.n[5] + b2 * ts.n[8];
      const float dx = p.dirX[k], dy = p.dirY[k], dz = p.dirZ[k];
      const float nn = nx * nx + ny * ny + nz * nz, dd = dx * dx + dy * dy + dz * dz;
      // |n . v| with v = -d / |d|; a degenerate normal counts as facing the camera.
      const float c = nn > 0 ? std::abs(nx * dx + ny * dy + nz * dz) / std::sqrt(nn * dd) : 1.0f;
      const float f = kAmbient + (1.0f - kAmbient) * std::min(c, 1.0f);
      r *= f;
      g *= f;
      b *= f;
    }
    rgb[0] = std::min(std::max(r, 0.0f), 1.0f);
    rgb[1] = std::min(std::max(g, 0.0f), 1.0f);
    rgb[2] = std::min(std::max(b, 0.0f), 1.0f);
  }

  /// Writes depth and labels of the pixel-centre packet.
  void writeGeometry(const ViewJob& j, const RenderSettings& s, int x0, int y0, const RayPacket16& p,
                     const PacketHit16& h) const {
    Frame& f = *j.frame;
    for (int k = 0; k < 16; ++k) {
      if (!p.valid[k] || h.triangle[k] < 0) continue;
      const size_t pix = size_t(y0 + (k >> 2)) * size_t(s.width) + size_t(x0 + (k & 3));
      if (s.depth) {
        const Vec3f d{p.dirX[k], p.dirY[k], p.dirZ[k]};
        f.depth.data[pix] = s.euclideanDepth ? h.t[k] * scene::length3(d) : h.t[k] * scene::dot3(d, j.forward);
      }
      if (s.semantic) {
        const scene::SemanticIds& ids = scene_->triangleSemantics[size_t(h.triangle[k])];
        f.labels.category[pix] = ids.category;
        f.labels.instance[pix] = ids.instance;
      }
    }
  }

  void renderTile(const ViewJob& j, const RenderSettings& s, int tx, int ty) const {
    RayPacket16 p;
    PacketHit16 h;
    const int n = s.antialias;
    const bool geometry = s.depth || s.semantic;
    Frame& f = *j.frame;
    const int xEnd = std::min(tx + kTile, s.width), yEnd = std::min(ty + kTile, s.height);
    for (int y0 = ty; y0 < yEnd; y0 += kBlock) {
      for (int x0 = tx; x0 < xEnd; x0 += kBlock) {
        if (n == 1) {
          fillPacket(j, s, x0, y0, 0.5f, 0.5f, p);
          caster_->intersect16(p, h);
          if (s.rgb) {
            for (int k = 0; k < 16; ++k) {
              if (!p.valid[k] || h.triangle[k] < 0) continue;
              float c[3];
              shade(p, h, k, s.shading, c);
              uint8_t* out = f.rgb.at(x0 + (k & 3), y0 + (k >> 2));
              out[0] = toByte(c[0]);
              out[1] = toByte(c[1]);
              out[2] = toByte(c[2]);
            }
          }
          if (geometry) writeGeometry(j, s, x0, y0, p, h);
          continue;
        }
        if (geometry) {
          fillPacket(j, s, x0, y0, 0.5f, 0.5f, p);
          caster_->intersect16(p, h);
          writeGeometry(j, s, x0, y0, p, h);
        }
        if (!s.rgb) continue;
        float sum[16][3] = {};
        for (int sj = 0; sj < n; ++sj) {
          for (int si = 0; si < n; ++si) {
            fillPacket(j, s, x0, y0, (float(si) + 0.5f) / float(n), (float(sj) + 0.5f) / float(n), p);
            caster_->intersect16(p, h);
            for (int k = 0; k < 16; ++k) {
              if (!p.valid[k] || h.triangle[k] < 0) continue;
              float c[3];
              shade(p, h, k, s.shading, c);
              sum[k][0] += c[0];
              sum[k][1] += c[1];
              sum[k][2] += c[2];
            }
          }
        }
        const float inv = 1.0f / float(n * n);
        for (int k = 0; k < 16; ++k) {
          if (!p.valid[k]) continue;
          uint8_t* out = f.rgb.at(x0 + (k & 3), y0 + (k >> 2));
          for (int c = 0; c < 3; ++c) out[c] = toByte(sum[k][c] * inv);
        }
      }
    }
  }

  WorkerPool pool_;
  std::shared_ptr<const scene::Scene> scene_;
  std::unique_ptr<scene::RayCaster> caster_;
  std::vector<ShadeMaterial> materials_;
  std::vector<TriShade> triangles_;  ///< per triangle
  std::vector<float> colors_;        ///< per triangle c0, c1, c2 (9 floats), empty without vertex colours
};

}  // namespace

std::unique_ptr<Renderer> makeEmbreeRenderer(const BackendRequest& request) {
  if (request.threads < 0) {
    throw InvalidArgument("Embree renderer: threads must be >= 0 (0 = all cores), got " +
                          std::to_string(request.threads));
  }
  int threads = request.threads;
  if (threads == 0) threads = std::max(1, int(std::thread::hardware_concurrency()));
  return std::make_unique<EmbreeRenderer>(threads);
}

}  // namespace justask::renderer::detail
