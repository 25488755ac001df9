// The house builder of the procedural houses: every room handed to the furniture code, with
// the floor its furniture must leave clear (doorways, open leaves, walkways, the stairs).

#include "house_builder.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "furniture.h"
#include "house_common.h"

namespace justask::scene::house {

namespace {

Rect toRect(const PlanRect& r) { return Rect{r.x0, r.y0, r.x1, r.y1}; }

bool clipTo(PlanRect& r, const PlanRect& bound) {
  r = {std::max(r.x0, bound.x0), std::max(r.y0, bound.y0), std::min(r.x1, bound.x1), std::min(r.y1, bound.y1)};
  return r.x1 > r.x0 + kEps && r.y1 > r.y0 + kEps;
}

}  // namespace

void HouseBuilder::furnish() {
  std::vector<uint64_t> seeds(plan_.rooms.size());
  for (auto& x : seeds) x = rng_();
  for (const auto& r : plan_.rooms) {
    const Level& lv = plan_.levels[size_t(r.level)];
    RoomSpace sp;
    sp.room = r.index;
    sp.code = r.code;
    const PlanRect inner = shrink(r.rect, h_);
    sp.interior = toRect(inner);
    sp.floorZ = lv.floorZ;
    sp.ceilingZ = lv.ceilingZ;
    // In front of each doorway: its clear zone and the open leaf; walkways join the zones.
    std::vector<std::pair<float, float>> ends;
    for (const auto& d : plan_.doorways) {
      if (d.level != r.level || (d.roomA != r.index && d.roomB != r.index)) continue;
      PlanRect z = doorZone(r.rect, d.alongX, d.line, d.u0, d.u1, h_, 0.0f, kDoorZone);
      if (clipTo(z, inner)) sp.keepClear.push_back(toRect(z));
      if (d.leaf && d.leafRoom == r.index) {
        PlanRect f = leafFootprint(d, r.rect, plan_.wallThickness);
        if (clipTo(f, inner)) sp.keepClear.push_back(toRect(f));
      }
      {
        PlanRect zc = doorZone(r.rect, d.alongX, d.line, d.u0, d.u1, h_, 0.0f, kDoorZone);
        if (clipTo(zc, inner)) ends.push_back({0.5f * (zc.x0 + zc.x1), 0.5f * (zc.y0 + zc.y1)});
      }
      PlanRect o = d.alongX ? PlanRect{d.u0, d.line - h_ - 0.15f, d.u1, d.line + h_ + 0.15f}
                            : PlanRect{d.line - h_ - 0.15f, d.u0, d.line + h_ + 0.15f, d.u1};
      sp.wallOpenings.push_back(toRect(o));
    }
    for (const auto& w : plan_.windows) {
      if (w.room != r.index) continue;
      PlanRect o = w.alongX ? PlanRect{w.u0, w.line - h_ - 0.15f, w.u1, w.line + h_ + 0.15f}
                            : PlanRect{w.line - h_ - 0.15f, w.u0, w.line + h_ + 0.15f, w.u1};
      sp.wallOpenings.push_back(toRect(o));
    }
    // Walkways between consecutive doorways: L-shaped, the corner nearer the room's centre.
    const float mx = 0.5f * (inner.x0 + inner.x1), my = 0.5f * (inner.y0 + inner.y1);
    for (size_t k = 1; k < ends.size(); ++k) {
      const auto p = ends[k - 1], q = ends[k];
      const std::pair<float, float> c1{q.first, p.second}, c2{p.first, q.second};
      const auto d2 = [&](std::pair<float, float> c) { return std::hypot(c.first - mx, c.second - my); };
      const auto c = d2(c1) <= d2(c2) ? c1 : c2;
      const float hw = 0.5f * kWalkway;
      for (const auto& seg : {std::make_pair(p, c), std::make_pair(c, q)}) {
        PlanRect z{std::min(seg.first.first, seg.second.first) - hw, std::min(seg.first.second, seg.second.second) - hw,
                   std::max(seg.first.first, seg.second.first) + hw, std::max(seg.first.second, seg.second.second) + hw};
        if (clipTo(z, inner)) sp.keepClear.push_back(toRect(z));
      }
    }
    const PlanStairs& st = plan_.stairs;
    if (st.present && (r.index == st.room || r.index == st.upperRoom)) {
      PlanRect z{st.x0 - 1.2f, inner.y0, st.x1() + 1.2f, inner.y1};
      if (clipTo(z, inner)) sp.keepClear.push_back(toRect(z));
    }
    const int seedRoom = r.twin >= 0 && r.twin < r.index ? r.twin : r.index;
    std::mt19937_64 roomRng(seeds[size_t(seedRoom)]);
    furnishRoom(sp, style_, roomRng, mb_, s_.objects);
  }
}

}  // namespace justask::scene::house
