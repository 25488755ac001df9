// Furniture of the procedural houses: lights.

#include "furnisher.h"

#include <algorithm>
#include <cmath>

#include "random.h"

namespace justask::scene::furniture {

void Furnisher::tableLamp(const Frame& f, float z) {
  auto o = obj("lighting", f);
  o.cyl(0, 0, z, 0.07f, 0.025f, 16, st_.metal);
  o.tube(v3(0, 0, z + 0.02f), v3(0, 0, z + 0.3f), 0.012f, 8, st_.metal);
  o.frustum(0, 0, z + 0.2f, 0.15f, 0.1f, 0.2f, 24, st_.bedding, 0.5f);
}

void Furnisher::deskLamp(const Frame& f, float lx, float ly, float z) {
  auto o = obj("lighting", f);
  o.cyl(lx, ly, z, 0.07f, 0.02f, 16, accent_);
  o.tube(v3(lx, ly, z + 0.02f), v3(lx + 0.05f, ly + 0.05f, z + 0.3f), 0.01f, 8, accent_);
  o.tube(v3(lx + 0.05f, ly + 0.05f, z + 0.3f), v3(lx + 0.1f, ly + 0.18f, z + 0.38f), 0.01f, 8, accent_);
  o.frustum(lx + 0.1f, ly + 0.2f, z + 0.26f, 0.08f, 0.03f, 0.1f, 16, accent_);
}

void Furnisher::floorLamp(const Frame& f) {
  auto o = obj("lighting", f);
  o.cyl(0, 0, 0, 0.15f, 0.03f, 24, st_.metal);
  o.tube(v3(0, 0, 0.03f), v3(0, 0, 1.45f), 0.014f, 10, st_.metal);
  o.frustum(0, 0, 1.3f, 0.22f, 0.15f, 0.3f, 28, st_.bedding, 0.5f);
}

void Furnisher::ceilingLamps(int count) {
  const Rect& in = room_.interior;
  const bool alongX = (in.x1 - in.x0) >= (in.y1 - in.y0);
  const bool pendant = chance24(rng_, 0.5f);
  const float drop = pendant ? std::min(0.6f, std::max(0.15f, H() - 2.1f)) : 0.0f;
  for (int k = 0; k < count; ++k) {
    const float t = (float(k) + 0.5f) / float(count);
    float x = alongX ? in.x0 + (in.x1 - in.x0) * t : (in.x0 + in.x1) * 0.5f;
    float y = alongX ? (in.y0 + in.y1) * 0.5f : in.y0 + (in.y1 - in.y0) * t;
    ceilingLamp(x, y, pendant, drop);
  }
}

void Furnisher::ceilingLamp(float x, float y, bool pendant, float drop) {
  const float r = pendant ? 0.2f : 0.22f;
  const float z1 = H(), z0 = H() - (pendant ? drop + 0.25f : 0.15f);
  for (float dx : {0.0f, 0.3f, -0.3f, 0.6f, -0.6f}) {
    for (float dy : {0.0f, 0.3f, -0.3f}) {
      const Frame f = Frame::quarter(x + dx, y + dy, room_.floorZ, 0);
      const Rect foot = f.foot(0, 0, r, r);
      if (!planner_.fits(foot, z0, z1, Mount::Ceiling)) continue;
      planner_.occupy(foot, z0, z1, Mount::Ceiling);
      auto o = obj("lighting", f);
      o.cyl(0, 0, z1 - 0.02f, 0.06f, 0.02f, 16, st_.paintedWood);
      if (pendant) {
        o.tube(v3(0, 0, z1 - 0.02f), v3(0, 0, z1 - drop), 0.006f, 6, st_.metal);
        o.frustum(0, 0, z1 - drop - 0.22f, r, 0.05f, 0.22f, 28, chance24(rng_, 0.5f) ? st_.metal : accent_);
        o.ellipsoid(0, 0, z1 - drop - 0.22f, 0.05f, 0.05f, 0.06f, 12, 6, st_.lamp);
      } else {
        o.ellipsoid(0, 0, z1 - 0.02f, r, r, 0.12f, 24, 6, st_.lamp, 1.0f, -kPi * 0.5f, 0.0f);
      }
      return;
    }
  }
}

}  // namespace justask::scene::furniture
