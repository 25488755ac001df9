#pragma once
// Where the furniture of one room may go: wall slots and free spots that stay out of the
// keepClear areas, off other furniture and the openings, and keep the floor walkable.

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "furniture.h"
#include "furniture_geometry.h"

namespace justask::scene::furniture {

/// How an object meets the room: what it must keep away from.
enum class Mount {
  Low,      ///< stands on the floor, at most about 1 m high: may stand below windows
  Tall,     ///< stands on the floor and rises above window sills
  Wall,     ///< hangs on a wall above the floor
  Ceiling,  ///< hangs from the ceiling
};

struct Occupied {
  Rect foot;
  float z0, z1;  ///< above the floor, metres
};

/// The free floor the robot can roll on: 10 cm cells, blocked within robotRadius of furniture
/// and of the walls (except in keepClear areas, which reach through the doorways).
class WalkGrid {
 public:
  WalkGrid(const RoomSpace& room);

  /// Whether blocking `foot` (and everything already placed) keeps the keepClear areas
  /// connected, makes no pockets of floor and leaves a fair share of it.
  bool allows(const Rect& foot) const;
  void block(const Rect& foot) { mark(blocked_, foot); }

 private:
  static constexpr float kCell = 0.1f;
  struct Stats {
    bool ok = true;
    int main = 0, stray = 0;
  };
  float cx(int i) const { return room_.interior.x0 + (float(i) + 0.5f) * kCell; }
  float cy(int j) const { return room_.interior.y0 + (float(j) + 0.5f) * kCell; }

  void mark(std::vector<uint8_t>& b, const Rect& f) const;

  Stats stats(const std::vector<uint8_t>& b) const;

  const RoomSpace& room_;
  float r_;
  int nx_ = 1, ny_ = 1;
  std::vector<uint8_t> blocked_;
  std::vector<std::vector<int>> seeds_;
  int strayStart_ = 0, mainStart_ = 0;
};

/// A place found for an object against a wall.
struct Slot {
  Frame frame;  ///< origin at the footprint centre, on the floor
  Rect foot;
  int wall = 0;
  float t = 0;  ///< along the wall, metres from its start
};

struct WallSpec {
  float hx = 0.5f, hy = 0.3f;  ///< local half extents: along the wall, away from it
  float z0 = 0, z1 = 1;        ///< height range above the floor
  float gap = 0.02f;           ///< from the wall
  Mount mount = Mount::Low;
  enum Pref { Any, Corner, Center, Near } pref = Any;
  float nearT = 0;       ///< for Near
  int wall = -1;         ///< this wall only (-1: any)
  bool longestFirst = false;
};

/// A doorway or window seen from inside the room being furnished: the wall it is in, its span
/// along that wall and the thin strip of floor in front of it.
struct RoomOpening {
  int wall = 0;
  float a = 0, b = 0;
  Rect strip;
  bool door = false;
};

/// Where the furniture of one room may go: its occupied boxes, openings and walkable floor.
class FurniturePlanner {
 public:
  FurniturePlanner(const RoomSpace& room);

  float height() const { return room_.ceilingZ - room_.floorZ; }
  float wallLength(int w) const {
    const Rect& in = room_.interior;
    return (w % 2 == 0) ? in.x1 - in.x0 : in.y1 - in.y0;
  }
  /// Along-wall coordinate of the world point (x, y) for wall w.
  float alongT(int w, float x, float y) const;
  Frame wallFrame(int w, float t, float hy, float gap) const;

  /// Whether an object with footprint `foot` and heights z0..z1 (above the floor) may go there.
  bool fits(const Rect& foot, float z0, float z1, Mount mount) const;
  void occupy(const Rect& foot, float z0, float z1, Mount mount);

  std::optional<Slot> findWall(const WallSpec& spec, std::mt19937_64& rng) const;

  /// A free spot for a free-standing object of local half extents (hx, hy) facing `q`
  /// quarter turns, searched outwards from (x, y).
  std::optional<Slot> findFree(float x, float y, float hx, float hy, int q, float z1, float reach) const;

  const std::vector<RoomOpening>& openings() const { return openings_; }
  const RoomSpace& room() const { return room_; }

 private:
  void addOpening(const Rect& r, bool isWindow);

  const RoomSpace& room_;
  WalkGrid walk_;
  std::vector<Occupied> occupied_;
  std::vector<RoomOpening> openings_;
};

}  // namespace justask::scene::furniture
