// Furniture of the procedural houses: small objects, plants, pictures, mirrors, curtains and coat hooks.

#include "furnisher.h"

#include <algorithm>
#include <cmath>

#include "random.h"

namespace justask::scene::furniture {

void Furnisher::vase(const Frame& f, float lx, float ly, float z) {
  auto o = obj("objects", f);
  const float r = uniform24(rng_, 0.05f, 0.09f), h = uniform24(rng_, 0.15f, 0.35f);
  const int m = accent();
  o.frustum(lx, ly, z, r * 0.7f, r, h * 0.6f, 20, m);
  o.frustum(lx, ly, z + h * 0.6f, r, r * 0.45f, h * 0.4f, 20, m);
}

void Furnisher::tableSettings(const Frame& f, const std::vector<std::array<float, 4>>& places, float z) {
  auto o = obj("objects", f);
  for (const auto& [x, y, dx, dy] : places) {
    o.cyl(x, y, z, 0.12f, 0.012f, 32, st_.ceramic);
    o.cyl(x, y, z + 0.012f, 0.085f, 0.004f, 32, st_.ceramic);
    // Sideways (to the diner's right) is (dy, -dx)... either side is fine for a glass.
    o.frustum(x + 0.15f * dx + 0.11f * dy, y + 0.15f * dy - 0.11f * dx, z, 0.028f, 0.035f, 0.12f, 20, st_.windowGlass);
    const float yaw = std::atan2(dy, dx) - kPi * 0.5f;
    for (float side : {-1.0f, 1.0f}) {
      o.box(x + side * 0.15f * dy, y - side * 0.15f * dx, z, 0.008f, 0.085f, 0.004f, st_.metal, 1.0f, yaw);
    }
  }
}

void Furnisher::fruitBowl(const Frame& f, float lx, float ly, float z) {
  auto o = obj("objects", f);
  const float r = uniform24(rng_, 0.12f, 0.16f);
  o.ellipsoid(lx, ly, z + 0.08f, r, r, 0.08f, 28, 6, chance24(rng_, 0.5f) ? st_.ceramic : st_.lightWood, 1.0f,
              -kPi * 0.5f, 0.0f);
  const int n = uniformInt(rng_, 3, 6);
  for (int k = 0; k < n; ++k) {
    const float a = 2.0f * kPi * float(k) / float(n), fr = uniform24(rng_, 0.035f, 0.045f);
    o.ellipsoid(lx + (r - fr - 0.02f) * 0.6f * std::cos(a), ly + (r - fr - 0.02f) * 0.6f * std::sin(a),
                z + 0.06f + fr * 0.5f + 0.015f * float(k % 2), fr, fr, fr, 16, 8, accent());
  }
}

void Furnisher::bottles(const Frame& f, float lx, float ly, float z, int n) {
  auto o = obj("objects", f);
  for (int k = 0; k < n; ++k) {
    const float x = lx + 0.07f * float(k), r = uniform24(rng_, 0.02f, 0.035f), h = uniform24(rng_, 0.1f, 0.2f);
    const int m = accent();
    o.cyl(x, ly, z, r, h, 16, m);
    o.frustum(x, ly, z + h, r, r * 0.4f, 0.03f, 16, m);
    o.cyl(x, ly, z + h + 0.03f, r * 0.45f, 0.02f, 12, st_.ceramic);
  }
}

void Furnisher::pots(const Frame& f, float z) {
  auto o = obj("objects", f);
  for (int k = 0; k < uniformInt(rng_, 1, 2); ++k) {
    const float x = k == 0 ? -0.13f : 0.13f, y = k == 0 ? -0.12f : 0.12f, r = uniform24(rng_, 0.08f, 0.1f), h = uniform24(rng_, 0.08f, 0.14f);
    o.cyl(x, y, z, r, h, 32, st_.metal);
    o.ellipsoid(x, y, z + h, r * 1.02f, r * 1.02f, 0.025f, 32, 4, st_.metal, 1.0f, 0.0f, kPi * 0.5f);
    o.tube(v3(x + r, y, z + h - 0.02f), v3(std::min(0.29f, x + r + 0.08f), y, z + h - 0.02f), 0.01f, 12, st_.screen);
  }
}

void Furnisher::bookStack(const Frame& f, float lx, float ly, float z) {
  auto o = obj("objects", f);
  const int n = uniformInt(rng_, 2, 4);
  float zz = z;
  for (int k = 0; k < n; ++k) {
    const float t = uniform24(rng_, 0.02f, 0.045f);
    o.box(lx + uniform24(rng_, -0.02f, 0.02f), ly, zz, uniform24(rng_, 0.1f, 0.14f), uniform24(rng_, 0.07f, 0.1f), t, accent(), 1.0f,
          uniform24(rng_, -0.3f, 0.3f));
    zz += t;
  }
}

void Furnisher::basket(const Frame& f, float lx, float ly, float z, float r, float h) {
  auto o = obj("objects", f);
  o.frustum(lx, ly, z, r * 0.85f, r, h, 24, chance24(rng_, 0.5f) ? st_.lightWood : accent());
  o.ellipsoid(lx, ly, z + h, r * 0.9f, r * 0.9f, 0.05f, 16, 4, st_.bedding, 0.5f, 0.0f, kPi * 0.5f);
}

void Furnisher::storageBoxes(const Frame& f, float lx, float ly, float z, float hx, float hy, int n, float maxH) {
  auto o = obj("objects", f);
  const float w = 2.0f * hx / float(n);
  for (int k = 0; k < n; ++k) {
    const float bh = std::min(maxH, uniform24(rng_, 0.15f, 0.28f));
    o.box(lx - hx + w * (float(k) + 0.5f), ly, z, w * 0.5f - 0.02f, hy, bh, accent(), 0.5f);
  }
}

void Furnisher::plant(const Frame& f, float lz, float height, float radius) {
  auto o = obj("plant", f);
  const float potR = std::min(radius * 0.6f, uniform24(rng_, 0.1f, 0.2f) * std::min(1.0f, height)), potH = potR * uniform24(rng_, 1.0f, 1.6f);
  o.frustum(0, 0, lz, potR * 0.75f, potR, potH, 24, st_.pot);
  o.cyl(0, 0, lz + potH, potR * 0.92f, 0.01f, 20, st_.soil);
  const float top = lz + height;
  if (chance24(rng_, 0.5f)) {  // bushy: foliage clusters on stems
    const int clusters = uniformInt(rng_, 4, 8);
    for (int k = 0; k < clusters; ++k) {
      const float a = 2.0f * kPi * float(k) / float(clusters) + uniform24(rng_, -0.3f, 0.3f);
      const float rr = uniform24(rng_, 0.0f, radius * 0.55f), cz = uniform24(rng_, lz + potH + (top - lz - potH) * 0.45f, top - radius * 0.3f);
      const float cr = std::min(radius * 0.45f, (top - lz) * 0.3f);
      const float x = rr * std::cos(a), y = rr * std::sin(a);
      o.tube(v3(0, 0, lz + potH), v3(x, y, cz), 0.008f, 6, st_.soil);
      o.ellipsoid(x, y, cz, cr, cr, cr * 0.85f, 14, 8, st_.plant);
    }
  } else {  // leafy: long leaves from the pot
    const int leaves = uniformInt(rng_, 24, 48);
    for (int k = 0; k < leaves; ++k) {
      const float a = 2.0f * kPi * float(k) * 0.618034f * 2.0f;
      const float len = uniform24(rng_, 0.5f, 1.0f) * (top - lz - potH), lean = uniform24(rng_, 0.2f, 0.9f);
      const float reach = std::min(radius, len * std::sin(lean));
      const float ca = std::cos(a), sa = std::sin(a);
      const Vec3f base = v3(0.02f * ca, 0.02f * sa, lz + potH);
      const Vec3f tip = v3(reach * ca, reach * sa, lz + potH + len * std::cos(lean));
      const Vec3f mid = v3(reach * 0.55f * ca, reach * 0.55f * sa, lz + potH + len * std::cos(lean) * 0.7f);
      const float wd = uniform24(rng_, 0.03f, 0.07f);
      const Vec3f side = v3(-sa * wd, ca * wd, 0);
      o.leaf(base, mid + side, tip, st_.plant);
      o.leaf(base, tip, mid - side, st_.plant);
    }
  }
}

void Furnisher::floorPlant() {
  const float h = uniform24(rng_, 0.6f, 1.5f), r = uniform24(rng_, 0.22f, 0.38f);
  if (auto s = placeSimple(r, r, h, Mount::Low, WallSpec::Corner, 0, 0.05f)) plant(s->frame, 0, h, r);
}

void Furnisher::framed(const Frame& f, float hy, float z0, float w, float h, int canvas, int frameMat, const char* category) {
  auto o = obj(category, f);
  const float ft = std::min(0.05f, std::min(w, h) * 0.08f), hx = w * 0.5f;
  o.box(0, 0, z0 + h - ft, hx, hy, ft, frameMat);
  o.box(0, 0, z0, hx, hy, ft, frameMat);
  for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - ft * 0.5f), 0, z0 + ft, ft * 0.5f, hy, h - 2 * ft, frameMat);
  o.box(0, -hy + 0.004f, z0 + ft, hx - ft, 0.004f, h - 2 * ft, frameMat);
  const float y = -hy + 0.0095f, a = hx - ft, zb = z0 + ft, zt = z0 + h - ft;
  o.quad(v3(a, y, zb), v3(-a, y, zb), v3(-a, y, zt), v3(a, y, zt), canvas, true);
}

void Furnisher::picture(float zCenter) {
  if (st_.pictures.empty()) return;
  const float w = uniform24(rng_, 0.4f, 1.1f), h = std::min(w * uniform24(rng_, 0.6f, 1.3f), 0.9f);
  const float zc = zCenter > 0 ? zCenter : uniform24(rng_, 1.45f, 1.65f);
  const float z0 = std::max(0.9f, std::min(zc - h * 0.5f, H() - 0.25f - h));
  WallSpec s;
  s.hx = w * 0.5f;
  s.hy = 0.02f;
  s.gap = 0.002f;
  s.z0 = z0;
  s.z1 = z0 + h;
  s.mount = Mount::Wall;
  s.pref = WallSpec::Any;
  if (auto slot = place(s)) {
    const int frameMat = chance24(rng_, 0.5f) ? st_.darkWood : (chance24(rng_, 0.5f) ? st_.metal : st_.paintedWood);
    framed(slot->frame, 0.02f, z0, w, h, pickOne(rng_, st_.pictures), frameMat, "picture");
  }
}

void Furnisher::pictureAbove(const Slot& below, float z0, float maxW) {
  if (st_.pictures.empty() || H() - z0 < 0.5f) return;
  const float w = std::min(maxW, uniform24(rng_, 0.5f, 1.2f)), h = std::min(uniform24(rng_, 0.35f, 0.8f), H() - z0 - 0.2f);
  WallSpec s;
  s.hx = w * 0.5f;
  s.hy = 0.02f;
  s.gap = 0.002f;
  s.z0 = z0;
  s.z1 = z0 + h;
  s.mount = Mount::Wall;
  s.pref = WallSpec::Near;
  s.nearT = below.t;
  s.wall = below.wall;
  if (auto slot = place(s); slot && std::abs(slot->t - below.t) < 0.3f) {
    framed(slot->frame, 0.02f, z0, w, h, pickOne(rng_, st_.pictures), chance24(rng_, 0.5f) ? st_.darkWood : st_.metal,
           "picture");
  }
}

void Furnisher::mirrorAbove(const Slot& below, float z0, float w, float h) {
  WallSpec s;
  s.hx = w * 0.5f;
  s.hy = 0.02f;
  s.gap = 0.002f;
  s.z0 = z0;
  s.z1 = std::min(z0 + h, H() - 0.05f);
  s.mount = Mount::Wall;
  s.pref = WallSpec::Near;
  s.nearT = below.t;
  s.wall = below.wall;
  if (auto slot = place(s); slot && std::abs(slot->t - below.t) < 0.25f) {
    framed(slot->frame, 0.02f, z0, w, s.z1 - z0, st_.mirror, chance24(rng_, 0.5f) ? st_.metal : wood_, "mirror");
  }
}

void Furnisher::mirrorOnWall(float z0, float w, float h) {
  WallSpec s;
  s.hx = w * 0.5f;
  s.hy = 0.02f;
  s.gap = 0.002f;
  s.z0 = z0;
  s.z1 = std::min(z0 + h, H() - 0.05f);
  s.mount = Mount::Wall;
  if (auto slot = place(s)) framed(slot->frame, 0.02f, z0, w, s.z1 - z0, st_.mirror, st_.metal, "mirror");
}

void Furnisher::wallClock() {
  const float r = uniform24(rng_, 0.13f, 0.2f), zc = std::min(H() - r - 0.1f, uniform24(rng_, 1.8f, 2.0f));
  if (zc - r < 1.4f) return;
  WallSpec s;
  s.hx = r;
  s.hy = 0.025f;
  s.z0 = zc - r;
  s.z1 = zc + r;
  s.gap = 0.002f;
  s.mount = Mount::Wall;
  auto slot = place(s);
  if (!slot) return;
  auto o = obj("objects", slot->frame);
  o.tube(v3(0, -0.025f, zc), v3(0, 0.015f, zc), r, 48, chance24(rng_, 0.5f) ? st_.metal : wood_);
  o.tube(v3(0, 0.015f, zc), v3(0, 0.018f, zc), r * 0.9f, 48, st_.ceramic);
  for (int k = 0; k < 12; ++k) {
    const float a = 2.0f * kPi * float(k) / 12.0f;
    o.box(r * 0.78f * std::cos(a), 0.019f, zc + r * 0.78f * std::sin(a) - 0.006f, 0.004f, 0.002f, 0.012f, st_.screen);
  }
  o.box(0, 0.022f, zc, 0.004f, 0.002f, r * 0.55f, st_.screen, 1.0f, 0);
  o.box(r * 0.2f, 0.024f, zc - 0.004f, r * 0.2f, 0.002f, 0.008f, st_.screen);
}

void Furnisher::curtains() {
  for (const auto& op : planner_.openings()) {
    if (op.door) continue;
    const float len = planner_.wallLength(op.wall);
    const float z1 = H() - 0.05f;
    const int mat = fabric();
    const float pw = 0.28f;
    const float ta = std::max(pw * 0.5f + 0.01f, op.a - pw * 0.5f + 0.08f);
    const float tb = std::min(len - pw * 0.5f - 0.01f, op.b + pw * 0.5f - 0.08f);
    const Frame fa = planner_.wallFrame(op.wall, ta, 0.05f, 0.03f), fb = planner_.wallFrame(op.wall, tb, 0.05f, 0.03f);
    const Rect a = fa.foot(0, 0, pw * 0.5f, 0.05f), b = fb.foot(0, 0, pw * 0.5f, 0.05f);
    if (!planner_.fits(a, 0, z1, Mount::Ceiling) || !planner_.fits(b, 0, z1, Mount::Ceiling)) continue;
    if (!planner_.fits(a, 0, z1, Mount::Low) || !planner_.fits(b, 0, z1, Mount::Low)) continue;
    const Rect whole{std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
    bool clear = true;
    for (const auto& k : room_.keepClear) clear = clear && !overlap(whole, k);
    if (!clear) continue;
    planner_.occupy(a, 0, z1, Mount::Low);
    planner_.occupy(b, 0, z1, Mount::Low);
    // Both panels and the rod in the frame of the first panel.
    auto o = obj("curtain", fa);
    const float span = tb - ta;
    for (float base : {0.0f, span}) {
      for (int k = 0; k < 5; ++k) {
        const float x = base - pw * 0.5f + 0.03f + 0.055f * float(k);
        o.tube(v3(x, (k % 2 == 0) ? 0.01f : -0.01f, 0.02f), v3(x, (k % 2 == 0) ? 0.01f : -0.01f, z1 - 0.06f), 0.03f, 10, mat, 0.5f);
      }
    }
    o.tube(v3(-pw * 0.5f, 0.0f, z1 - 0.04f), v3(span + pw * 0.5f, 0.0f, z1 - 0.04f), 0.012f, 8, st_.metal);
  }
}

void Furnisher::coatHooks() {
  const float w = uniform24(rng_, 0.6f, 1.0f);
  if (H() < 2.1f) return;
  WallSpec s;
  s.hx = w * 0.5f;
  s.hy = 0.15f;
  s.z0 = 0.75f;
  s.z1 = 1.8f;
  s.gap = 0.002f;
  s.mount = Mount::Wall;
  auto slot = place(s);
  if (!slot) return;
  const Frame& f = slot->frame;
  const int hooks = std::max(2, int(w / 0.2f));
  {
    auto o = obj("furniture", f);
    o.box(0, -0.13f, 1.6f, w * 0.5f, 0.015f, 0.12f, wood_);
    for (int k = 0; k < hooks; ++k) {
      const float x = -w * 0.5f + w * (float(k) + 0.5f) / float(hooks);
      o.tube(v3(x, -0.12f, 1.65f), v3(x, -0.04f, 1.69f), 0.008f, 8, st_.metal);
    }
  }
  auto o = obj("clothes", f);
  for (int k = 0; k < hooks; ++k) {
    if (!chance24(rng_, 0.7f)) continue;
    const float x = -w * 0.5f + w * (float(k) + 0.5f) / float(hooks);
    const float len = uniform24(rng_, 0.6f, 0.85f);
    o.ellipsoid(x, -0.04f, 1.66f - len * 0.5f, 0.09f, 0.07f, len * 0.5f, 12, 8, accent(), 0.5f);
  }
}

}  // namespace justask::scene::furniture
