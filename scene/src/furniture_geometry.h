#pragma once
// Geometry helpers of the furniture code: floor rectangles, small vector maths and the local
// frame every item is built in.

#include <cmath>

#include "furniture.h"
#include "justask/scene/scene.h"

namespace justask::scene::furniture {

constexpr float kPi = 3.14159265358979f;
/// Fewest sides of a round part (cylinders, tubes, cones, ellipsoids).
constexpr int kMinRound = 20;

inline bool overlap(const Rect& a, const Rect& b, float margin = 0) {
  return a.x0 < b.x1 + margin && b.x0 < a.x1 + margin && a.y0 < b.y1 + margin && b.y0 < a.y1 + margin;
}
inline Rect inflate(const Rect& r, float m) { return {r.x0 - m, r.y0 - m, r.x1 + m, r.y1 + m}; }
inline bool inside(const Rect& inner, const Rect& outer, float eps = 1e-4f) {
  return inner.x0 >= outer.x0 - eps && inner.y0 >= outer.y0 - eps && inner.x1 <= outer.x1 + eps &&
         inner.y1 <= outer.y1 + eps;
}
inline Vec3f v3(float x, float y, float z) { return {x, y, z}; }

/// A local frame on the floor: origin (x, y, z), rotated by `yaw` about z. Local +y is the
/// object's front (away from the wall it stands against), local +x runs along that wall.
struct Frame {
  float x = 0, y = 0, z = 0, yaw = 0, c = 1, s = 0;
  static Frame quarter(float x, float y, float z, int q) {
    static const float kC[4] = {1, 0, -1, 0}, kS[4] = {0, 1, 0, -1};
    const int k = ((q % 4) + 4) % 4;
    return {x, y, z, float(k) * kPi * 0.5f, kC[k], kS[k]};
  }
  Vec3f at(float lx, float ly, float lz) const { return {x + c * lx - s * ly, y + s * lx + c * ly, z + lz}; }
  Vec3f at(const Vec3f& p) const { return at(p.x(), p.y(), p.z()); }
  /// Same orientation, origin moved by local (lx, ly).
  Frame shifted(float lx, float ly) const {
    Frame f = *this;
    const Vec3f p = at(lx, ly, 0);
    f.x = p.x();
    f.y = p.y();
    return f;
  }
  /// Axis-aligned world rect of the local rect centred at (lx, ly) with half extents (hx, hy).
  Rect foot(float lx, float ly, float hx, float hy) const {
    const Vec3f p = at(lx, ly, 0);
    const float ex = std::abs(c) * hx + std::abs(s) * hy, ey = std::abs(s) * hx + std::abs(c) * hy;
    return {p.x() - ex, p.y() - ey, p.x() + ex, p.y() + ey};
  }
};

inline Vec3f normalize(const Vec3f& v) {
  const float l = length3(v);
  return l > 0 ? Vec3f(v * (1.0f / l)) : Vec3f{0, 0, 1};
}

}  // namespace justask::scene::furniture
