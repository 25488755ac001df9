#pragma once
// Procedural Matterport-style houses: a floor plan of 6 to 14 rooms on one or two levels, walls
// with doorways (some with open door leaves) and windows, floors, ceilings, a straight staircase
// with railings in two-floor houses, room / level metadata and furniture. Deterministic from the
// seed. Frame: z-up, metres; the footprint is [0, width] x [0, depth], the ground floor at z = 0.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "justask/scene/scene.h"

namespace justask::scene {

struct HouseOptions {
  uint64_t seed = 1;
  std::string scan;               ///< scan id; "" = defaultScanName(seed)
  int minRooms = 6;               ///< rooms per house, hallways and the stairs region included (at least 6)
  int maxRooms = 14;              ///< at most 20; two-floor houses need at least 10
  double twoFloorShare = 0.25;    ///< probability of a two-floor house, in [0, 1]
  float wallThickness = 0.12f;    ///< metres, 0.1 to 0.15
  float minCeiling = 2.5f;        ///< ceiling height above the floor, metres
  float maxCeiling = 2.8f;        ///< metres
  double doorLeafShare = 0.6;     ///< share of closable doorways that get a door leaf standing open
  double ambiguityShare = 0.35;   ///< probability of twin bedrooms with doorways side by side (when two bedrooms share a row)
  bool furnish = true;            ///< false: architecture only (for quick tests)
};

/// An axis-aligned rectangle in the floor plane, metres, x0 < x1 and y0 < y1.
struct PlanRect {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// A room of the plan. Its rectangle runs along the wall centre lines; the rooms of a level
/// tile the footprint.
struct PlanRoom {
  int index = 0;
  char code = '-';   ///< Matterport region code ('b' bedroom, 's' stairs, ...)
  int level = 0;
  PlanRect rect;     ///< wall centre lines, metres
  int partner = -1;  ///< the room a closet / ensuite cell belongs to, -1 none
  int twin = -1;     ///< a deliberately similar room next to this one, -1 none
};

/// An opening in a wall: a doorway between two rooms of a level, or the front door in an
/// exterior wall (roomB = -1, closed leaf).
struct PlanDoorway {
  int level = 0;
  int roomA = -1, roomB = -1;
  bool alongX = true;    ///< the wall runs along x (centre line y = line) or along y (x = line)
  float line = 0;        ///< wall centre line, metres
  float u0 = 0, u1 = 0;  ///< opening along the wall, metres (width u1 - u0, 0.9 to 1.2)
  float height = 2.1f;   ///< metres above the floor
  bool leaf = false;     ///< a door leaf hangs in it
  int leafRoom = -1;     ///< room the open leaf stands in (-1: closed front door)
  bool hingeAtU0 = true; ///< hinge side
  float openAngle = 0;   ///< radians from closed
};

/// A window in an exterior wall.
struct PlanWindow {
  int level = 0;
  int room = -1;
  bool alongX = true;
  float line = 0;          ///< wall centre line (the footprint edge), metres
  float u0 = 0, u1 = 0;    ///< along the wall, metres
  float sill = 0, head = 0;  ///< metres above the floor
};

/// The straight staircase of a two-floor house: it climbs along +x in the lower level's
/// stairs region, from the first riser at x0 to the upper floor's edge at x1().
struct PlanStairs {
  bool present = false;
  int room = -1;       ///< stairs region ('s', level 0)
  int upperRoom = -1;  ///< level-1 room whose floor has the stairwell opening
  float x0 = 0;        ///< first riser, metres
  float y0 = 0, y1 = 0;  ///< the lane, metres (width 1.0 to 1.2)
  int risers = 0;      ///< the last one ends at the upper floor
  float rise = 0;      ///< metres, 0.17 to 0.19
  float tread = 0;     ///< metres, 0.28 to 0.30
  float x1() const { return x0 + float(risers - 1) * tread; }
  /// The stairwell opening in the upper floor (= the run), metres.
  PlanRect opening() const { return {x0, y0, x1(), y1}; }
};

/// The floor plan of a house (what planHouse() decides before any geometry).
struct HousePlan {
  std::string scan;
  float width = 0, depth = 0;  ///< footprint, metres
  float wallThickness = 0;     ///< metres
  std::vector<Level> levels;
  std::vector<PlanRoom> rooms;  ///< level 0 first
  std::vector<PlanDoorway> doorways;
  std::vector<PlanWindow> windows;
  PlanStairs stairs;
};

/// "house<seed>", e.g. "house7".
std::string defaultScanName(uint64_t seed);
/// The floor plan generateHouse() builds for these options (cheap: no geometry).
/// Throws InvalidArgument on bad options.
HousePlan planHouse(const HouseOptions& options);
/// The house: Scene::name = scan, levels, rooms (polygon = the room's rectangle, counter-
/// clockwise; box floor to ceiling, the stairs region up to the upper floor), objects (door
/// leaves, windows, the staircase, railings, furniture), triangles with mpcat40 semantics.
std::shared_ptr<const Scene> generateHouse(const HouseOptions& options);

}  // namespace justask::scene
