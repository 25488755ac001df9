// Furniture of the procedural houses: bathrooms, toilets and laundries.

#include "furnisher.h"

#include <algorithm>
#include <cmath>

#include "random.h"

namespace justask::scene::furniture {

void Furnisher::bathroom() {
  const float longSide = maxSide();
  const bool tub = longSide >= 2.2f && chance24(rng_, 0.6f);
  bool wet = false;
  if (tub) {
    const float l = uniform24(rng_, 1.5f, 1.75f), w = uniform24(rng_, 0.7f, 0.8f);
    if (auto s = placeSimple(l * 0.5f, w * 0.5f, 0.75f, Mount::Low, WallSpec::Corner, 0, 0.01f)) {
      bathtub(s->frame, l * 0.5f, w * 0.5f);
      wet = true;
      if (chance24(rng_, 0.5f)) mirrorOnWall(1.1f, 0.5f, 0.6f);
    }
  }
  if (!wet || (area() > 8.0f && chance24(rng_, 0.5f))) {
    const float side = uniform24(rng_, 0.8f, 1.0f);
    WallSpec s;
    s.hx = side * 0.5f;
    s.hy = side * 0.5f;
    s.z1 = 2.0f;
    s.gap = 0.01f;
    s.mount = Mount::Tall;
    s.pref = WallSpec::Corner;
    if (auto slot = place(s)) {
      const float len = planner_.wallLength(slot->wall);
      const int corner = slot->t - s.hx < 0.1f ? -1 : (len - slot->t - s.hx < 0.1f ? 1 : 0);
      shower(*slot, s.hx, s.hy, corner);
    }
  }
  if (auto s = placeSimple(0.2f, 0.36f, 0.85f, Mount::Low, WallSpec::Any, 0, 0.01f)) toilet(s->frame);
  {
    const float w = uniform24(rng_, 0.6f, 1.2f);
    if (auto s = placeSimple(w * 0.5f, 0.25f, 1.05f, Mount::Low, WallSpec::Any, 0, 0.01f)) {
      vanity(*s, w * 0.5f, 0.25f);
      if (w > 0.7f) bottles(s->frame, -w * 0.5f + 0.07f, -0.15f, 0.85f, uniformInt(rng_, 1, 3));
      mirrorAbove(*s, 1.1f, std::min(w, uniform24(rng_, 0.5f, 0.9f)), 0.75f);
    }
  }
  for (int k = 0, n = uniformInt(rng_, 1, 2); k < n; ++k) {
    const float w = uniform24(rng_, 0.45f, 0.7f);
    WallSpec s;
    s.hx = w * 0.5f;
    s.hy = 0.06f;
    s.z0 = 0.6f;
    s.z1 = 1.25f;
    s.gap = 0.002f;
    s.mount = Mount::Wall;
    if (auto slot = place(s)) towelRail(slot->frame, w, 1.2f);
  }
  if (chance24(rng_, 0.6f)) {
    if (auto s = placeSimple(0.22f, 0.17f, 1.6f, Mount::Tall, WallSpec::Corner)) {
      bookcaseShelvesWithTowels(*s, 0.22f, 0.17f, 1.6f);
    }
  }
  if (chance24(rng_, 0.4f)) {
    if (auto s = placeSimple(0.17f, 0.17f, 0.45f, Mount::Low, WallSpec::Corner)) basket(s->frame, 0, 0, 0, 0.15f, 0.4f);
  }
  if (chance24(rng_, 0.3f)) floorPlant();
  ceilingLamps(1);
}

void Furnisher::toiletRoom() {
  if (auto s = placeSimple(0.2f, 0.36f, 0.85f, Mount::Low, WallSpec::Center, 0, 0.01f)) toilet(s->frame);
  if (auto s = placeSimple(0.26f, 0.22f, 1.0f, Mount::Low, WallSpec::Any, 0, 0.01f)) {
    pedestalSink(s->frame);
    mirrorAbove(*s, 1.15f, 0.45f, 0.6f);
  }
  WallSpec s;
  s.hx = 0.2f;
  s.hy = 0.06f;
  s.z0 = 0.6f;
  s.z1 = 1.25f;
  s.gap = 0.002f;
  s.mount = Mount::Wall;
  if (auto slot = place(s)) towelRail(slot->frame, 0.4f, 1.2f);
  if (chance24(rng_, 0.5f)) picture();
  ceilingLamps(1);
}

void Furnisher::laundry() {
  // Washer and dryer side by side, a shelf above.
  WallSpec s;
  s.hx = 0.6f;
  s.hy = 0.31f;
  s.z1 = 0.9f;
  s.gap = 0.02f;
  s.mount = Mount::Low;
  s.pref = WallSpec::Corner;
  if (auto slot = place(s)) {
    washer(slot->frame.shifted(-0.3f, 0), 0.295f, 0.31f, 0.85f);
    washer(slot->frame.shifted(0.3f, 0), 0.295f, 0.31f, 0.85f);
    if (H() >= 2.2f) {
      const Frame sf = planner_.wallFrame(slot->wall, slot->t, 0.14f, 0.005f);
      const Rect foot = sf.foot(0, 0, 0.6f, 0.14f);
      if (planner_.fits(foot, 1.35f, 1.75f, Mount::Wall)) {
        planner_.occupy(foot, 1.35f, 1.75f, Mount::Wall);
        {
          auto o = obj("shelving", sf);
          o.box(0, 0, 1.4f, 0.6f, 0.14f, 0.025f, wood_);
          for (float sx : {-1.0f, 1.0f}) o.box(sx * 0.5f, -0.1f, 1.3f, 0.01f, 0.03f, 0.1f, st_.metal);
        }
        auto o = obj("objects", sf);
        for (int k = 0; k < 4; ++k) {
          o.box(-0.45f + 0.22f * float(k), 0, 1.425f, 0.05f, 0.07f, uniform24(rng_, 0.15f, 0.28f), accent());
        }
      }
    }
  }
  {
    const float w = 0.6f;
    if (auto s2 = placeSimple(w * 0.5f, 0.25f, 1.05f, Mount::Low, WallSpec::Any, 0, 0.01f)) vanity(*s2, w * 0.5f, 0.25f);
  }
  if (auto s3 = placeSimple(0.2f, 0.2f, 0.5f, Mount::Low, WallSpec::Corner)) basket(s3->frame, 0, 0, 0, 0.19f, 0.45f);
  if (chance24(rng_, 0.7f)) {
    const float h = std::min(1.8f, H() - 0.1f);
    if (auto s4 = placeSimple(0.4f, 0.2f, h, Mount::Tall)) {
      bookcaseShelvesWithTowels(*s4, 0.4f, 0.2f, h);
    }
  }
  ceilingLamps(1);
}

void Furnisher::bookcaseShelvesWithTowels(const Slot& s, float hx, float hy, float h) {
  const Frame& f = s.frame;
  {
    auto o = obj("shelving", f);
    for (float sx : {-1.0f, 1.0f}) o.box(sx * (hx - 0.01f), 0, 0, 0.01f, hy, h, st_.paintedWood);
    for (int k = 0; k < 4; ++k) o.box(0, 0, 0.05f + (h - 0.07f) * float(k) / 3.0f, hx - 0.02f, hy, 0.02f, st_.paintedWood);
  }
  towelStack(f, 0, 0, 0.07f, hx - 0.04f, hy - 0.04f);
  towelStack(f, 0, 0, 0.05f + (h - 0.07f) / 3.0f + 0.02f, hx - 0.04f, hy - 0.04f);
  auto o = obj("objects", f);  // bottles
  for (int k = 0; k < 3; ++k) {
    o.cyl(-hx + 0.08f + 0.1f * float(k), 0, 0.05f + (h - 0.07f) * 2.0f / 3.0f + 0.02f, 0.03f, uniform24(rng_, 0.12f, 0.2f), 12, accent());
  }
}

}  // namespace justask::scene::furniture
