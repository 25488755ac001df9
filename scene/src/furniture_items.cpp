// Furniture of the procedural houses: beds, seating, tables and storage.

#include "furnisher.h"

#include <algorithm>
#include <cmath>

#include "random.h"

namespace justask::scene::furniture {

void Furnisher::pillow(const Frame& f, float lx, float ly, float lz, float rx, float ry, float rz, int mat) {
  auto o = obj("cushion", f);
  o.ellipsoid(lx, ly, lz, rx, ry, rz, 16, 8, mat, 0.5f);
}

void Furnisher::bed(const Slot& s, float w, float l, bool nightstands) {
  const Frame& f = s.frame;
  const float hy = l * 0.5f + 0.04f, head = -hy;
  const float hb = uniform24(rng_, 0.9f, 1.2f);
  const bool upholstered = chance24(rng_, 0.4f);
  const int quilt = fabric();
  {
    auto o = obj("bed", f);
    o.box(0, head + 0.04f, 0, w * 0.5f + 0.03f, 0.04f, hb, upholstered ? fabric_ : wood_, upholstered ? 0.5f : 1.0f);
    o.box(0, 0.04f, 0.12f, w * 0.5f, l * 0.5f, 0.2f, wood_);
    for (float sx : {-1.0f, 1.0f}) {
      for (float sy : {-1.0f, 1.0f}) o.cyl(sx * (w * 0.5f - 0.05f), 0.04f + sy * (l * 0.5f - 0.05f), 0, 0.03f, 0.12f, 12, wood_);
    }
    o.box(0, 0.04f, 0.32f, w * 0.5f - 0.02f, l * 0.5f - 0.02f, 0.22f, st_.bedding, 0.5f);
    const float qy = 0.04f + l * 0.15f, qh = l * 0.35f;
    o.box(0, qy, 0.5f, w * 0.5f + 0.01f, qh, 0.06f, quilt, 0.5f);
    for (float sx : {-1.0f, 1.0f}) o.box(sx * (w * 0.5f + 0.01f), qy, 0.3f, 0.01f, qh, 0.26f, quilt, 0.5f);
    o.box(0, hy - 0.01f, 0.3f, w * 0.5f + 0.02f, 0.01f, 0.26f, quilt, 0.5f);
  }
  const int pillows = w > 1.2f ? 2 : 1;
  for (int k = 0; k < pillows; ++k) {
    const float px = pillows == 1 ? 0 : (k == 0 ? -w * 0.25f : w * 0.25f);
    const float rx = pillows == 1 ? w * 0.5f - 0.15f : w * 0.25f - 0.06f;
    pillow(f, px, head + 0.33f, 0.6f, rx, 0.17f, 0.07f, st_.bedding);
  }
  if (chance24(rng_, 0.5f)) pillow(f, 0, head + 0.5f, 0.64f, 0.2f, 0.08f, 0.17f, fabric());
  if (chance24(rng_, 0.3f)) {  // folded clothes at the foot
    auto o = obj("clothes", f);
    const int n = uniformInt(rng_, 1, 3);
    for (int k = 0; k < n; ++k) o.box(uniform24(rng_, -0.2f, 0.2f), hy - 0.35f, 0.56f + 0.04f * float(k), 0.18f, 0.14f, 0.04f, accent(), 0.5f);
  }
  if (nightstands) {
    const int count = w > 1.2f ? 2 : 1;
    const int side = chance24(rng_, 0.5f) ? 1 : -1;
    for (int k = 0; k < count; ++k) {
      const float sx = count == 2 ? (k == 0 ? -1.0f : 1.0f) : float(side);
      const Frame nf = f.shifted(sx * (w * 0.5f + 0.05f + 0.23f), head + 0.2f);
      chest(nf, 0.22f, 0.2f, 0.55f, 2, 1, wood_);
      if (chance24(rng_, 0.8f)) tableLamp(nf, 0.55f);
      if (chance24(rng_, 0.5f)) bookStack(nf, 0.0f, 0.08f, 0.55f);
    }
  }
}

void Furnisher::chest(const Frame& f, float hx, float hy, float h, int rows, int cols, int mat, const char* category) {
  auto o = obj(category, f);
  o.box(0, -0.02f, 0.06f, hx, hy - 0.02f, h - 0.06f, mat);  // body: back at -hy, front at hy - 0.04
  for (float sx : {-1.0f, 1.0f}) {
    for (float sy : {-1.0f, 1.0f}) o.box(sx * (hx - 0.03f), -0.02f + sy * (hy - 0.06f), 0, 0.02f, 0.02f, 0.06f, mat);
  }
  const float dh = (h - 0.1f) / float(rows), dw = 2.0f * hx / float(cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const float x = -hx + dw * (float(c) + 0.5f), z = 0.08f + dh * float(r);
      o.box(x, hy - 0.03f, z, dw * 0.5f - 0.01f, 0.01f, dh - 0.02f, mat);
      o.tube(v3(x, hy - 0.02f, z + dh * 0.5f), v3(x, hy, z + dh * 0.5f), 0.012f, 10, st_.metal);
    }
  }
}

void Furnisher::cabinet(const Frame& f, float hx, float hy, float h, int doors, int mat, float z0, bool plinth) {
  auto o = obj("cabinet", f);
  const float pz = plinth ? 0.08f : 0.0f;
  // Body from the back (-hy) to hy - 0.055, doors to hy - 0.035, handles to hy.
  if (plinth) o.box(0, -0.05f, z0, hx - 0.02f, hy - 0.07f, pz, mat);
  o.box(0, -0.0275f, z0 + pz, hx, hy - 0.0275f, h - pz, mat);
  const float dw = 2.0f * hx / float(doors);
  for (int d = 0; d < doors; ++d) {
    const float x = -hx + dw * (float(d) + 0.5f);
    o.box(x, hy - 0.045f, z0 + pz + 0.02f, dw * 0.5f - 0.008f, 0.01f, h - pz - 0.04f, mat);
    const float hxSide = (d % 2 == 0) ? dw * 0.5f - 0.05f : -(dw * 0.5f - 0.05f);
    const float hz = z0 + (z0 > 0.5f ? pz + 0.12f : h - 0.18f);
    o.tube(v3(x + hxSide, hy - 0.01f, hz), v3(x + hxSide, hy - 0.01f, hz + 0.12f), 0.01f, 8, st_.metal);
    o.tube(v3(x + hxSide, hy - 0.035f, hz + 0.01f), v3(x + hxSide, hy - 0.01f, hz + 0.01f), 0.008f, 6, st_.metal);
    o.tube(v3(x + hxSide, hy - 0.035f, hz + 0.11f), v3(x + hxSide, hy - 0.01f, hz + 0.11f), 0.008f, 6, st_.metal);
  }
}

void Furnisher::chair(const Frame& f, int mat, bool cushion, float seatH) {
  auto o = obj("chair", f);
  const float hx = 0.22f, hy = 0.23f;
  for (float sx : {-1.0f, 1.0f}) {
    for (float sy : {-1.0f, 1.0f}) {  // turned legs
      const float lx = sx * (hx - 0.03f), ly = sy * (hy - 0.03f), lh = seatH - 0.04f;
      o.frustum(lx, ly, 0, 0.014f, 0.02f, lh * 0.6f, 16, mat);
      o.cyl(lx, ly, lh * 0.6f, 0.024f, lh * 0.1f, 16, mat);
      o.frustum(lx, ly, lh * 0.7f, 0.018f, 0.02f, lh * 0.3f, 16, mat);
    }
    o.tube(v3(sx * (hx - 0.03f), -hy + 0.03f, seatH), v3(sx * (hx - 0.03f), -hy + 0.01f, seatH + 0.45f), 0.018f, 10, mat);
  }
  o.box(0, 0, seatH - 0.04f, hx, hy, 0.04f, mat);
  if (cushion) o.box(0, 0.01f, seatH, hx - 0.02f, hy - 0.03f, 0.04f, fabric_, 0.5f);
  o.box(0, -hy + 0.02f, seatH + 0.22f, hx - 0.02f, 0.015f, 0.22f, mat);
}

void Furnisher::armchair(const Frame& f, float hx, float hy, int mat) {
  auto o = obj("chair", f);
  for (float sx : {-1.0f, 1.0f}) {
    for (float sy : {-1.0f, 1.0f}) o.cyl(sx * (hx - 0.06f), sy * (hy - 0.06f), 0, 0.025f, 0.1f, 10, wood_);
    o.box(sx * (hx - 0.08f), 0, 0.1f, 0.08f, hy, 0.45f, mat, 0.5f);
    o.tube(v3(sx * (hx - 0.08f), -hy, 0.58f), v3(sx * (hx - 0.08f), hy, 0.58f), 0.08f, 16, mat, 0.5f);
  }
  o.box(0, 0, 0.1f, hx - 0.16f, hy, 0.3f, mat, 0.5f);
  o.box(0, 0.05f, 0.4f, hx - 0.17f, hy - 0.16f, 0.08f, mat, 0.5f);
  o.box(0, -hy + 0.1f, 0.4f, hx - 0.16f, 0.1f, 0.45f, mat, 0.5f);
}

void Furnisher::sofa(const Frame& f, float w, float d, int mat) {
  const float hx = w * 0.5f, hy = d * 0.5f;
  const int seats = w > 2.0f ? 3 : 2;
  {
    auto o = obj("sofa", f);
    for (float sx : {-1.0f, 1.0f}) {
      for (float sy : {-1.0f, 1.0f}) o.cyl(sx * (hx - 0.07f), sy * (hy - 0.07f), 0, 0.025f, 0.1f, 12, wood_);
      o.box(sx * (hx - 0.1f), 0, 0.1f, 0.1f, hy, 0.5f, mat, 0.5f);
      o.tube(v3(sx * (hx - 0.1f), -hy + 0.02f, 0.6f), v3(sx * (hx - 0.1f), hy, 0.6f), 0.1f, 16, mat, 0.5f);
    }
    o.box(0, 0, 0.1f, hx - 0.2f, hy, 0.3f, mat, 0.5f);
    o.box(0, -hy + 0.1f, 0.4f, hx - 0.2f, 0.1f, 0.45f, mat, 0.5f);
    const float cw = (w - 0.4f) / float(seats);
    for (int k = 0; k < seats; ++k) {
      const float x = -hx + 0.2f + cw * (float(k) + 0.5f);
      o.box(x, 0.07f, 0.4f, cw * 0.5f - 0.01f, hy - 0.22f, 0.11f, mat, 0.5f);
      o.tube(v3(x - cw * 0.5f + 0.01f, hy - 0.15f, 0.455f), v3(x + cw * 0.5f - 0.01f, hy - 0.15f, 0.455f), 0.055f, 12, mat, 0.5f);
      o.box(x, -hy + 0.28f, 0.51f, cw * 0.5f - 0.02f, 0.07f, 0.3f, mat, 0.5f, 0);
    }
  }
  const int n = uniformInt(rng_, 1, 3);
  for (int k = 0; k < n; ++k) {
    const float x = (k == 0 ? -1.0f : (k == 1 ? 1.0f : 0.0f)) * (hx - 0.42f);
    pillow(f, x, -hy + 0.4f, 0.7f, 0.19f, 0.07f, 0.18f, k == 2 ? fabric() : accent());
  }
}

void Furnisher::table(const Frame& f, float hx, float hy, float h, int mat, bool round, bool shelf) {
  auto o = obj("table", f);
  if (round) {
    o.cyl(0, 0, h - 0.04f, std::min(hx, hy), 0.04f, 40, mat);
    o.cyl(0, 0, 0.0f, 0.25f, 0.03f, 24, mat);
    o.cyl(0, 0, 0.03f, 0.05f, h - 0.07f, 16, mat);
    return;
  }
  o.box(0, 0, h - 0.04f, hx, hy, 0.04f, mat);
  for (float sx : {-1.0f, 1.0f}) {
    for (float sy : {-1.0f, 1.0f}) o.box(sx * (hx - 0.05f), sy * (hy - 0.05f), 0, 0.025f, 0.025f, h - 0.04f, mat);
  }
  if (shelf) o.box(0, 0, 0.12f, hx - 0.05f, hy - 0.05f, 0.025f, mat);
}

void Furnisher::bookcase(const Frame& f, float hx, float hy, float h, int mat) {
  const int shelves = std::max(2, int((h - 0.1f) / 0.35f));
  const float gap = (h - 0.08f) / float(shelves);
  {
    auto o = obj("shelving", f);
    for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - 0.01f), 0, 0, 0.01f, hy, h, mat);
    o.box(0, -hy + 0.005f, 0, hx - 0.02f, 0.005f, h, mat);
    for (int k = 0; k <= shelves; ++k) o.box(0, 0, std::min(h - 0.02f, 0.06f + gap * float(k)), hx - 0.02f, hy, 0.02f, mat);
    o.box(0, hy - 0.01f, 0, hx - 0.02f, 0.01f, 0.06f, mat);
  }
  auto o = obj("objects", f);
  for (int k = 0; k < shelves; ++k) {
    const float z = 0.08f + gap * float(k);
    float x = -hx + 0.03f;
    while (x < hx - 0.06f) {
      if (chance24(rng_, 0.12f)) {
        x += uniform24(rng_, 0.05f, 0.2f);
        continue;
      }
      const float t = uniform24(rng_, 0.018f, 0.05f), bh = std::min(gap - 0.04f, uniform24(rng_, 0.16f, 0.3f));
      if (x + t > hx - 0.03f) break;
      const float bd = std::min(hy - 0.02f, uniform24(rng_, 0.1f, 0.15f));
      o.box(x + t * 0.5f, -hy + 0.01f + bd, z, t * 0.5f, bd, bh, accent(), 0.3f);
      x += t + 0.002f;
    }
  }
}

void Furnisher::stool(const Frame& f, float h, int mat) {
  auto o = obj("stool", f);
  const float r = 0.17f;
  o.cyl(0, 0, h - 0.05f, r, 0.05f, 24, mat);
  for (int k = 0; k < 4; ++k) {
    const float a = kPi * 0.25f + kPi * 0.5f * float(k), c = std::cos(a), s = std::sin(a);
    o.tube(v3(c * 0.1f, s * 0.1f, h - 0.05f), v3(c * 0.16f, s * 0.16f, 0.014f), 0.014f, 8, st_.metal);
    const float b = a + kPi * 0.5f;
    o.tube(v3(c * 0.135f, s * 0.135f, 0.25f), v3(std::cos(b) * 0.135f, std::sin(b) * 0.135f, 0.25f), 0.008f, 6, st_.metal);
  }
}

void Furnisher::officeChair(const Frame& f) {
  auto o = obj("chair", f);
  for (int k = 0; k < 5; ++k) {
    const float a = 2.0f * kPi * float(k) / 5.0f + kPi * 0.5f;
    const float x = 0.28f * std::cos(a), y = 0.28f * std::sin(a);
    o.tube(v3(0, 0, 0.08f), v3(x, y, 0.06f), 0.018f, 8, st_.screen);
    o.ellipsoid(x, y, 0.03f, 0.03f, 0.03f, 0.03f, 10, 6, st_.screen);
  }
  o.cyl(0, 0, 0.08f, 0.03f, 0.35f, 16, st_.metal);
  o.box(0, 0, 0.43f, 0.25f, 0.24f, 0.08f, fabric_, 0.5f);
  o.tube(v3(0, -0.22f, 0.48f), v3(0, -0.26f, 0.62f), 0.02f, 10, st_.screen);
  o.box(0, -0.26f, 0.6f, 0.23f, 0.04f, 0.45f, fabric_, 0.5f);
  for (float sx : {-1.0f, 1.0f}) {
    o.tube(v3(sx * 0.24f, 0.0f, 0.5f), v3(sx * 0.24f, 0.0f, 0.66f), 0.015f, 8, st_.screen);
    o.box(sx * 0.24f, 0.02f, 0.66f, 0.03f, 0.13f, 0.03f, st_.screen);
  }
}

void Furnisher::bench(const Frame& f, float hx, float hy, float h) {
  auto o = obj("seating", f);
  o.box(0, 0, h - 0.05f, hx, hy, 0.05f, wood_);
  for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - 0.05f), 0, 0, 0.025f, hy - 0.02f, h - 0.05f, wood_);
  if (chance24(rng_, 0.5f)) o.box(0, 0, h, hx - 0.03f, hy - 0.02f, 0.05f, fabric_, 0.5f);
}

void Furnisher::pouf(const Frame& f, float r, float h) {
  auto o = obj("seating", f);
  o.cyl(0, 0, 0, r, h - 0.04f, 32, fabric(), 0.5f);
  o.ellipsoid(0, 0, h - 0.04f, r, r, 0.04f, 32, 4, fabric_, 0.5f, 0.0f, kPi * 0.5f);
}

void Furnisher::hangingClothes(ObjectBuilder& o, float x0, float x1, float ly, float zRod) {
  float x = x0 + 0.04f;
  while (x < x1 - 0.04f) {
    const float t = uniform24(rng_, 0.03f, 0.07f), len = uniform24(rng_, 0.55f, 1.0f), w = uniform24(rng_, 0.19f, 0.23f);
    if (x + t > x1 - 0.02f) break;
    o.tube(v3(x + t * 0.5f, ly, zRod - 0.01f), v3(x + t * 0.5f, ly, zRod - 0.06f), 0.005f, 6, st_.metal);
    o.box(x + t * 0.5f, ly, zRod - 0.06f - len, t * 0.5f, w, len, accent(), 0.5f);
    x += t + uniform24(rng_, 0.005f, 0.04f);
  }
}

void Furnisher::closetUnit(const Slot& s, float hx, float hy, float h) {
  const Frame& f = s.frame;
  const float zRod = std::min(h - 0.15f, 1.75f);
  {
    auto o = obj("shelving", f);
    for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - 0.01f), 0, 0, 0.01f, hy, h, wood_);
    o.box(0, 0, zRod + 0.07f, hx - 0.02f, hy, 0.02f, wood_);
    o.box(0, 0, h - 0.02f, hx - 0.02f, hy, 0.02f, wood_);
    o.tube(v3(-hx + 0.02f, 0, zRod), v3(hx - 0.02f, 0, zRod), 0.013f, 10, st_.metal);
  }
  {
    auto o = obj("clothes", f);
    hangingClothes(o, -hx + 0.02f, hx - 0.02f, 0.0f, zRod);
  }
  if (h - zRod > 0.25f) {
    storageBoxes(f, 0, 0, zRod + 0.09f, hx - 0.05f, hy - 0.05f, std::max(1, int(hx / 0.25f)), h - zRod - 0.1f);
  }
}

}  // namespace justask::scene::furniture
