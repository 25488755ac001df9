#pragma once
// The scene's geometric types: Eigen's fixed-size float vectors. Points and directions are in
// the world frame (z-up, metres, docs/CONVENTIONS.md) unless a declaration says otherwise;
// colours use the same 3-vector (linear RGB in [0, 1]).
//
// Eigen leaves a default-constructed vector uninitialised: write Vec3f::Zero() where a zero
// is meant. Vec2f / Vec3f are not vectorised types (8 and 12 bytes, 4-byte aligned), so a
// std::vector<Vec3f> is a tightly packed float array, as Embree and OpenGL read it.

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace justask::scene {

using Vec2f = Eigen::Vector2f;  ///< a floor point (x, y), metres, or a texture coordinate (u, v)
using Vec3f = Eigen::Vector3f;  ///< a point or direction, world frame, metres; or a linear RGB colour

static_assert(sizeof(Vec2f) == 2 * sizeof(float) && alignof(Vec2f) == alignof(float),
              "Vec2f must pack as two floats");
static_assert(sizeof(Vec3f) == 3 * sizeof(float) && alignof(Vec3f) == alignof(float),
              "Vec3f must pack as three floats (vertex arrays handed to Embree / OpenGL)");

/// a . b summed left to right, (ax bx + ay by) + az bz. Eigen's dot() sums a float 3-vector
/// as ax bx + (ay by + az bz), which moves the last bit of the pinned outputs (meshes,
/// renders); float code that must keep those bytes uses this.
inline float dot3(const Vec3f& a, const Vec3f& b) { return a.x() * b.x() + a.y() * b.y() + a.z() * b.z(); }
/// |v| = sqrt(dot3(v, v)) (same order as dot3).
inline float length3(const Vec3f& v) { return std::sqrt(dot3(v, v)); }
/// v / |v| (each component divided, as the pinned outputs were made); `fallback` when |v| = 0.
inline Vec3f normalizedOr(const Vec3f& v, const Vec3f& fallback) {
  const float l = length3(v);
  return l > 0 ? Vec3f{v.x() / l, v.y() / l, v.z() / l} : fallback;
}

}  // namespace justask::scene
