#pragma once
// Appends parametric shapes to a Scene with
// their material and semantic ids. Frame: z-up, metres. UVs are in metres / uvScale, so a
// texture tiles once every `uvScale` metres.

#include <memory>
#include <vector>

#include "justask/scene/scene.h"

namespace justask::scene {

class MeshBuilder {
 public:
  explicit MeshBuilder(Scene& scene) : s_(scene) {}

  /// Adds a texture / material; returns its index.
  int addTexture(std::shared_ptr<const Texture> t) {
    s_.textures.push_back(std::move(t));
    return int(s_.textures.size()) - 1;
  }
  int addMaterial(Material m) {
    s_.materials.push_back(std::move(m));
    return int(s_.materials.size()) - 1;
  }

  /// A planar quad p0 p1 p2 p3 (counter-clockwise seen from the side it faces).
  void addQuad(const Vec3f& p0, const Vec3f& p1, const Vec3f& p2, const Vec3f& p3, int material,
               const SemanticIds& sem, float uvScale = 1.0f);
  /// A box with centre (cx, cy) and bottom at z0, half extents (hx, hy), height h, rotated by
  /// `yaw` radians about z. Six faces, outward normals.
  void addBox(float cx, float cy, float z0, float hx, float hy, float h, float yaw, int material,
              const SemanticIds& sem, float uvScale = 1.0f);
  /// An upright cylinder (with caps) of `segments` sides.
  void addCylinder(float cx, float cy, float z0, float radius, float h, int segments, int material,
                   const SemanticIds& sem, float uvScale = 1.0f);
  /// A single triangle.
  void addTriangle(const Vec3f& a, const Vec3f& b, const Vec3f& c, int material, const SemanticIds& sem,
                   float uvScale = 1.0f);

  Scene& scene() { return s_; }
  size_t triangles() const { return s_.indices.size() / 3; }

 private:
  Scene& s_;
};

}  // namespace justask::scene
