#include "justask/scene/mesh_builder.h"

#include <cmath>

namespace justask::scene {

namespace {

// Planar UV projection along the dominant axis of the normal, in metres / scale.
Vec2f planarUv(const Vec3f& p, const Vec3f& n, float scale) {
  const float ax = std::abs(n.x()), ay = std::abs(n.y()), az = std::abs(n.z());
  if (az >= ax && az >= ay) return {p.x() / scale, p.y() / scale};
  if (ax >= ay) return {p.y() / scale, p.z() / scale};
  return {p.x() / scale, p.z() / scale};
}

}  // namespace

void MeshBuilder::addTriangle(const Vec3f& a, const Vec3f& b, const Vec3f& c, int material,
                              const SemanticIds& sem, float uvScale) {
  const Vec3f n = normalizedOr((b - a).cross(c - a), Vec3f{0, 0, 1});
  const uint32_t base = uint32_t(s_.positions.size());
  for (const Vec3f* p : {&a, &b, &c}) {
    s_.positions.push_back(*p);
    s_.normals.push_back(n);
    s_.uvs.push_back(planarUv(*p, n, uvScale));
  }
  s_.indices.insert(s_.indices.end(), {base, base + 1, base + 2});
  s_.triangleMaterial.push_back(material);
  s_.triangleSemantics.push_back(sem);
}

void MeshBuilder::addQuad(const Vec3f& p0, const Vec3f& p1, const Vec3f& p2, const Vec3f& p3, int material,
                          const SemanticIds& sem, float uvScale) {
  const Vec3f n = normalizedOr((p1 - p0).cross(p2 - p0), Vec3f{0, 0, 1});
  const uint32_t base = uint32_t(s_.positions.size());
  for (const Vec3f* p : {&p0, &p1, &p2, &p3}) {
    s_.positions.push_back(*p);
    s_.normals.push_back(n);
    s_.uvs.push_back(planarUv(*p, n, uvScale));
  }
  s_.indices.insert(s_.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  for (int k = 0; k < 2; ++k) {
    s_.triangleMaterial.push_back(material);
    s_.triangleSemantics.push_back(sem);
  }
}

void MeshBuilder::addBox(float cx, float cy, float z0, float hx, float hy, float h, float yaw, int material,
                         const SemanticIds& sem, float uvScale) {
  const float c = std::cos(yaw), s = std::sin(yaw);
  auto at = [&](float lx, float ly, float z) { return Vec3f{cx + c * lx - s * ly, cy + s * lx + c * ly, z}; };
  const float z1 = z0 + h;
  const Vec3f b0 = at(-hx, -hy, z0), b1 = at(hx, -hy, z0), b2 = at(hx, hy, z0), b3 = at(-hx, hy, z0);
  const Vec3f t0 = at(-hx, -hy, z1), t1 = at(hx, -hy, z1), t2 = at(hx, hy, z1), t3 = at(-hx, hy, z1);
  addQuad(t0, t1, t2, t3, material, sem, uvScale);  // top
  addQuad(b3, b2, b1, b0, material, sem, uvScale);  // bottom
  addQuad(b0, b1, t1, t0, material, sem, uvScale);  // -y side
  addQuad(b1, b2, t2, t1, material, sem, uvScale);  // +x side
  addQuad(b2, b3, t3, t2, material, sem, uvScale);  // +y side
  addQuad(b3, b0, t0, t3, material, sem, uvScale);  // -x side
}

void MeshBuilder::addCylinder(float cx, float cy, float z0, float radius, float h, int segments, int material,
                              const SemanticIds& sem, float uvScale) {
  const float z1 = z0 + h;
  const float step = 2.0f * 3.14159265f / float(segments);
  for (int i = 0; i < segments; ++i) {
    const float a0 = step * float(i), a1 = step * float(i + 1);
    const Vec3f p0{cx + radius * std::cos(a0), cy + radius * std::sin(a0), z0};
    const Vec3f p1{cx + radius * std::cos(a1), cy + radius * std::sin(a1), z0};
    const Vec3f q0{p0.x(), p0.y(), z1}, q1{p1.x(), p1.y(), z1};
    addQuad(p0, p1, q1, q0, material, sem, uvScale);
    addTriangle(Vec3f{cx, cy, z1}, q0, q1, material, sem, uvScale);
    addTriangle(Vec3f{cx, cy, z0}, p1, p0, material, sem, uvScale);
  }
}

}  // namespace justask::scene
