// Furniture of the procedural houses: living rooms, hallways, entryways and other rooms.

#include "furnisher.h"

#include <algorithm>
#include <cmath>

#include "random.h"

namespace justask::scene::furniture {

void Furnisher::livingRoom(bool family) {
  // Sofa against the longest free wall, the TV opposite, a coffee table between.
  const float sw = std::min(uniform24(rng_, 1.8f, 2.4f), maxSide() - 0.8f), sd = uniform24(rng_, 0.85f, 0.95f);
  std::optional<Slot> sofaSlot;
  if (sw >= 1.4f) {
    WallSpec s;
    s.hx = sw * 0.5f;
    s.hy = sd * 0.5f;
    s.z1 = 0.85f;
    s.mount = Mount::Low;
    s.pref = WallSpec::Center;
    s.longestFirst = true;
    sofaSlot = place(s);
  }
  if (sofaSlot) {
    sofa(sofaSlot->frame, sw, sd, fabric_);
    pictureAbove(*sofaSlot, 1.25f, sw * 0.6f);
    // Coffee table.
    const float cw = uniform24(rng_, 0.9f, 1.2f), cd = uniform24(rng_, 0.5f, 0.6f);
    const Frame cf = sofaSlot->frame.shifted(0, sd * 0.5f + 0.4f + cd * 0.5f);
    const Rect foot = cf.foot(0, 0, cw * 0.5f, cd * 0.5f);
    if (planner_.fits(foot, 0, 0.45f, Mount::Low)) {
      planner_.occupy(foot, 0, 0.45f, Mount::Low);
      table(cf, cw * 0.5f, cd * 0.5f, 0.42f, otherWood_, false, true);
      if (chance24(rng_, 0.5f)) bookStack(cf, -cw * 0.25f, 0, 0.42f);
      else vase(cf, cw * 0.2f, 0, 0.42f);
    }
    // Floor lamp beside the sofa.
    if (chance24(rng_, 0.6f)) {
      WallSpec s;
      s.hx = 0.23f;
      s.hy = 0.23f;
      s.z1 = 1.6f;
      s.gap = 0.05f;
      s.mount = Mount::Tall;
      s.pref = WallSpec::Near;
      s.wall = sofaSlot->wall;
      s.nearT = sofaSlot->t + (chance24(rng_, 0.5f) ? 1.0f : -1.0f) * (sw * 0.5f + 0.3f);
      if (auto l = place(s)) floorLamp(l->frame);
    }
    // TV on a stand (or on the wall) opposite the sofa.
    const int opposite = (sofaSlot->wall + 2) % 4;
    const float t = planner_.alongT(opposite, sofaSlot->frame.x, sofaSlot->frame.y);
    const float stw = uniform24(rng_, 1.2f, 1.8f);
    WallSpec s;
    s.hx = stw * 0.5f;
    s.hy = 0.22f;
    s.z1 = 1.4f;
    s.mount = Mount::Low;
    s.pref = WallSpec::Near;
    s.nearT = t;
    s.wall = opposite;
    if (auto ts = place(s)) {
      {
        auto o = obj("furniture", ts->frame);
        o.box(0, 0, 0.05f, stw * 0.5f, 0.22f, 0.4f, otherWood_);
        for (float sx : {-1.0f, 1.0f}) o.box(sx * (stw * 0.5f - 0.04f), 0, 0, 0.03f, 0.2f, 0.05f, otherWood_);
        o.box(0, 0.21f, 0.1f, stw * 0.5f - 0.04f, 0.008f, 0.3f, wood_);
      }
      tv(ts->frame, std::min(stw - 0.1f, uniform24(rng_, 0.9f, 1.3f)), 0.45f, true);
      if (chance24(rng_, 0.5f)) plant(ts->frame.shifted(stw * 0.5f - 0.15f, 0), 0.45f, 0.35f, 0.12f);
    } else {
      WallSpec w;
      w.hx = 0.6f;
      w.hy = 0.04f;
      w.z0 = 0.95f;
      w.z1 = 1.7f;
      w.gap = 0.002f;
      w.mount = Mount::Wall;
      w.pref = WallSpec::Near;
      w.nearT = t;
      w.wall = opposite;
      if (auto ws = place(w)) tv(ws->frame.shifted(0, 0.015f), 1.2f, 1.0f, false);
    }
  }
  // Fireplace.
  if (chance24(rng_, family ? 0.2f : 0.65f)) {
    const float w = uniform24(rng_, 1.3f, 1.8f), d = 0.42f, h = uniform24(rng_, 1.05f, 1.25f);
    if (auto s = placeSimple(w * 0.5f + 0.02f, d * 0.5f + 0.12f, h, Mount::Tall, WallSpec::Center)) {
      fireplace(*s, w, d, h);
      pictureAbove(*s, h + 0.25f, w * 0.7f);
    }
  }
  // Armchairs.
  for (int k = 0, n = uniformInt(rng_, 1, 2); k < n; ++k) {
    if (auto s = placeSimple(0.42f, 0.42f, 1.0f, Mount::Low, WallSpec::Corner, 0, 0.05f)) armchair(s->frame, 0.42f, 0.42f, fabric());
  }
  if (chance24(rng_, 0.6f)) {
    const float w = uniform24(rng_, 0.8f, 1.4f), h = std::min(uniform24(rng_, 1.6f, 2.1f), H() - 0.1f);
    if (auto s = placeSimple(w * 0.5f, 0.18f, h, Mount::Tall)) bookcase(s->frame, w * 0.5f, 0.18f, h, wood_);
  }
  if (family || chance24(rng_, 0.3f)) {
    if (auto s = placeSimple(0.28f, 0.28f, 0.45f, Mount::Low, WallSpec::Any, 0, 0.1f)) pouf(s->frame, 0.27f, 0.42f);
  }
  if (chance24(rng_, 0.5f)) {
    if (auto s = placeSimple(0.25f, 0.25f, 0.6f, Mount::Low, WallSpec::Corner, 0, 0.05f)) {
      table(s->frame, 0.25f, 0.25f, 0.55f, otherWood_, true);
      tableLamp(s->frame, 0.55f);
    }
  }
  floorPlant();
  if (chance24(rng_, 0.6f)) floorPlant();
  picture();
  if (chance24(rng_, 0.6f)) picture();
  if (chance24(rng_, 0.3f)) wallClock();
  ceilingLamps(area() > 20.0f ? 2 : 1);
  if (chance24(rng_, 0.8f)) curtains();
}

void Furnisher::hallway() {
  if (minSide() >= 1.2f && chance24(rng_, 0.6f)) {
    const float w = uniform24(rng_, 0.8f, 1.2f);
    if (auto s = placeSimple(w * 0.5f, 0.16f, 0.8f, Mount::Low)) {
      table(s->frame, w * 0.5f, 0.16f, 0.78f, wood_, false);
      if (chance24(rng_, 0.5f)) tableLamp(s->frame.shifted(w * 0.3f, 0), 0.78f);
      vase(s->frame, -w * 0.25f, 0, 0.78f);
      pictureAbove(*s, 1.3f, w);
    }
  }
  if (minSide() >= 1.3f && chance24(rng_, 0.4f)) {
    if (auto s = placeSimple(0.5f, 0.18f, 0.5f, Mount::Low)) bench(s->frame, 0.5f, 0.18f, 0.45f);
  }
  if (chance24(rng_, 0.4f)) coatHooks();
  if (chance24(rng_, 0.5f)) {
    const float r = 0.18f;
    if (auto s = placeSimple(r, r, 1.0f, Mount::Low, WallSpec::Corner, 0, 0.02f)) plant(s->frame, 0, uniform24(rng_, 0.6f, 1.1f), r);
  }
  const int pics = std::max(1, int(maxSide() / 2.0f));
  for (int k = 0; k < pics; ++k) picture();
  ceilingLamps(std::max(1, int(maxSide() / 2.5f)));
}

void Furnisher::entryway() {
  if (chance24(rng_, 0.6f)) {
    const float w = uniform24(rng_, 0.8f, 1.2f);
    if (auto s = placeSimple(w * 0.5f, 0.18f, 1.0f, Mount::Low)) {
      cabinet(s->frame, w * 0.5f, 0.18f, 0.9f, 2, st_.paintedWood);
      mirrorAbove(*s, 1.2f, std::min(w, 0.7f), 0.7f);
      if (chance24(rng_, 0.5f)) vase(s->frame, w * 0.3f, 0, 0.9f);
    }
  } else {
    if (auto s = placeSimple(0.55f, 0.2f, 0.5f, Mount::Low)) bench(s->frame, 0.55f, 0.2f, 0.45f);
    mirrorOnWall(1.1f, 0.5f, 0.8f);
  }
  coatHooks();
  if (chance24(rng_, 0.6f)) {
    if (auto s = placeSimple(0.13f, 0.13f, 0.9f, Mount::Low, WallSpec::Corner)) {
      auto o = obj("objects", s->frame);  // umbrella stand
      o.cyl(0, 0, 0, 0.12f, 0.5f, 24, st_.metal);
      o.tube(v3(0.03f, 0.02f, 0.1f), v3(0.05f, 0.0f, 0.85f), 0.012f, 8, accent());
    }
  }
  floorPlant();
  if (chance24(rng_, 0.5f)) picture();
  ceilingLamps(1);
}

void Furnisher::generic() {
  if (chance24(rng_, 0.6f)) {
    const float w = uniform24(rng_, 0.6f, 1.2f);
    if (auto s = placeSimple(w * 0.5f, 0.22f, 0.9f, Mount::Low)) cabinet(s->frame, w * 0.5f, 0.22f, 0.85f, 2, wood_);
  }
  if (chance24(rng_, 0.5f)) {
    if (auto s = placeSimple(0.25f, 0.25f, 1.0f, Mount::Low, WallSpec::Corner, 0, 0.05f)) chair(s->frame, wood_, true);
  }
  floorPlant();
  picture();
  ceilingLamps(1);
}

}  // namespace justask::scene::furniture
