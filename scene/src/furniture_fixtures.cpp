// Furniture of the procedural houses: bathroom and kitchen fixtures, appliances and screens.

#include "furnisher.h"

#include <algorithm>
#include <cmath>

#include "random.h"

namespace justask::scene::furniture {

void Furnisher::fireplace(const Slot& s, float w, float d, float h) {
  const Frame& f = s.frame;
  const float hy = d * 0.5f + 0.12f, back = -hy, hx = w * 0.5f;
  auto o = obj("fireplace", f);
  const float pillar = 0.28f, open = h * 0.62f;
  o.box(0, 0, 0, hx, hy, 0.06f, st_.counterTop);                                     // hearth
  for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - pillar * 0.5f - 0.05f), back + d * 0.5f, 0.06f, pillar * 0.5f, d * 0.5f, h - 0.12f, st_.brick);
  o.box(0, back + d * 0.5f, 0.06f + open, hx - 0.05f, d * 0.5f, h - 0.12f - open, st_.brick);
  o.box(0, back + 0.05f, 0.06f, hx - 0.05f - pillar, 0.05f, open, st_.screen);          // firebox back
  o.box(0, back + d * 0.5f, 0.06f, hx - 0.05f - pillar, d * 0.5f - 0.1f, 0.01f, st_.screen);
  o.box(0, back + d * 0.5f + 0.03f, h - 0.06f, hx, d * 0.5f + 0.03f, 0.06f, st_.darkWood);  // mantel
  for (int k = 0; k < 3; ++k) {
    const float z = 0.1f + 0.07f * float(k == 2);
    const float x0 = -0.25f + 0.06f * float(k), y = back + d * 0.5f - 0.05f + 0.06f * float(k == 1);
    o.tube(v3(x0, y, z), v3(x0 + 0.45f, y + 0.04f, z), 0.04f, 12, st_.darkWood);
  }
}

void Furnisher::toilet(const Frame& f) {
  auto o = obj("toilet", f);
  o.ellipsoid(0, 0.02f, 0.2f, 0.16f, 0.22f, 0.2f, 20, 10, st_.ceramic, 1.0f, -kPi * 0.5f, kPi * 0.25f);
  o.ellipsoid(0, 0.02f, 0.12f, 0.12f, 0.16f, 0.12f, 16, 6, st_.ceramic, 1.0f, -kPi * 0.5f, 0.0f);
  o.ellipsoid(0, 0.03f, 0.36f, 0.185f, 0.245f, 0.025f, 20, 6, st_.ceramic);
  o.ellipsoid(0, 0.03f, 0.39f, 0.18f, 0.24f, 0.02f, 20, 6, chance24(rng_, 0.5f) ? st_.ceramic : st_.paintedWood);
  o.box(0, -0.27f, 0.3f, 0.18f, 0.08f, 0.48f, st_.ceramic);
  o.box(0, -0.27f, 0.78f, 0.19f, 0.09f, 0.03f, st_.ceramic);
  o.cyl(0, -0.27f, 0.81f, 0.025f, 0.01f, 16, st_.metal);
}

void Furnisher::faucet(ObjectBuilder& o, float x, float y, float z, float reach) {
  o.cyl(x, y, z, 0.025f, 0.03f, 12, st_.metal);
  o.tube(v3(x, y, z), v3(x, y, z + 0.22f), 0.012f, 10, st_.metal);
  o.tube(v3(x, y, z + 0.22f), v3(x, y + reach, z + 0.22f), 0.012f, 10, st_.metal);
  o.tube(v3(x, y + reach, z + 0.22f), v3(x, y + reach, z + 0.17f), 0.012f, 10, st_.metal);
  o.tube(v3(x + 0.05f, y, z + 0.1f), v3(x + 0.1f, y, z + 0.1f), 0.008f, 8, st_.metal);
}

void Furnisher::vanity(const Slot& s, float hx, float hy) {
  const float h = 0.82f;
  cabinet(s.frame, hx, hy, h, hx > 0.45f ? 2 : 1, chance24(rng_, 0.5f) ? st_.paintedWood : wood_);
  auto o = obj("sink", s.frame);
  o.box(0, 0, h, hx, hy, 0.03f, st_.counterTop);
  o.ellipsoid(0, 0.02f, h + 0.13f, std::min(0.22f, hx - 0.05f), std::min(0.18f, hy - 0.1f), 0.1f, 24, 6, st_.ceramic, 1.0f,
              -kPi * 0.5f, 0.0f);
  o.ellipsoid(0, 0.02f, h + 0.125f, std::min(0.2f, hx - 0.07f), std::min(0.16f, hy - 0.12f), 0.005f, 24, 2, st_.metal);
  faucet(o, 0, -hy + 0.06f, h + 0.03f, 0.12f);
}

void Furnisher::pedestalSink(const Frame& f) {
  auto o = obj("sink", f);
  o.frustum(0, -0.05f, 0, 0.09f, 0.06f, 0.7f, 20, st_.ceramic);
  o.ellipsoid(0, 0.0f, 0.85f, 0.25f, 0.2f, 0.12f, 24, 6, st_.ceramic, 1.0f, -kPi * 0.5f, 0.0f);
  o.ellipsoid(0, 0.0f, 0.845f, 0.22f, 0.17f, 0.005f, 24, 2, st_.metal);
  faucet(o, 0, -0.16f, 0.85f, 0.1f);
}

void Furnisher::bathtub(const Frame& f, float hx, float hy) {
  auto o = obj("bathtub", f);
  const float h = 0.55f, t = 0.07f;
  o.box(0, 0, 0, hx, hy, 0.08f, st_.ceramic);
  for (float sy : {-1.0f, 1.0f}) o.box(0, sy * (hy - t * 0.5f), 0.08f, hx, t * 0.5f, h - 0.08f, st_.ceramic);
  for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - t * 0.5f), 0, 0.08f, t * 0.5f, hy - t, h - 0.08f, st_.ceramic);
  o.ellipsoid(0, 0, h - 0.03f, hx - t, hy - t, h - 0.15f, 32, 6, st_.ceramic, 1.0f, -kPi * 0.5f, 0.0f);  // basin
  o.cyl(-hx + 0.3f, 0, 0.08f, 0.03f, 0.01f, 12, st_.metal);
  o.tube(v3(-hx + t * 0.5f, 0, h), v3(-hx + t * 0.5f, 0, h + 0.15f), 0.015f, 10, st_.metal);
  o.tube(v3(-hx + t * 0.5f, 0, h + 0.15f), v3(-hx + 0.2f, 0, h + 0.15f), 0.015f, 10, st_.metal);
  for (float sy : {-1.0f, 1.0f}) o.tube(v3(-hx + t * 0.5f, sy * 0.08f, h), v3(-hx + t * 0.5f, sy * 0.08f, h + 0.06f), 0.02f, 10, st_.metal);
}

void Furnisher::shower(const Slot& s, float hx, float hy, int cornerSide) {
  auto o = obj("shower", s.frame);
  const float h = std::min(2.0f, H() - 0.1f);
  o.box(0, 0, 0, hx, hy, 0.06f, st_.ceramic);
  o.cyl(0, 0, 0.06f, 0.04f, 0.004f, 16, st_.metal);
  const float in = 0.015f;  // glass and rails stand this far inside the tray's edge
  o.box(0, hy - in, 0.06f, hx - in, 0.006f, h - 0.06f - in, st_.windowGlass);
  o.tube(v3(-hx + in, hy - in, h - in), v3(hx - in, hy - in, h - in), 0.012f, 8, st_.metal);
  for (float sx : {-1.0f, 1.0f}) {
    if ((sx < 0 && cornerSide == -1) || (sx > 0 && cornerSide == 1)) continue;
    o.box(sx * (hx - in), 0, 0.06f, 0.006f, hy - in, h - 0.06f - in, st_.windowGlass);
    o.tube(v3(sx * (hx - in), -hy + in, h - in), v3(sx * (hx - in), hy - in, h - in), 0.012f, 8, st_.metal);
    o.tube(v3(sx * (hx - in), hy - in, 0.06f), v3(sx * (hx - in), hy - in, h - in), 0.012f, 8, st_.metal);
  }
  o.tube(v3(0, -hy + 0.03f, 1.0f), v3(0, -hy + 0.03f, 1.95f), 0.012f, 10, st_.metal);
  o.tube(v3(0, -hy + 0.03f, 1.95f), v3(0, -hy + 0.25f, 1.95f), 0.012f, 10, st_.metal);
  o.cyl(0, -hy + 0.25f, 1.9f, 0.1f, 0.04f, 24, st_.metal);
  o.box(0, -hy + 0.03f, 1.05f, 0.05f, 0.03f, 0.12f, st_.metal);
}

void Furnisher::towelRail(const Frame& f, float w, float zRail) {
  auto o = obj("towel", f);
  const float hx = w * 0.5f;
  o.tube(v3(-hx, 0.0f, zRail), v3(hx, 0.0f, zRail), 0.012f, 8, st_.metal);
  for (float sx : {-1.0f, 1.0f}) o.tube(v3(sx * (hx - 0.02f), -0.055f, zRail), v3(sx * (hx - 0.02f), 0.0f, zRail), 0.01f, 8, st_.metal);
  const float tw = hx - 0.06f, tl = uniform24(rng_, 0.35f, 0.55f);
  o.tube(v3(-tw, 0.0f, zRail), v3(tw, 0.0f, zRail), 0.022f, 10, st_.towel, 0.5f);
  o.box(0, 0.016f, zRail - tl, tw, 0.006f, tl, st_.towel, 0.5f);
  o.box(0, -0.016f, zRail - tl * 0.75f, tw, 0.006f, tl * 0.75f, st_.towel, 0.5f);
}

void Furnisher::towelStack(const Frame& f, float lx, float ly, float z, float hx, float hy) {
  auto o = obj("towel", f);
  const int n = uniformInt(rng_, 2, 4);
  for (int k = 0; k < n; ++k) {
    o.box(lx, ly, z + 0.045f * float(k), hx, hy, 0.04f, k % 2 == 0 ? st_.towel : st_.bedding, 0.5f);
    o.tube(v3(lx - hx, ly + hy, z + 0.045f * float(k) + 0.02f), v3(lx + hx, ly + hy, z + 0.045f * float(k) + 0.02f), 0.02f,
           8, k % 2 == 0 ? st_.towel : st_.bedding, 0.5f);
  }
}

void Furnisher::fridge(const Frame& f, float hx, float hy, float h) {
  auto o = obj("appliances", f);
  const int body = chance24(rng_, 0.5f) ? st_.metal : st_.ceramic;
  o.box(0, -0.025f, 0.02f, hx, hy - 0.025f, h - 0.02f, body);  // front at hy - 0.05
  o.box(0, hy - 0.055f, h * 0.62f, hx - 0.005f, 0.006f, 0.01f, st_.screen);
  for (float z : {h * 0.66f, h * 0.3f}) {
    o.tube(v3(-hx + 0.06f, hy - 0.013f, z), v3(-hx + 0.06f, hy - 0.013f, z + 0.3f), 0.012f, 10, st_.metal);
    for (float dz : {0.02f, 0.28f}) o.tube(v3(-hx + 0.06f, hy - 0.05f, z + dz), v3(-hx + 0.06f, hy - 0.013f, z + dz), 0.008f, 8, st_.metal);
  }
  for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - 0.05f), 0, 0, 0.03f, 0.03f, 0.02f, st_.screen);
}

void Furnisher::washer(const Frame& f, float hx, float hy, float h) {
  auto o = obj("appliances", f);
  o.box(0, 0, 0, hx, hy - 0.02f, h, st_.ceramic);
  o.box(0, hy - 0.05f, h - 0.12f, hx - 0.01f, 0.03f, 0.1f, st_.metal);
  o.tube(v3(0, hy - 0.02f, h * 0.45f), v3(0, hy - 0.005f, h * 0.45f), 0.2f, 32, st_.metal);
  o.tube(v3(0, hy - 0.01f, h * 0.45f), v3(0, hy, h * 0.45f), 0.16f, 32, st_.windowGlass);
  for (int k = 0; k < 3; ++k) o.tube(v3(hx - 0.1f - 0.06f * float(k), hy - 0.02f, h - 0.07f), v3(hx - 0.1f - 0.06f * float(k), hy, h - 0.07f), 0.018f, 12, st_.screen);
}

void Furnisher::tv(const Frame& f, float w, float z0, bool stand) {
  auto o = obj("tv_monitor", f);
  const float h = w * 0.5625f;
  const float zp = stand ? z0 + 0.08f : z0;
  o.box(0, 0, zp, w * 0.5f, 0.025f, h, st_.screen);
  if (stand) {
    o.box(0, 0, z0, 0.18f, 0.1f, 0.015f, st_.screen);
    o.box(0, -0.01f, z0, 0.03f, 0.015f, 0.1f, st_.screen);
  } else {
    o.box(0, -0.045f, zp + h * 0.3f, 0.15f, 0.02f, h * 0.4f, st_.metal);
  }
}

void Furnisher::monitor(const Frame& f, float z, float w) {
  auto o = obj("tv_monitor", f);
  o.box(0, -0.08f, z, 0.12f, 0.09f, 0.015f, st_.screen);
  o.tube(v3(0, -0.1f, z), v3(0, -0.1f, z + 0.15f), 0.015f, 10, st_.metal);
  o.box(0, -0.07f, z + 0.1f, w * 0.5f, 0.015f, w * 0.58f, st_.screen);
}

void Furnisher::keyboard(const Frame& f, float ly, float z) {
  auto o = obj("objects", f);
  o.box(0, ly, z, 0.22f, 0.07f, 0.02f, st_.screen);
  o.box(0.32f, ly, z, 0.035f, 0.055f, 0.025f, st_.screen);
}

}  // namespace justask::scene::furniture
