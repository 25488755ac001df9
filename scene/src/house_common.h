#pragma once
// Constants, room-type predicates and doorway geometry shared by the floor planner and the
// house builder of the procedural houses (plan coordinates: u along a wall, c across it).

#include <algorithm>
#include <cmath>
#include <cstring>

#include "justask/scene/procedural_house.h"

namespace justask::scene::house {

constexpr float kPi = 3.14159265358979f;
constexpr float kEps = 1e-4f;
constexpr float kDoorHeight = 2.1f;   ///< doorway opening above the floor, m
constexpr float kDoorMargin = 0.25f;  ///< doorway to the ends of its wall segment (centre lines), m
constexpr float kMinDoorMargin = 0.1f;  ///< ... on short segments (a hallway's end), m
constexpr float kMinDoor = 0.9f;      ///< narrowest doorway, m
constexpr float kJamb = 0.04f;        ///< door frame lining, m
constexpr float kWalkway = 0.8f;      ///< width of the walkways kept clear of furniture, m
constexpr float kDoorZone = 1.0f;     ///< depth kept clear in front of a doorway, m

inline bool near(float a, float b) { return std::abs(a - b) < kEps; }
inline bool isThrough(char c) { return std::strchr("hslkdefbo", c) != nullptr; }
inline bool isCirculation(char c) { return c == 'h' || c == 's' || c == 'e'; }
inline bool isOpenPlan(char c) { return std::strchr("hslkdef", c) != nullptr; }
/// Which side of a doorway its leaf swings into: the more private room.
inline int privacyRank(char c) {
  switch (c) {
    case 'h': case 's': return 0;
    case 'e': return 1;
    case 'l': case 'k': case 'd': case 'f': return 2;
    case 'o': case 'b': case 'j': return 3;
    default: return 4;  // a, t, c
  }
}

// Doorway geometry.

constexpr float kLeafThickness = 0.04f;  ///< door leaf, m

inline bool overlap(const PlanRect& a, const PlanRect& b) {
  return a.x0 < b.x1 - kEps && b.x0 < a.x1 - kEps && a.y0 < b.y1 - kEps && b.y0 < a.y1 - kEps;
}
inline bool inside(const PlanRect& a, const PlanRect& b) {
  return a.x0 >= b.x0 - kEps && a.y0 >= b.y0 - kEps && a.x1 <= b.x1 + kEps && a.y1 <= b.y1 + kEps;
}
inline PlanRect shrink(const PlanRect& r, float d) { return {r.x0 + d, r.y0 + d, r.x1 - d, r.y1 - d}; }
inline PlanRect fromWall(bool alongX, float u0, float u1, float c0, float c1) {
  return alongX ? PlanRect{u0, std::min(c0, c1), u1, std::max(c0, c1)} : PlanRect{std::min(c0, c1), u0, std::max(c0, c1), u1};
}
/// +1 when room rectangle q lies on the + side of the wall line, else -1.
inline float sideOf(const PlanRect& q, bool alongX, float line) {
  return (alongX ? 0.5f * (q.y0 + q.y1) : 0.5f * (q.x0 + q.x1)) > line ? 1.0f : -1.0f;
}
/// The floor in front of a doorway on room q's side: the doorway's width plus 0.1 m either side,
/// from the wall face `from` to `to` metres into the room.
inline PlanRect doorZone(const PlanRect& q, bool alongX, float line, float u0, float u1, float h, float from, float to) {
  const float side = sideOf(q, alongX, line);
  return fromWall(alongX, u0 - 0.1f, u1 + 0.1f, line + side * (h + from), line + side * (h + to));
}

/// An open door leaf: hinge (u, c) and unit direction (du, dc) towards its free edge.
struct LeafPose {
  float hingeU = 0, hingeC = 0, du = 0, dc = 0, width = 0;
};
inline LeafPose leafPose(const PlanDoorway& d, const PlanRect& leafRoom, float wallThickness) {
  LeafPose p;
  const float side = sideOf(leafRoom, d.alongX, d.line);
  p.width = d.u1 - d.u0 - 2 * kJamb - 0.01f;
  p.hingeU = d.hingeAtU0 ? d.u0 + kJamb : d.u1 - kJamb;
  p.hingeC = d.line + side * (0.5f * wallThickness + 0.5f * kLeafThickness);
  p.du = (d.hingeAtU0 ? 1.0f : -1.0f) * std::cos(d.openAngle);
  p.dc = side * std::sin(d.openAngle);
  return p;
}
/// The floor an open leaf covers, with 5 cm to spare.
inline PlanRect leafFootprint(const PlanDoorway& d, const PlanRect& leafRoom, float wallThickness) {
  const LeafPose p = leafPose(d, leafRoom, wallThickness);
  const float tu = p.hingeU + p.du * p.width, tc = p.hingeC + p.dc * p.width;
  return fromWall(d.alongX, std::min(p.hingeU, tu) - 0.05f, std::max(p.hingeU, tu) + 0.05f,
                  std::min(p.hingeC, tc) - 0.05f, std::max(p.hingeC, tc) + 0.05f);
}

}  // namespace justask::scene::house
