#pragma once
// Ray queries over a Scene with Embree 3: closest hit with semantic ids, occlusion, floors
// under a point and the robot's clearance sweep. Used by the graph builder, the task
// generator and the ray-cast renderer. Frame: z-up, metres (the Scene's world frame).

#include <cstddef>
#include <memory>
#include <vector>

#include "justask/scene/scene.h"

namespace justask::scene {

/// The result of one ray.
struct RayHit {
  bool hit = false;
  float distance = 0;   ///< metres from the origin along the normalised direction
  Vec3f point = Vec3f::Zero();   ///< world hit point, metres
  Vec3f normal = Vec3f::Zero();  ///< geometric normal, unit, facing the ray origin
  bool frontFace = false;  ///< the ray hit the side the triangle's counter-clockwise winding faces
  int triangle = -1;    ///< triangle index into Scene::indices / 3
  SemanticIds semantics;  ///< Scene::triangleSemantics of that triangle (defaults when absent)
  float u = 0, v = 0;   ///< barycentrics: point = (1-u-v) p0 + u p1 + v p2 (the triangle's indices in order)
};

/// 16 rays as structure of arrays (one 4x4 pixel block of the ray-cast renderer). Directions
/// need not be unit: t, tnear and tfar are in units of |dir|.
struct alignas(64) RayPacket16 {
  float orgX[16], orgY[16], orgZ[16];  ///< origins, metres
  float dirX[16], dirY[16], dirZ[16];  ///< directions (any length)
  float tnear[16], tfar[16];           ///< parameter interval
  int valid[16];                       ///< -1 = trace this lane, 0 = leave it out
};

/// The answers to a RayPacket16; triangle -1 where nothing was hit (or the lane was invalid).
struct alignas(64) PacketHit16 {
  float t[16];          ///< ray parameter of the hit, units of |dir|
  float u[16], v[16];   ///< barycentrics as RayHit::u / v
  int triangle[16];     ///< index into Scene::indices / 3, -1 = no hit
};

/// Which of Embree's kernels answer the queries. Embree picks the widest the CPU has (SSE4.2,
/// AVX2, AVX-512), and they do not round alike: a ray grazing a triangle edge can hit with one and
/// miss with another, so graphs built from many such tests differ between CPUs.
enum class RayKernels {
  Portable,  ///< SSE4.2 on every x86-64 CPU: the same answers everywhere (graph and task building)
  Native,    ///< the widest the CPU has: faster (rendering, where a pixel may differ)
};

/// A BVH over a Scene's triangles (two-sided, robust traversal). Immutable after construction;
/// every query is const and thread-safe.
class RayCaster {
 public:
  /// Builds the BVH once. Throws justask::Error with Embree's message when Embree fails.
  explicit RayCaster(std::shared_ptr<const Scene> scene, RayKernels kernels = RayKernels::Portable);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// Nearest hit along origin + t * normalize(dir), t in (tnear, tfar) metres. A zero `dir`
  /// gives no hit.
  RayHit closestHit(const Vec3f& origin, const Vec3f& dir, float tnear = 0.0f, float tfar = 1e30f) const;
  /// Whether any triangle blocks the open segment from -> to (1 mm trimmed at both ends).
  bool occluded(const Vec3f& from, const Vec3f& to) const;
  /// Whether any triangle blocks origin + t * normalize(dir), t in (tnear, tfar) metres.
  bool occludedRay(const Vec3f& origin, const Vec3f& dir, float tnear, float tfar) const;
  /// z (metres) of every surface under (x, y) below `topZ` whose normal, turned towards the
  /// sky, has z >= minNormalZ; top to bottom, coincident surfaces (within 1 mm) merged.
  std::vector<float> floorsBelow(float x, float y, float topZ, float minNormalZ = 0.7f) const;
  /// The hits behind floorsBelow() (same order and merging), with their winding and semantics.
  std::vector<RayHit> surfacesBelow(float x, float y, float topZ, float minNormalZ = 0.7f) const;
  /// Whether the robot (an upright cylinder of `radius` and `bodyHeight`, metres) can stand
  /// on the floor point `floor`: nothing between floor + 5 cm and floor + bodyHeight above it,
  /// nothing within `radius` horizontally between maxStep and bodyHeight above the floor (eight
  /// spokes and a 16-sided rim at four heights), and floor (within +-maxStep) under eight points
  /// of its footprint's rim.
  bool standable(const Vec3f& floor, float radius, float bodyHeight, float maxStep) const;
  /// Whether the robot can travel straight from floor point A to floor point B (metres): along
  /// five lines at lateral offsets -radius..+radius the floor (sampled every 0.1 m) exists and
  /// never changes by more than maxStep between neighbouring samples, nothing lies between
  /// maxStep and bodyHeight above it (sloped rays at four heights following the floor, plus
  /// an upward ray per sample), and both endpoints have `radius` clearance around them.
  bool clearSweep(const Vec3f& floorA, const Vec3f& floorB, float radius, float bodyHeight,
                  float maxStep) const;
  /// Many rays at once (ray streams, coherent flag): hits[i] = closestHit(origins[i], dirs[i],
  /// 0, tfar). For the ray-cast renderer.
  void intersect(const Vec3f* origins, const Vec3f* dirs, size_t count, RayHit* hits,
                 float tfar = 1e30f) const;
  /// One packet of 16 coherent rays (rtcIntersect16), unnormalised: hits.t is the parameter
  /// along each lane's own direction. Thread-safe.
  void intersect16(const RayPacket16& rays, PacketHit16& hits) const;

  const Scene& scene() const;
  std::shared_ptr<const Scene> sharedScene() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace justask::scene
