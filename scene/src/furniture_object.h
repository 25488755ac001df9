#pragma once
// The builder of one furniture item's triangles and SceneObject record.

#include <string>
#include <vector>

#include "furniture_geometry.h"
#include "justask/scene/mesh_builder.h"
#include "justask/scene/scene.h"

namespace justask::scene::furniture {

/// Builds one object's triangles in its local frame and records its SceneObject (the box in
/// the frame's orientation that bounds its vertices). One builder open at a time.
class ObjectBuilder {
 public:
  ObjectBuilder(MeshBuilder& mb, std::vector<SceneObject>& objects, int room, const char* category, const Frame& f);
  ObjectBuilder(const ObjectBuilder&) = delete;
  ObjectBuilder& operator=(const ObjectBuilder&) = delete;
  ~ObjectBuilder() {
    if (!done_) finish();
  }

  /// Box with bottom centre at local (lx, ly, lz), half extents hx, hy, height h, turned by yaw.
  void box(float lx, float ly, float lz, float hx, float hy, float h, int mat, float uv = 1.0f, float yaw = 0);
  /// Upright cylinder, bottom centre at local (lx, ly, lz).
  void cyl(float lx, float ly, float lz, float r, float h, int seg, int mat, float uv = 1.0f);
  /// Closed cylinder of radius r between local points a and b.
  void tube(const Vec3f& a, const Vec3f& b, float r, int seg, int mat, float uv = 1.0f);
  /// Closed truncated cone: radius r0 at local height lz, r1 at lz + h.
  void frustum(float lx, float ly, float lz, float r0, float r1, float h, int seg, int mat, float uv = 1.0f);
  /// Ellipsoid centred at local (lx, ly, lz) with radii (rx, ry, rz), latitudes phi0..phi1.
  void ellipsoid(float lx, float ly, float lz, float rx, float ry, float rz, int seg, int rings, int mat,
                 float uv = 1.0f, float phi0 = -kPi * 0.5f, float phi1 = kPi * 0.5f);
  /// A planar quad given in local coordinates. With uv01 the texture spans it once: (0, 0) at
  /// p0, (1, 0) at p1, (1, 1) at p2, (0, 1) at p3.
  void quad(const Vec3f& p0, const Vec3f& p1, const Vec3f& p2, const Vec3f& p3, int mat, bool uv01 = false,
            float uv = 1.0f);
  /// A two-sided triangle (leaves).
  void leaf(const Vec3f& a, const Vec3f& b, const Vec3f& c, int mat);

  /// Records the SceneObject (once); nothing when no triangles were added.
  void finish();

 private:
  MeshBuilder& mb_;
  std::vector<SceneObject>& objects_;
  Frame f_;
  std::string name_;
  SemanticIds ids_;
  size_t v0_ = 0;
  bool done_ = false;
};

}  // namespace justask::scene::furniture
