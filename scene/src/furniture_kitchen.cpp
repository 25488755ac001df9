// Furniture of the procedural houses: kitchens and dining rooms.

#include "furnisher.h"

#include <algorithm>
#include <cmath>

#include "random.h"

namespace justask::scene::furniture {

void Furnisher::kitchen() {
  const float hc = H();
  const float depth = 0.62f, topZ = 0.9f, back = 0.035f;  // the run stands `back` behind its slot's centre
  // The counter run, as long as a wall allows.
  std::optional<Slot> run;
  int n = 0;
  for (int segs = std::min(7, int((maxSide() - 0.1f) / 0.6f)); segs >= 3 && !run; --segs) {
    WallSpec s;
    s.hx = 0.3f * float(segs);
    s.hy = depth * 0.5f + back;
    s.z1 = topZ + 0.45f;  // with what stands on it
    s.gap = 0.01f;
    s.mount = Mount::Low;
    s.pref = WallSpec::Corner;
    s.longestFirst = true;
    run = place(s);
    n = segs;
  }
  if (run) {
    const Frame f = run->frame.shifted(0, -back);
    const float hx = 0.3f * float(n);
    const int stove = uniformInt(rng_, 1, n - 1), sinkAt = (stove + uniformInt(rng_, 1, n - 1)) % n;
    const int dish = (n >= 5 && chance24(rng_, 0.6f)) ? (sinkAt + 1 < n && sinkAt + 1 != stove ? sinkAt + 1 : -1) : -1;
    const int cabMat = chance24(rng_, 0.5f) ? st_.paintedWood : wood_;
    for (int k = 0; k < n; ++k) {
      const Frame seg = f.shifted(-hx + 0.3f + 0.6f * float(k), 0);
      if (k == stove) {
        auto o = obj("appliances", seg);
        o.box(0, -0.01f, 0.08f, 0.295f, depth * 0.5f - 0.01f, topZ - 0.12f, st_.metal);
        o.box(0, depth * 0.5f - 0.005f, 0.15f, 0.25f, 0.006f, 0.45f, st_.screen);
        o.tube(v3(-0.22f, depth * 0.5f + 0.03f, 0.65f), v3(0.22f, depth * 0.5f + 0.03f, 0.65f), 0.012f, 10, st_.metal);
        for (int b = 0; b < 4; ++b) {
          o.tube(v3(-0.2f + 0.13f * float(b), depth * 0.5f - 0.005f, 0.74f), v3(-0.2f + 0.13f * float(b), depth * 0.5f + 0.02f, 0.74f),
                 0.018f, 12, st_.screen);
        }
        o.box(0, 0, topZ + 0.04f, 0.29f, 0.27f, 0.008f, st_.screen);
        for (int b = 0; b < 4; ++b) {
          o.cyl((b % 2 == 0 ? -0.13f : 0.13f), (b < 2 ? -0.12f : 0.12f), topZ + 0.048f, b == 0 ? 0.1f : 0.08f, 0.006f, 24,
                st_.metal);
        }
      } else if (k == dish) {
        auto o = obj("appliances", seg);
        o.box(0, -0.01f, 0.08f, 0.295f, depth * 0.5f - 0.01f, topZ - 0.08f, st_.metal);
        o.tube(v3(-0.2f, depth * 0.5f + 0.02f, topZ - 0.1f), v3(0.2f, depth * 0.5f + 0.02f, topZ - 0.1f), 0.01f, 8, st_.metal);
      } else {
        cabinet(seg, 0.3f, depth * 0.5f, topZ, 1, cabMat);
      }
      if (k == stove && chance24(rng_, 0.6f)) pots(seg, topZ + 0.054f);
    }
    {
      auto o = obj("counter", f);
      o.box(0, 0.01f, topZ, hx, depth * 0.5f - 0.01f, 0.04f, st_.counterTop);
      o.box(0, -depth * 0.5f + 0.01f, topZ + 0.04f, hx, 0.01f, 0.1f, st_.counterTop);
    }
    {
      const Frame seg = f.shifted(-hx + 0.3f + 0.6f * float(sinkAt), 0);
      auto o = obj("sink", seg);
      o.box(0, 0.02f, topZ + 0.04f, 0.25f, 0.2f, 0.004f, st_.metal);
      o.box(0, 0.02f, topZ + 0.044f, 0.21f, 0.16f, 0.002f, st_.screen);
      faucet(o, 0, -depth * 0.5f + 0.08f, topZ + 0.04f, 0.15f);
    }
    // Things on the counter.
    std::vector<int> freeSegs;
    for (int k = 0; k < n; ++k) {
      if (k != stove && k != sinkAt) freeSegs.push_back(k);
    }
    shuffleVector(rng_, freeSegs);
    if (!freeSegs.empty() && chance24(rng_, 0.7f)) {
      const Frame seg = f.shifted(-hx + 0.3f + 0.6f * float(freeSegs[0]), 0);
      auto o = obj("appliances", seg);
      o.box(0, -0.05f, topZ + 0.04f, 0.25f, 0.18f, 0.28f, chance24(rng_, 0.5f) ? st_.metal : st_.ceramic);
      o.box(-0.04f, 0.13f, topZ + 0.08f, 0.17f, 0.004f, 0.2f, st_.screen);
    }
    if (freeSegs.size() > 2 && chance24(rng_, 0.6f)) fruitBowl(f.shifted(-hx + 0.3f + 0.6f * float(freeSegs[2]), 0), 0, 0.02f, topZ + 0.04f);
    if (freeSegs.size() > 1) {
      const Frame seg = f.shifted(-hx + 0.3f + 0.6f * float(freeSegs[1]), 0);
      if (chance24(rng_, 0.5f)) {
        plant(seg, topZ + 0.04f, 0.3f, 0.14f);
      } else {
        auto o = obj("objects", seg);  // a kettle
        o.frustum(0, 0, topZ + 0.04f, 0.09f, 0.07f, 0.2f, 20, accent_);
        o.tube(v3(0.07f, 0, topZ + 0.2f), v3(0.13f, 0, topZ + 0.12f), 0.012f, 8, accent_);
      }
    }
    // Upper cabinets and the hood.
    if (hc >= 2.3f) {
      const float z0 = 1.45f, z1 = std::min(2.2f, hc - 0.05f);
      for (int k = 0; k < n; ++k) {
        const float t = run->t - hx + 0.3f + 0.6f * float(k);
        const Frame uf = planner_.wallFrame(run->wall, t, 0.17f, 0.01f);
        const Rect foot = uf.foot(0, 0, 0.3f, 0.17f);
        if (k == stove) {
          if (!planner_.fits(foot, z0 - 0.1f, hc, Mount::Wall)) continue;
          planner_.occupy(foot, z0 - 0.1f, hc, Mount::Wall);
          auto o = obj("appliances", uf);
          o.box(0, 0.03f, z0 + 0.15f, 0.3f, 0.14f, 0.1f, st_.metal);
          o.box(0, -0.05f, z0 + 0.25f, 0.12f, 0.1f, hc - z0 - 0.25f, st_.metal);
          continue;
        }
        if (!planner_.fits(foot, z0, z1, Mount::Wall)) continue;
        planner_.occupy(foot, z0, z1, Mount::Wall);
        cabinet(uf, 0.3f, 0.17f, z1 - z0, 1, cabMat, z0, false);
      }
    }
    // The fridge at one end of the run, else anywhere.
    const float fw = uniform24(rng_, 0.6f, 0.8f), fh = std::min(uniform24(rng_, 1.7f, 1.9f), hc - 0.1f);
    WallSpec s;
    s.hx = fw * 0.5f;
    s.hy = 0.34f;
    s.z1 = fh;
    s.gap = 0.02f;
    s.mount = Mount::Tall;
    s.pref = WallSpec::Near;
    s.wall = run->wall;
    s.nearT = run->t + hx + fw * 0.5f + 0.03f;
    auto fs = place(s);
    if (!fs) {
      s.wall = -1;
      s.pref = WallSpec::Corner;
      fs = place(s);
    }
    if (fs) fridge(fs->frame, s.hx, s.hy, fh);
  }
  // An island with stools, or a small table with chairs.
  const Rect& in = room_.interior;
  const float cx = (in.x0 + in.x1) * 0.5f, cy = (in.y0 + in.y1) * 0.5f;
  if (minSide() >= 3.4f && chance24(rng_, 0.7f)) {
    const float iw = uniform24(rng_, 1.2f, 1.8f), id = 0.8f;
    const bool alongX = (in.x1 - in.x0) >= (in.y1 - in.y0);
    const int q = alongX ? 0 : 1;
    if (auto s = planner_.findFree(cx, cy, iw * 0.5f, id * 0.5f + 0.3f, q, 1.0f, maxSide() * 0.35f)) {
      planner_.occupy(s->foot, 0, 1.0f, Mount::Low);
      const Frame island = s->frame.shifted(0, -0.3f);
      cabinet(island, iw * 0.5f - 0.05f, id * 0.5f - 0.1f, topZ, std::max(1, int(iw / 0.6f)), wood_);
      {
        auto o = obj("counter", island);
        o.box(0, 0.1f, topZ, iw * 0.5f, id * 0.5f, 0.04f, st_.counterTop);
      }
      const int stools = std::max(2, int(iw / 0.55f));
      for (int k = 0; k < stools; ++k) {
        const float x = -iw * 0.5f + iw * (float(k) + 0.5f) / float(stools);
        stool(s->frame.shifted(x, id * 0.5f + 0.08f), 0.68f, chance24(rng_, 0.5f) ? wood_ : accent_);
      }
      ceilingLamp(s->frame.x, s->frame.y, true, std::min(0.7f, std::max(0.15f, hc - 2.1f)));
    }
  } else if (area() >= 9.0f && chance24(rng_, 0.6f)) {
    diningSet(cx, cy, 0.8f, 1.0f, 2);
  }
  if (chance24(rng_, 0.4f)) floorPlant();
  if (chance24(rng_, 0.3f)) picture();
  if (chance24(rng_, 0.5f)) wallClock();
  ceilingLamps(area() > 14.0f ? 2 : 1);
}

void Furnisher::diningRoom() {
  const Rect& in = room_.interior;
  diningSet((in.x0 + in.x1) * 0.5f, (in.y0 + in.y1) * 0.5f, 0.8f, std::min(1.8f, maxSide() - 2.0f), 4);
  if (chance24(rng_, 0.7f)) {
    const float w = uniform24(rng_, 1.2f, 1.8f), h = uniform24(rng_, 0.75f, 0.9f);
    if (auto s = placeSimple(w * 0.5f, 0.23f, h, Mount::Low)) {
      cabinet(s->frame, w * 0.5f, 0.23f, h, w > 1.5f ? 3 : 2, otherWood_);
      if (chance24(rng_, 0.6f)) vase(s->frame, -w * 0.3f, 0, h);
      pictureAbove(*s, h + 0.35f, w);
    }
  }
  if (chance24(rng_, 0.4f)) {
    const float w = uniform24(rng_, 0.8f, 1.1f), h = std::min(1.9f, H() - 0.1f);
    if (auto s = placeSimple(w * 0.5f, 0.2f, h, Mount::Tall, WallSpec::Corner)) bookcase(s->frame, w * 0.5f, 0.2f, h, otherWood_);
  }
  floorPlant();
  picture();
  if (chance24(rng_, 0.4f)) wallClock();
  ceilingLamps(1);
  if (chance24(rng_, 0.7f)) curtains();
}

bool Furnisher::diningSet(float x, float y, float minW, float maxW, int minChairs) {
  const Rect& in = room_.interior;
  const bool alongX = (in.x1 - in.x0) >= (in.y1 - in.y0);
  const int q = alongX ? 0 : 1;
  const bool round = chance24(rng_, 0.25f);
  for (float w = maxW; w >= minW - 1e-3f; w -= 0.2f) {
    const float d = round ? w : std::max(0.8f, std::min(1.0f, w * 0.55f));
    const float hx = w * 0.5f + 0.5f, hy = d * 0.5f + 0.5f;  // chairs pulled out
    auto s = planner_.findFree(x, y, hx, hy, q, 1.0f, maxSide() * 0.4f);
    if (!s) s = planner_.findFree(x, y, hx, hy, (q + 1) % 2, 1.0f, maxSide() * 0.4f);  // turned
    if (!s) continue;
    planner_.occupy(s->foot, 0, 1.0f, Mount::Low);
    const int perSide = round ? 1 : std::max(1, int(w / 0.6f));
    seatTable(s->frame, w, d, round, perSide, true, w >= 1.6f || round || perSide * 2 < minChairs + 1);
    return true;
  }
  for (float w = std::max(minW, std::min(1.4f, maxW)); w >= minW - 1e-3f; w -= 0.2f) {
    const float d = 0.8f;
    WallSpec spec;
    spec.hx = w * 0.5f + 0.45f;
    spec.hy = (d + 0.5f) * 0.5f;
    spec.z1 = 1.0f;
    spec.mount = Mount::Low;
    spec.pref = WallSpec::Center;
    auto s = place(spec);
    if (!s) continue;
    const Frame f = s->frame.shifted(0, -spec.hy + d * 0.5f + 0.03f);
    seatTable(f, w, d, false, std::max(1, int(w / 0.6f)), false, true);
    return true;
  }
  return false;
}

void Furnisher::seatTable(const Frame& f, float w, float d, bool round, int perSide, bool back, bool ends) {
  table(f, w * 0.5f, d * 0.5f, 0.76f, wood_, round);
  std::vector<std::pair<Frame, int>> seats;
  for (int k = 0; k < perSide; ++k) {
    const float cx = -w * 0.5f + w * (float(k) + 0.5f) / float(perSide);
    if (back) seats.push_back({f.shifted(cx, -d * 0.5f - 0.2f), 0});
    seats.push_back({f.shifted(cx, d * 0.5f + 0.2f), 2});
  }
  if (ends) {
    seats.push_back({f.shifted(-w * 0.5f - 0.2f, 0), 3});
    seats.push_back({f.shifted(w * 0.5f + 0.2f, 0), 1});
  }
  const bool cushion = chance24(rng_, 0.5f);
  const int chairMat = chance24(rng_, 0.7f) ? wood_ : otherWood_;
  const int fq = int(std::lround(f.yaw / (kPi * 0.5f)));
  std::vector<std::array<float, 4>> places;
  for (const auto& [sf, dq] : seats) {
    chair(Frame::quarter(sf.x, sf.y, sf.z, fq + dq), chairMat, cushion);
    // The place in table coordinates: 0.16 m in from the edge the chair faces.
    static const float kDx[4] = {0, -1, 0, 1}, kDy[4] = {1, 0, -1, 0};
    const float dx = kDx[dq], dy = kDy[dq];
    const float px = dx != 0 ? -dx * (w * 0.5f - 0.16f) : (sf.x - f.x) * f.c + (sf.y - f.y) * f.s;
    const float py = dy != 0 ? -dy * (d * 0.5f - 0.16f) : 0.0f;
    places.push_back({px, py, dx, dy});
  }
  if (!round && chance24(rng_, 0.5f)) tableSettings(f, places, 0.76f);
  if (chance24(rng_, 0.5f)) fruitBowl(f, 0, 0, 0.76f);
  else if (chance24(rng_, 0.6f)) vase(f, 0, 0, 0.76f);
}

}  // namespace justask::scene::furniture
