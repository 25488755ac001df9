// The house builder of the procedural houses: room metadata, walls (with their trim and the
// openings cut out), floors and ceilings.

#include "house_builder.h"

#include <algorithm>
#include <cstring>

#include "house_common.h"
#include "justask/scene/mpcat40.h"

namespace justask::scene::house {

namespace {

std::vector<PlanRect> subtract(const PlanRect& r, const PlanRect& hole) {
  const PlanRect c{std::max(r.x0, hole.x0), std::max(r.y0, hole.y0), std::min(r.x1, hole.x1), std::min(r.y1, hole.y1)};
  if (c.x1 <= c.x0 + kEps || c.y1 <= c.y0 + kEps) return {r};
  std::vector<PlanRect> out;
  auto keep = [&](PlanRect p) {
    if (p.x1 > p.x0 + kEps && p.y1 > p.y0 + kEps) out.push_back(p);
  };
  keep({r.x0, r.y0, r.x1, c.y0});
  keep({r.x0, c.y1, r.x1, r.y1});
  keep({r.x0, c.y0, c.x0, c.y1});
  keep({c.x1, c.y0, r.x1, c.y1});
  return out;
}

}  // namespace

void HouseBuilder::run() {
  style_ = makeHouseStyle(rng_, mb_);
  chooseLooks();
  collectCutouts();
  metadata();
  for (const auto& r : plan_.rooms) walls(r);
  for (const auto& r : plan_.rooms) floorAndCeiling(r);
  for (const auto& d : plan_.doorways) doorway(d);
  for (const auto& w : plan_.windows) window(w);
  if (plan_.stairs.present) stairs();
  if (opt_.furnish) furnish();
}

void HouseBuilder::chooseLooks() {
  const int paintDefault = style_.ceiling;
  const bool carpetBedrooms = chance53(rng_, 0.6);
  const bool marbleEntry = chance53(rng_, 0.7);
  looks_.resize(plan_.rooms.size());
  for (const auto& r : plan_.rooms) {
    Look& l = looks_[size_t(r.index)];
    const char c = r.code;
    l.wall = (c == 'a' || c == 't') ? style_.bathroomWallTile : pick(style_.wallPaints, paintDefault);
    if (c == 'a' || c == 't' || c == 'k' || c == 'j') {
      l.floor = style_.floorTile;
    } else if (c == 'e') {
      l.floor = marbleEntry ? style_.floorMarble : style_.floorTile;
    } else if (c == 'b' || c == 'o' || c == 'c') {
      l.floor = (carpetBedrooms || chance53(rng_, 0.2)) ? style_.floorCarpet : style_.floorWood;
    } else {
      l.floor = style_.floorWood;
    }
    if (r.twin >= 0 && r.twin < r.index) l = looks_[size_t(r.twin)];
  }
}

void HouseBuilder::collectCutouts() {
  for (const auto& d : plan_.doorways) {
    const float fz = plan_.levels[size_t(d.level)].floorZ;
    cutouts_.push_back({d.level, d.alongX, d.line, d.u0, d.u1, fz, fz + d.height});
  }
  for (const auto& w : plan_.windows) {
    const float fz = plan_.levels[size_t(w.level)].floorZ;
    cutouts_.push_back({w.level, w.alongX, w.line, w.u0, w.u1, fz + w.sill, fz + w.head});
  }
}

float HouseBuilder::wallTop(int level) const {
  if (level + 1 < int(plan_.levels.size())) return plan_.levels[size_t(level) + 1].floorZ;
  return plan_.levels[size_t(level)].ceilingZ;
}

void HouseBuilder::metadata() {
  s_.levels = plan_.levels;
  for (const auto& r : plan_.rooms) {
    Room room;
    room.index = r.index;
    room.code = r.code;
    room.type = regionTypeName(r.code);
    room.level = r.level;
    const PlanRect& q = r.rect;
    room.polygon = {{q.x0, q.y0}, {q.x1, q.y0}, {q.x1, q.y1}, {q.x0, q.y1}};
    const Level& lv = plan_.levels[size_t(r.level)];
    const float top = r.index == plan_.stairs.room && plan_.stairs.present ? plan_.levels[1].floorZ : lv.ceilingZ;
    room.box.min = {q.x0, q.y0, lv.floorZ};
    room.box.max = {q.x1, q.y1, top};
    s_.rooms.push_back(room);
  }
}

void HouseBuilder::wallRun(int level, bool alongX, float line, float c0, float c1, float a, float b, float z0, float z1,
                           int material, const SemanticIds& sem) {
  std::vector<const WallCutout*> ops;
  for (const auto& o : cutouts_) {
    if (o.level == level && o.alongX == alongX && near(o.line, line) && o.u1 > a + kEps && o.u0 < b - kEps) {
      ops.push_back(&o);
    }
  }
  std::sort(ops.begin(), ops.end(), [](const WallCutout* x, const WallCutout* y) { return x->u0 < y->u0; });
  auto piece = [&](float u0, float u1, float za, float zb) {
    if (u1 - u0 < 1e-3f || zb - za < 1e-3f) return;
    if (alongX) {
      mb_.addBox(0.5f * (u0 + u1), 0.5f * (c0 + c1), za, 0.5f * (u1 - u0), 0.5f * (c1 - c0), zb - za, 0, material, sem, 2.0f);
    } else {
      mb_.addBox(0.5f * (c0 + c1), 0.5f * (u0 + u1), za, 0.5f * (c1 - c0), 0.5f * (u1 - u0), zb - za, 0, material, sem, 2.0f);
    }
  };
  float cursor = a;
  for (const WallCutout* o : ops) {
    const float u0 = std::max(o->u0, a), u1 = std::min(o->u1, b);
    piece(cursor, u0, z0, z1);
    piece(u0, u1, z0, std::min(o->zb, z1));
    piece(u0, u1, std::max(o->zt, z0), z1);
    cursor = std::max(cursor, u1);
  }
  piece(cursor, b, z0, z1);
}

void HouseBuilder::walls(const PlanRoom& r) {
  const PlanRect& q = r.rect;
  const float z0 = plan_.levels[size_t(r.level)].floorZ;
  const float z1 = wallTop(r.level);
  const float W = plan_.width, D = plan_.depth, h = h_;
  const SemanticIds sem{mpcat40Index("wall"), -1, r.index};
  const int inner = looks_[size_t(r.index)].wall;
  const int outer = style_.brick >= 0 ? style_.brick : inner;
  // South and north walls run the room's full length; west and east walls fit between them.
  wallRun(r.level, true, q.y0, q.y0, q.y0 + h, q.x0, q.x1, z0, z1, inner, sem);
  wallRun(r.level, true, q.y1, q.y1 - h, q.y1, q.x0, q.x1, z0, z1, inner, sem);
  wallRun(r.level, false, q.x0, q.x0, q.x0 + h, q.y0 + h, q.y1 - h, z0, z1, inner, sem);
  wallRun(r.level, false, q.x1, q.x1 - h, q.x1, q.y0 + h, q.y1 - h, z0, z1, inner, sem);
  // Trim on the inner faces: baseboards everywhere, crown moulding in the living areas (cut
  // at doorways like the walls).
  const Level& lv = plan_.levels[size_t(r.level)];
  const bool crown = std::strchr("ldfe", r.code) != nullptr;
  const SemanticIds trimSem{mpcat40Index("wall"), -1, r.index};
  for (int k = 0; k < 2; ++k) {
    const float za = k == 0 ? z0 : lv.ceilingZ - 0.07f, zb = k == 0 ? z0 + 0.08f : lv.ceilingZ;
    const float d = k == 0 ? 0.012f : 0.025f;
    if (k == 1 && !crown) break;
    wallRun(r.level, true, q.y0, q.y0 + h, q.y0 + h + d, q.x0 + h, q.x1 - h, za, zb, style_.doorFrame, trimSem);
    wallRun(r.level, true, q.y1, q.y1 - h - d, q.y1 - h, q.x0 + h, q.x1 - h, za, zb, style_.doorFrame, trimSem);
    wallRun(r.level, false, q.x0, q.x0 + h, q.x0 + h + d, q.y0 + h + d, q.y1 - h - d, za, zb, style_.doorFrame, trimSem);
    wallRun(r.level, false, q.x1, q.x1 - h - d, q.x1 - h, q.y0 + h + d, q.y1 - h - d, za, zb, style_.doorFrame, trimSem);
  }
  // The outer half of exterior walls (closing the footprint's corners).
  const float xa = q.x0 - (near(q.x0, 0) ? h : 0.0f), xb = q.x1 + (near(q.x1, W) ? h : 0.0f);
  if (near(q.y0, 0)) wallRun(r.level, true, q.y0, q.y0 - h, q.y0, xa, xb, z0, z1, outer, sem);
  if (near(q.y1, D)) wallRun(r.level, true, q.y1, q.y1, q.y1 + h, xa, xb, z0, z1, outer, sem);
  if (near(q.x0, 0)) wallRun(r.level, false, q.x0, q.x0 - h, q.x0, q.y0, q.y1, z0, z1, outer, sem);
  if (near(q.x1, W)) wallRun(r.level, false, q.x1, q.x1, q.x1 + h, q.y0, q.y1, z0, z1, outer, sem);
}

void HouseBuilder::floorAndCeiling(const PlanRoom& r) {
  const Level& lv = plan_.levels[size_t(r.level)];
  const SemanticIds floorSem{mpcat40Index("floor"), -1, r.index};
  const SemanticIds ceilSem{mpcat40Index("ceiling"), -1, r.index};
  const PlanStairs& st = plan_.stairs;
  const int floorMat = looks_[size_t(r.index)].floor;
  const float uv = floorMat == style_.floorTile ? 1.0f : 2.0f;
  if (r.level == 0) {
    const PlanRect& q = r.rect;
    mb_.addQuad({q.x0, q.y0, lv.floorZ}, {q.x1, q.y0, lv.floorZ}, {q.x1, q.y1, lv.floorZ}, {q.x0, q.y1, lv.floorZ},
                floorMat, floorSem, uv);
  } else {
    // A slab between the ceilings below and this floor, with the stairwell cut out.
    const float bottom = plan_.levels[size_t(r.level) - 1].ceilingZ + 0.02f;
    std::vector<PlanRect> parts{r.rect};
    if (st.present && r.index == st.upperRoom) parts = subtract(r.rect, st.opening());
    for (const auto& p : parts) {
      mb_.addBox(0.5f * (p.x0 + p.x1), 0.5f * (p.y0 + p.y1), bottom, 0.5f * (p.x1 - p.x0), 0.5f * (p.y1 - p.y0),
                 lv.floorZ - bottom, 0, floorMat, floorSem, uv);
    }
  }
  std::vector<PlanRect> parts{shrink(r.rect, h_)};
  if (st.present && r.index == st.room) parts = subtract(parts[0], st.opening());
  for (const auto& p : parts) {
    const float z = lv.ceilingZ;
    mb_.addQuad({p.x0, p.y0, z}, {p.x0, p.y1, z}, {p.x1, p.y1, z}, {p.x1, p.y0, z}, style_.ceiling, ceilSem, 2.0f);
  }
}

}  // namespace justask::scene::house
