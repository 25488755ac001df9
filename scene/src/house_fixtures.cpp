// The house builder of the procedural houses: doorways (frames, open or closed door leaves
// with handles), windows, and the staircase with its balustrades and the stairwell's railing.

#include "house_builder.h"

#include <algorithm>
#include <cmath>

#include "house_common.h"
#include "justask/scene/mpcat40.h"

namespace justask::scene::house {

namespace {

/// A box with centre c, right-handed unit axes u, v (w = u x v) and half sizes.
void addOrientedBox(MeshBuilder& mb, const Vec3f& c, const Vec3f& u, const Vec3f& v, float hu, float hv, float hw,
                    int material, const SemanticIds& sem) {
  const Vec3f w = u.cross(v);
  auto at = [&](float su, float sv, float sw) {
    return Vec3f{c.x() + su * hu * u.x() + sv * hv * v.x() + sw * hw * w.x(), c.y() + su * hu * u.y() + sv * hv * v.y() + sw * hw * w.y(),
                 c.z() + su * hu * u.z() + sv * hv * v.z() + sw * hw * w.z()};
  };
  // Faces +u, +v, +w and their opposites, counter-clockwise seen from outside.
  mb.addQuad(at(1, -1, -1), at(1, 1, -1), at(1, 1, 1), at(1, -1, 1), material, sem);
  mb.addQuad(at(-1, -1, 1), at(-1, 1, 1), at(-1, 1, -1), at(-1, -1, -1), material, sem);
  mb.addQuad(at(1, 1, -1), at(-1, 1, -1), at(-1, 1, 1), at(1, 1, 1), material, sem);
  mb.addQuad(at(1, -1, 1), at(-1, -1, 1), at(-1, -1, -1), at(1, -1, -1), material, sem);
  mb.addQuad(at(-1, -1, 1), at(1, -1, 1), at(1, 1, 1), at(-1, 1, 1), material, sem);
  mb.addQuad(at(-1, 1, -1), at(1, 1, -1), at(1, -1, -1), at(-1, -1, -1), material, sem);
}

}  // namespace

int HouseBuilder::addObject(int room, const char* category, const Vec3f& c, const Vec3f& a0, const Vec3f& a1, const Vec3f& half) {
  SceneObject o;
  o.index = int(s_.objects.size());
  o.room = room;
  o.category = mpcat40Index(category);
  o.categoryName = category;
  o.center = c;
  o.axis0 = a0;
  o.axis1 = a1;
  o.halfSize = half;
  s_.objects.push_back(o);
  return o.index;
}

void HouseBuilder::wallBox(bool alongX, float u0, float u1, float c0, float c1, float z0, float z1, int material,
                           const SemanticIds& sem) {
  if (u1 - u0 < 1e-3f || c1 - c0 < 1e-3f || z1 - z0 < 1e-3f) return;
  if (alongX) {
    mb_.addBox(0.5f * (u0 + u1), 0.5f * (c0 + c1), z0, 0.5f * (u1 - u0), 0.5f * (c1 - c0), z1 - z0, 0, material, sem);
  } else {
    mb_.addBox(0.5f * (c0 + c1), 0.5f * (u0 + u1), z0, 0.5f * (c1 - c0), 0.5f * (u1 - u0), z1 - z0, 0, material, sem);
  }
}

void HouseBuilder::doorway(const PlanDoorway& d) {
  const float fz = plan_.levels[size_t(d.level)].floorZ;
  const float t = plan_.wallThickness;
  const int doorCat = mpcat40Index("door");
  int obj = -1;
  const float leafW = d.u1 - d.u0 - 2 * kJamb - 0.01f;
  const float leafH = d.height - kJamb - 0.02f;
  const float leafT = kLeafThickness;
  const int room = d.leafRoom >= 0 ? d.leafRoom : d.roomA;
  Vec3f leafC = Vec3f::Zero(), ax0 = Vec3f::Zero(), ax1 = Vec3f::Zero();
  float yaw = 0;
  if (d.leaf) {
    if (d.leafRoom < 0) {
      // Closed (front door): in the wall plane.
      const float uc = 0.5f * (d.u0 + d.u1);
      leafC = planPoint(d.alongX, uc, d.line, fz + 0.01f + 0.5f * leafH);
      yaw = d.alongX ? 0.0f : 0.5f * kPi;
    } else {
      const LeafPose lp = leafPose(d, plan_.rooms[size_t(d.leafRoom)].rect, t);
      const float cu = lp.hingeU + lp.du * 0.5f * leafW, cc = lp.hingeC + lp.dc * 0.5f * leafW;
      leafC = planPoint(d.alongX, cu, cc, fz + 0.01f + 0.5f * leafH);
      const Vec3f dir = planPoint(d.alongX, lp.du, lp.dc, 0);
      yaw = std::atan2(dir.y(), dir.x());
    }
    ax0 = {std::cos(yaw), std::sin(yaw), 0};
    ax1 = {-std::sin(yaw), std::cos(yaw), 0};
    obj = addObject(room, "door", leafC, ax0, ax1, {0.5f * leafW, 0.5f * leafT, 0.5f * leafH});
    const SemanticIds leafSem{doorCat, obj, room};
    mb_.addBox(leafC.x(), leafC.y(), fz + 0.01f, 0.5f * leafW, 0.5f * leafT, leafH, yaw, style_.door, leafSem);
    // Lever handles on both faces, near the free edge, 1 m above the floor.
    const float along = 0.5f * leafW - 0.07f;
    for (float sgn : {-1.0f, 1.0f}) {
      auto at = [&](float a, float b) {
        return Vec3f{leafC.x() + a * ax0.x() + b * ax1.x(), leafC.y() + a * ax0.y() + b * ax1.y(), fz + 1.0f};
      };
      const Vec3f up{0, 0, 1};
      const Vec3f n{sgn * ax1.x(), sgn * ax1.y(), 0};
      const Vec3f t = n.cross(up);
      addOrientedBox(mb_, at(along, sgn * (0.5f * leafT + 0.006f)), n, t, 0.006f, 0.025f, 0.035f, style_.metal, leafSem);
      addOrientedBox(mb_, at(along - 0.045f, sgn * (0.5f * leafT + 0.05f)), t, up, 0.06f, 0.009f, 0.009f, style_.metal,
                     leafSem);
      addOrientedBox(mb_, at(along, sgn * (0.5f * leafT + 0.03f)), n, t, 0.025f, 0.008f, 0.008f, style_.metal, leafSem);
    }
  }
  // Frame: two jambs and a head lining the opening.
  const SemanticIds frameSem{doorCat, obj, room};
  const float c0 = d.line - 0.5f * t - 0.015f, c1 = d.line + 0.5f * t + 0.015f;
  wallBox(d.alongX, d.u0, d.u0 + kJamb, c0, c1, fz, fz + d.height, style_.doorFrame, frameSem);
  wallBox(d.alongX, d.u1 - kJamb, d.u1, c0, c1, fz, fz + d.height, style_.doorFrame, frameSem);
  wallBox(d.alongX, d.u0 + kJamb, d.u1 - kJamb, c0, c1, fz + d.height - kJamb, fz + d.height, style_.doorFrame,
          frameSem);
}

void HouseBuilder::window(const PlanWindow& w) {
  const float fz = plan_.levels[size_t(w.level)].floorZ;
  const float zb = fz + w.sill, zt = fz + w.head;
  const float t = plan_.wallThickness;
  const float uc = 0.5f * (w.u0 + w.u1);
  const Vec3f c = planPoint(w.alongX, uc, w.line, 0.5f * (zb + zt));
  const Vec3f a0 = w.alongX ? Vec3f{1, 0, 0} : Vec3f{0, 1, 0};
  const Vec3f a1 = w.alongX ? Vec3f{0, 1, 0} : Vec3f{-1, 0, 0};
  const int obj = addObject(w.room, "window", c, a0, a1, {0.5f * (w.u1 - w.u0), 0.5f * t, 0.5f * (zt - zb)});
  const SemanticIds sem{mpcat40Index("window"), obj, w.room};
  const float f = 0.05f;
  const float c0 = w.line - 0.5f * t - 0.02f, c1 = w.line + 0.5f * t + 0.02f;
  wallBox(w.alongX, w.u0, w.u0 + f, c0, c1, zb, zt, style_.windowFrame, sem);
  wallBox(w.alongX, w.u1 - f, w.u1, c0, c1, zb, zt, style_.windowFrame, sem);
  wallBox(w.alongX, w.u0 + f, w.u1 - f, c0 - 0.03f, c1 + 0.03f, zb, zb + f, style_.windowFrame, sem);
  wallBox(w.alongX, w.u0 + f, w.u1 - f, c0, c1, zt - f, zt, style_.windowFrame, sem);
  if (w.u1 - w.u0 > 1.2f) wallBox(w.alongX, uc - 0.025f, uc + 0.025f, w.line - 0.03f, w.line + 0.03f, zb + f, zt - f,
                                  style_.windowFrame, sem);
  wallBox(w.alongX, w.u0 + f, w.u1 - f, w.line - 0.006f, w.line + 0.006f, zb + f, zt - f, style_.windowGlass, sem);
}

void HouseBuilder::guardRail(bool alongX, float u0, float u1, float c0, float c1, float z0, int material, const SemanticIds& sem) {
  const float top = 1.0f;
  wallBox(alongX, u0, u1, c0 - 0.01f, c1 + 0.01f, z0 + top - 0.05f, z0 + top, material, sem);
  wallBox(alongX, u0, u1, c0, c1, z0 + 0.08f, z0 + 0.12f, material, sem);
  const int n = std::max(2, int(std::round((u1 - u0) / 0.12f)) + 1);
  for (int i = 0; i < n; ++i) {
    const float u = u0 + (u1 - u0) * float(i) / float(n - 1);
    const float hw = (i == 0 || i == n - 1) ? 0.03f : 0.012f;
    const float ua = std::clamp(u - hw, u0, u1 - 2 * hw), ub = ua + 2 * hw;
    const float cm = 0.5f * (c0 + c1);
    wallBox(alongX, ua, ub, cm - hw, cm + hw, z0, z0 + top - 0.05f, material, sem);
  }
}

void HouseBuilder::stairs() {
  const PlanStairs& st = plan_.stairs;
  const float H = plan_.levels[1].floorZ;
  const float x0 = st.x0, x1 = st.x1();
  const int stairsCat = mpcat40Index("stairs");
  const int railCat = mpcat40Index("railing");
  const int obj = addObject(st.room, "stairs", {0.5f * (x0 + x1), 0.5f * (st.y0 + st.y1), 0.5f * H}, {1, 0, 0}, {0, 1, 0},
                            {0.5f * (x1 - x0), 0.5f * (st.y1 - st.y0), 0.5f * H});
  const SemanticIds sem{stairsCat, obj, st.room};
  for (int k = 1; k < st.risers; ++k) {
    const float xa = x0 + float(k - 1) * st.tread;
    mb_.addBox(xa + 0.5f * st.tread, 0.5f * (st.y0 + st.y1), 0, 0.5f * st.tread, 0.5f * (st.y1 - st.y0),
               float(k) * st.rise, 0, style_.stairs, sem, 1.0f);
  }
  // Balustrades on both sides of the flight: a post on every tread and a sloped handrail.
  const float railH = 0.9f;
  for (int side = 0; side < 2; ++side) {
    const float yc = side == 0 ? st.y0 + 0.035f : st.y1 - 0.035f;
    const Vec3f bottom{x0, yc, 0.5f * st.rise + railH}, top{x1, yc, (float(st.risers) - 0.5f) * st.rise + railH};
    const Vec3f mid{0.5f * (bottom.x() + top.x()), yc, 0.5f * (bottom.z() + top.z())};
    const float len = std::hypot(top.x() - bottom.x(), top.z() - bottom.z());
    const Vec3f u{(top.x() - bottom.x()) / len, 0, (top.z() - bottom.z()) / len};
    const int r = addObject(st.room, "railing", mid, u, {0, 1, 0}, {0.5f * len, 0.035f, 0.5f * railH});
    const SemanticIds rs{railCat, r, st.room};
    addOrientedBox(mb_, mid, u, {0, 1, 0}, 0.5f * len, 0.03f, 0.025f, style_.railing, rs);
    for (int k = 1; k < st.risers; ++k) {
      const float xc = x0 + (float(k) - 0.5f) * st.tread;
      mb_.addBox(xc, yc, float(k) * st.rise, 0.015f, 0.015f, railH, 0, style_.railing, rs);
    }
    mb_.addBox(x0 - 0.04f, yc, 0, 0.04f, 0.04f, railH + 0.6f * st.rise + 0.1f, 0, style_.railing, rs);
  }
  // Guard railing around the stairwell upstairs (the top end stays open).
  const float ga = x0 - 0.05f;
  const Vec3f gc{0.5f * (ga + x1), 0.5f * (st.y0 + st.y1), H + 0.5f};
  const int g = addObject(st.upperRoom, "railing", gc, {1, 0, 0}, {0, 1, 0},
                          {0.5f * (x1 - ga), 0.5f * (st.y1 - st.y0) + 0.05f, 0.5f});
  const SemanticIds gs{railCat, g, st.upperRoom};
  guardRail(true, ga, x1, st.y0 - 0.05f, st.y0, H, style_.railing, gs);
  guardRail(true, ga, x1, st.y1, st.y1 + 0.05f, H, style_.railing, gs);
  guardRail(false, st.y0 - 0.05f, st.y1 + 0.05f, ga, x0, H, style_.railing, gs);
}

}  // namespace justask::scene::house
