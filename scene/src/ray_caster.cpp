// Ray queries over a Scene with Embree 3 (the only file of scene/ that includes Embree).

#include "justask/scene/ray_caster.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string>

#include "justask/core/error.h"

namespace justask::scene {

namespace {

constexpr float kSegmentTrim = 1e-3f;   // occluded(): metres trimmed at both ends of a segment
constexpr float kFloorMerge = 1e-3f;    // floorsBelow(): surfaces closer than this are one, m
constexpr float kSampleStep = 0.1f;     // clearSweep(): floor sampling step, m
constexpr float kProbeLift = 0.02f;     // probe rays start this far above their reach, m
constexpr float kHeadroomLift = 0.05f;  // standable(): headroom ray starts this far up, m
constexpr float kMinFloorNormalZ = 0.7f;  // a surface under the robot must be this level
constexpr float kProfileTolerance = 0.03f;  // floor profile pieces: max deviation from chord, m
constexpr int kClearanceDirections = 8;
constexpr int kRimSides = 16;

void initRay(RTCRay& ray, const Vec3f& origin, const Vec3f& dir, float tnear, float tfar) {
  ray.org_x = origin.x();
  ray.org_y = origin.y();
  ray.org_z = origin.z();
  ray.tnear = tnear;
  ray.dir_x = dir.x();
  ray.dir_y = dir.y();
  ray.dir_z = dir.z();
  ray.time = 0.0f;
  ray.tfar = tfar;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
}

void initRayHit(RTCRayHit& rh, const Vec3f& origin, const Vec3f& dir, float tnear, float tfar) {
  initRay(rh.ray, origin, dir, tnear, tfar);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  for (unsigned& id : rh.hit.instID) id = RTC_INVALID_GEOMETRY_ID;
}

// Sample heights (above the floor, metres) of the horizontal clearance rays: from just above
// the largest step to just below the top of the body, at most 0.45 m apart.
std::vector<float> clearanceHeights(float bodyHeight, float maxStep) {
  const float lo = maxStep + 0.05f;
  const float hi = bodyHeight - 0.02f;
  if (!(hi > lo)) return {std::max(lo, 0.05f)};
  const int n = std::max(2, int(std::ceil((hi - lo) / 0.45f)) + 1);
  std::vector<float> h(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) h[size_t(i)] = lo + (hi - lo) * float(i) / float(n - 1);
  return h;
}

const char* errorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "error";
}

}  // namespace

struct RayCaster::Impl {
  std::shared_ptr<const Scene> scene;
  RTCDevice device = nullptr;
  RTCScene rtcScene = nullptr;
  std::vector<Vec3f> faceNormals;  // unit, counter-clockwise winding; (0,0,0) when degenerate
  std::mutex errorMutex;
  std::string lastError;

  static void onError(void* user, RTCError code, const char* message) {
    auto* self = static_cast<Impl*>(user);
    std::lock_guard<std::mutex> lock(self->errorMutex);
    self->lastError = std::string(errorName(code)) + (message ? std::string(": ") + message : "");
  }

  // Throws justask::Error when the device reports an error.
  void check(const char* stage) {
    const RTCError code = rtcGetDeviceError(device);
    if (code == RTC_ERROR_NONE) return;
    std::string message;
    {
      std::lock_guard<std::mutex> lock(errorMutex);
      message = lastError.empty() ? errorName(code) : lastError;
    }
    throw Error("Embree: " + std::string(stage) + " of scene '" +
                (scene->source.empty() ? scene->name : scene->source) + "': " + message);
  }

  void release() {
    if (rtcScene) rtcReleaseScene(rtcScene);
    if (device) rtcReleaseDevice(device);
    rtcScene = nullptr;
    device = nullptr;
  }

  // Fills a RayHit from Embree's answer; `dir` is unit.
  void fill(const RTCRayHit& rh, const Vec3f& origin, const Vec3f& dir, RayHit& out) const {
    out = RayHit{};
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return;
    const size_t tri = rh.hit.primID;
    out.hit = true;
    out.distance = rh.ray.tfar;
    out.point = origin + dir * rh.ray.tfar;
    out.triangle = int(tri);
    out.u = rh.hit.u;
    out.v = rh.hit.v;
    Vec3f n = tri < faceNormals.size() ? faceNormals[tri] : Vec3f{0, 0, 0};
    if (dot3(n, n) == 0.0f) {  // degenerate in float: use Embree's normal
      n = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
      const float l = length3(n);
      n = l > 0 ? Vec3f(n * (1.0f / l)) : Vec3f(-dir);
      out.frontFace = false;
    } else {
      out.frontFace = dot3(n, dir) < 0.0f;
    }
    out.normal = dot3(n, dir) > 0.0f ? Vec3f(-n) : n;
    if (tri < scene->triangleSemantics.size()) out.semantics = scene->triangleSemantics[tri];
  }
};

RayCaster::RayCaster(std::shared_ptr<const Scene> scene, RayKernels kernels) : impl_(std::make_unique<Impl>()) {
  if (!scene) throw InvalidArgument("RayCaster: null scene");
  Impl& m = *impl_;
  m.scene = std::move(scene);
  const Scene& s = *m.scene;
  const std::string src = s.source.empty() ? s.name : s.source;
  const size_t nt = s.triangleCount();
  const size_t nv = s.positions.size();
  for (size_t k = 0; k < nt * 3; ++k) {
    if (s.indices[k] >= nv) {
      throw FormatError(src, "triangle " + std::to_string(k / 3),
                        "vertex index " + std::to_string(s.indices[k]) + " out of range");
    }
  }
  m.faceNormals.resize(nt);
  for (size_t t = 0; t < nt; ++t) {
    const Vec3f& a = s.positions[s.indices[3 * t]];
    const Vec3f& b = s.positions[s.indices[3 * t + 1]];
    const Vec3f& c = s.positions[s.indices[3 * t + 2]];
    const Vec3f n = (b - a).cross(c - a);
    const float l = length3(n);
    m.faceNormals[t] = l > 0 && std::isfinite(l) ? Vec3f(n * (1.0f / l)) : Vec3f{0, 0, 0};
  }

  // Portable: Embree's SSE4.2 kernels, which every x86-64 CPU that Embree runs on has.
  // (A build without them, e.g. for another architecture, falls back to its default.)
  if (kernels == RayKernels::Portable) m.device = rtcNewDevice("verbose=0,isa=sse4.2");
  if (!m.device) m.device = rtcNewDevice("verbose=0");
  if (!m.device) {
    throw Error("Embree: cannot create a device for scene '" + src +
                "': " + errorName(rtcGetDeviceError(nullptr)));
  }
  rtcSetDeviceErrorFunction(m.device, &Impl::onError, &m);
  try {
    m.rtcScene = rtcNewScene(m.device);
    m.check("creating the scene");
    rtcSetSceneFlags(m.rtcScene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(m.rtcScene, RTC_BUILD_QUALITY_HIGH);
    if (nt > 0) {
      RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
      m.check("creating the triangle geometry");
      // Embree-owned buffers: they are padded as Embree requires.
      auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
      auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
      if (!vertices || !indices) {
        rtcReleaseGeometry(geom);
        m.check("allocating buffers");
        throw Error("Embree: cannot allocate buffers for scene '" + src + "'");
      }
      for (size_t i = 0; i < nv; ++i) {
        vertices[3 * i] = s.positions[i].x();
        vertices[3 * i + 1] = s.positions[i].y();
        vertices[3 * i + 2] = s.positions[i].z();
      }
      std::memcpy(indices, s.indices.data(), nt * 3 * sizeof(unsigned));
      rtcCommitGeometry(geom);
      rtcAttachGeometry(m.rtcScene, geom);
      rtcReleaseGeometry(geom);
      m.check("adding the triangles");
    }
    rtcCommitScene(m.rtcScene);
    m.check("building the BVH");
  } catch (...) {
    m.release();
    throw;
  }
}

RayCaster::~RayCaster() {
  if (impl_) impl_->release();
}

const Scene& RayCaster::scene() const { return *impl_->scene; }
std::shared_ptr<const Scene> RayCaster::sharedScene() const { return impl_->scene; }

RayHit RayCaster::closestHit(const Vec3f& origin, const Vec3f& dir, float tnear, float tfar) const {
  const float l = length3(dir);
  if (!(l > 0) || !(tfar > tnear)) return RayHit{};
  const Vec3f u = dir * (1.0f / l);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  initRayHit(rh, origin, u, std::max(tnear, 0.0f), tfar);
  rtcIntersect1(impl_->rtcScene, &ctx, &rh);
  RayHit out;
  impl_->fill(rh, origin, u, out);
  return out;
}

bool RayCaster::occludedRay(const Vec3f& origin, const Vec3f& dir, float tnear, float tfar) const {
  const float l = length3(dir);
  if (!(l > 0) || !(tfar > tnear)) return false;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay ray;
  initRay(ray, origin, dir * (1.0f / l), std::max(tnear, 0.0f), tfar);
  rtcOccluded1(impl_->rtcScene, &ctx, &ray);
  return ray.tfar < 0.0f;  // Embree sets tfar to -inf on a hit
}

bool RayCaster::occluded(const Vec3f& from, const Vec3f& to) const {
  const Vec3f d = to - from;
  const float l = length3(d);
  if (!(l > 2 * kSegmentTrim)) return false;
  return occludedRay(from, d, kSegmentTrim, l - kSegmentTrim);
}

std::vector<RayHit> RayCaster::surfacesBelow(float x, float y, float topZ, float minNormalZ) const {
  std::vector<RayHit> out;
  const Vec3f origin{x, y, topZ};
  const Vec3f down{0, 0, -1};
  float tnear = 0.0f;
  for (int guard = 0; guard < 1024; ++guard) {
    const RayHit h = closestHit(origin, down, tnear, 1e30f);
    if (!h.hit) break;
    if (h.normal.z() >= minNormalZ) {
      if (out.empty() || out.back().point.z() - h.point.z() > kFloorMerge) {
        out.push_back(h);
      } else if (h.frontFace && !out.back().frontFace) {
        out.back() = h;  // coincident surfaces: prefer the one facing up
      }
    }
    // Step past this surface (relative to the distance, for far-away origins).
    tnear = std::max(h.distance + 1e-4f, std::nextafter(h.distance, 1e30f));
  }
  return out;
}

std::vector<float> RayCaster::floorsBelow(float x, float y, float topZ, float minNormalZ) const {
  std::vector<float> out;
  for (const RayHit& h : surfacesBelow(x, y, topZ, minNormalZ)) out.push_back(h.point.z());
  return out;
}

bool RayCaster::standable(const Vec3f& floor, float radius, float bodyHeight, float maxStep) const {
  // Headroom.
  if (bodyHeight > kHeadroomLift &&
      occludedRay({floor.x(), floor.y(), floor.z() + kHeadroomLift}, {0, 0, 1}, 0.0f, bodyHeight - kHeadroomLift)) {
    return false;
  }
  // Obstacles within the footprint, above the largest step: spokes from the centre, and the
  // rim (a polygon whose edges stay outside the radius) for corners between the spokes.
  const std::vector<float> heights = clearanceHeights(bodyHeight, maxStep);
  constexpr float kPi = 3.14159265358979f;
  for (int d = 0; d < kClearanceDirections; ++d) {
    const float a = 2.0f * kPi * float(d) / float(kClearanceDirections);
    const Vec3f dir{std::cos(a), std::sin(a), 0};
    for (float h : heights) {
      if (occludedRay({floor.x(), floor.y(), floor.z() + h}, dir, 0.0f, radius)) return false;
    }
  }
  const float rim = radius / std::cos(kPi / float(kRimSides));
  for (int d = 0; d < kRimSides; ++d) {
    const float a0 = 2.0f * kPi * float(d) / float(kRimSides), a1 = 2.0f * kPi * float(d + 1) / float(kRimSides);
    for (float h : heights) {
      const Vec3f p0{floor.x() + rim * std::cos(a0), floor.y() + rim * std::sin(a0), floor.z() + h};
      const Vec3f p1{floor.x() + rim * std::cos(a1), floor.y() + rim * std::sin(a1), floor.z() + h};
      if (occludedRay(p0, p1 - p0, 0.0f, length3(p1 - p0))) return false;
    }
  }
  // Floor under the footprint's rim (no cliff within the radius).
  for (int d = 0; d < kClearanceDirections; ++d) {
    const float a = 2.0f * 3.14159265358979f * (float(d) + 0.5f) / float(kClearanceDirections);
    const Vec3f p{floor.x() + 0.9f * radius * std::cos(a), floor.y() + 0.9f * radius * std::sin(a),
                  floor.z() + maxStep + kProbeLift};
    const RayHit h = closestHit(p, {0, 0, -1}, 0.0f, 2 * (maxStep + kProbeLift));
    if (!h.hit || h.normal.z() < kMinFloorNormalZ) return false;
  }
  return true;
}

bool RayCaster::clearSweep(const Vec3f& a, const Vec3f& b, float radius, float bodyHeight,
                           float maxStep) const {
  if (!standable(a, radius, bodyHeight, maxStep) || !standable(b, radius, bodyHeight, maxStep)) return false;
  const float dx = b.x() - a.x(), dy = b.y() - a.y();
  const float len = std::sqrt(dx * dx + dy * dy);
  if (len < 1e-3f) return std::abs(b.z() - a.z()) <= maxStep;
  const std::vector<float> heights = clearanceHeights(bodyHeight, maxStep);
  // Quick reject on level paths: a ray at mid-body height along the centre line.
  if (std::abs(b.z() - a.z()) <= 0.05f) {
    const float h = 0.5f * (maxStep + bodyHeight);
    if (occluded({a.x(), a.y(), a.z() + h}, {b.x(), b.y(), b.z() + h})) return false;
  }
  const float ux = dx / len, uy = dy / len;
  const int n = std::max(1, int(std::ceil(len / kSampleStep)));
  std::vector<Vec3f> profile(size_t(n) + 1);
  const float offsets[5] = {0.0f, -radius, radius, -0.5f * radius, 0.5f * radius};
  for (float off : offsets) {
    // Floor profile along this line, following steps of at most maxStep.
    float zc = a.z();
    for (int k = 0; k <= n; ++k) {
      const float t = len * float(k) / float(n);
      const float x = a.x() + ux * t - uy * off, y = a.y() + uy * t + ux * off;
      const RayHit h = closestHit({x, y, zc + maxStep + kProbeLift}, {0, 0, -1}, 0.0f,
                                  2 * (maxStep + kProbeLift));
      if (!h.hit || h.normal.z() < kMinFloorNormalZ) return false;
      const float z = h.point.z();
      if (k > 0 && std::abs(z - zc) > maxStep) return false;
      zc = z;
      profile[size_t(k)] = {x, y, z};
    }
    if (std::abs(zc - b.z()) > maxStep) return false;
    // Nothing overhead between the largest step and the top of the body.
    for (const Vec3f& p : profile) {
      if (occludedRay({p.x(), p.y(), p.z() + maxStep + kProbeLift}, {0, 0, 1}, 0.0f,
                      bodyHeight - maxStep - kProbeLift)) {
        return false;
      }
    }
    // Rays at several heights above the floor, along pieces where the profile is linear.
    int k0 = 0;
    while (k0 < n) {
      int k1 = k0 + 1;
      while (k1 < n) {
        const int k2 = k1 + 1;
        bool linear = true;
        for (int j = k0 + 1; j < k2 && linear; ++j) {
          const float f = float(j - k0) / float(k2 - k0);
          const float zl = profile[size_t(k0)].z() + f * (profile[size_t(k2)].z() - profile[size_t(k0)].z());
          linear = std::abs(profile[size_t(j)].z() - zl) <= kProfileTolerance;
        }
        if (!linear) break;
        k1 = k2;
      }
      const Vec3f& p0 = profile[size_t(k0)];
      const Vec3f& p1 = profile[size_t(k1)];
      for (float h : heights) {
        if (occluded({p0.x(), p0.y(), p0.z() + h}, {p1.x(), p1.y(), p1.z() + h})) return false;
      }
      k0 = k1;
    }
  }
  return true;
}

void RayCaster::intersect(const Vec3f* origins, const Vec3f* dirs, size_t count, RayHit* hits,
                          float tfar) const {
  constexpr size_t kChunk = 256;
  RTCRayHit rays[kChunk];
  Vec3f units[kChunk];
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  for (size_t begin = 0; begin < count; begin += kChunk) {
    const size_t m = std::min(kChunk, count - begin);
    for (size_t i = 0; i < m; ++i) {
      const Vec3f& d = dirs[begin + i];
      const float l = length3(d);
      units[i] = l > 0 ? Vec3f(d * (1.0f / l)) : Vec3f{0, 0, 1};
      // A zero direction gets an empty interval: no hit, as closestHit.
      initRayHit(rays[i], origins[begin + i], units[i], 0.0f, l > 0 && tfar > 0 ? tfar : -1.0f);
    }
    rtcIntersect1M(impl_->rtcScene, &ctx, rays, unsigned(m), sizeof(RTCRayHit));
    for (size_t i = 0; i < m; ++i) impl_->fill(rays[i], origins[begin + i], units[i], hits[begin + i]);
  }
}

void RayCaster::intersect16(const RayPacket16& rays, PacketHit16& hits) const {
  alignas(64) RTCRayHit16 rh;
  constexpr size_t kBytes = 16 * sizeof(float);
  std::memcpy(rh.ray.org_x, rays.orgX, kBytes);
  std::memcpy(rh.ray.org_y, rays.orgY, kBytes);
  std::memcpy(rh.ray.org_z, rays.orgZ, kBytes);
  std::memcpy(rh.ray.dir_x, rays.dirX, kBytes);
  std::memcpy(rh.ray.dir_y, rays.dirY, kBytes);
  std::memcpy(rh.ray.dir_z, rays.dirZ, kBytes);
  std::memcpy(rh.ray.tnear, rays.tnear, kBytes);
  std::memcpy(rh.ray.tfar, rays.tfar, kBytes);
  for (int i = 0; i < 16; ++i) {
    rh.ray.time[i] = 0.0f;
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.id[i] = unsigned(i);
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect16(rays.valid, impl_->rtcScene, &ctx, &rh);
  for (int i = 0; i < 16; ++i) {
    const bool hit = rays.valid[i] != 0 && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
    hits.t[i] = hit ? rh.ray.tfar[i] : 0.0f;
    hits.u[i] = rh.hit.u[i];
    hits.v[i] = rh.hit.v[i];
    hits.triangle[i] = hit ? int(rh.hit.primID[i]) : -1;
  }
}

}  // namespace justask::scene
