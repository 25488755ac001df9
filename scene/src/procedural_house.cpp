// Procedural Matterport-style houses.
//
// Floor plan ("spine" plan): the footprint [0, W] x [0, D] is cut into a band along x (the
// hallway; in two-floor houses a wide stair hall on the ground floor and a gallery hallway
// upstairs) with a strip of rooms on each side, every strip room touching the band. A strip is
// a sequence of modules: a room spanning the strip's depth, kitchen + dining, entry + living, or
// a through room with a column of two small cells (closet in front of an ensuite bathroom,
// toilet in front of a storage closet, ...). The modules are split between the two strips so
// that their lengths can match (every split tried, most even first), then stretched within
// per-type width ranges to one length. One-floor houses add a public wing at x < Wp (living,
// kitchen, dining, entry in one or two rows) that the hallway runs into; when the private rooms
// do not split evenly, the living room (or kitchen + dining) moves from the wing into a strip.
// Two-floor houses stack two identical footprints; the straight staircase runs along the middle
// of the ground-floor band (walkways on both sides) and arrives in the upstairs hallway, whose
// floor has the stairwell opening with a guard railing.
// Doorways: a minimum spanning tree over the rooms' shared walls, weighted by room types
// (closets and ensuites open into their bedroom, kitchen next to dining, everything else off the
// hallway), small rooms attached as leaves, plus a few extra loops between open rooms. Closable
// doorways sit near a corner of the room their leaf opens into, hinged on that side.

#include "justask/scene/procedural_house.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <numeric>
#include <random>
#include <utility>

#include "furniture.h"
#include "justask/core/error.h"
#include "justask/scene/mesh_builder.h"
#include "justask/scene/mpcat40.h"
#include "random.h"
#include "textures.h"

namespace justask::scene {

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kEps = 1e-4f;
constexpr float kDoorHeight = 2.1f;   ///< doorway opening above the floor, m
constexpr float kDoorMargin = 0.25f;  ///< doorway to the ends of its wall segment (centre lines), m
constexpr float kMinDoorMargin = 0.1f;  ///< ... on short segments (a hallway's end), m
constexpr float kMinDoor = 0.9f;      ///< narrowest doorway, m
constexpr float kJamb = 0.04f;        ///< door frame lining, m
constexpr float kWalkway = 0.8f;      ///< width of the walkways kept clear of furniture, m
constexpr float kDoorZone = 1.0f;     ///< depth kept clear in front of a doorway, m

bool near(float a, float b) { return std::abs(a - b) < kEps; }
bool isThrough(char c) { return std::strchr("hslkdefbo", c) != nullptr; }
bool isCirculation(char c) { return c == 'h' || c == 's' || c == 'e'; }
bool isOpenPlan(char c) { return std::strchr("hslkdef", c) != nullptr; }
/// Which side of a doorway its leaf swings into: the more private room.
int privacyRank(char c) {
  switch (c) {
    case 'h': case 's': return 0;
    case 'e': return 1;
    case 'l': case 'k': case 'd': case 'f': return 2;
    case 'o': case 'b': case 'j': return 3;
    default: return 4;  // a, t, c
  }
}

// ---------------------------------------------------------------------------------------------
// Modules of a strip.

/// One slice of a strip module: a room spanning the strip's depth, or a column of two cells.
struct Slice {
  char front = 0;     ///< the room touching the band (or the only room)
  char back = 0;      ///< 0: `front` spans the depth; else the cell on the exterior side
  float lo = 0, nom = 0, hi = 0;  ///< width along the strip, m
  float width = 0;                ///< after stretching, m
  float backLo = 0, backHi = 0;   ///< depth of the back cell, m
  int hostSide = 0;   ///< -1 / +1: the cells belong to the previous / next slice's room
  bool twin = false;
};
using Module = std::vector<Slice>;

/// Width range (along the strip) of a room by its code, metres.
Slice sliceFor(char code, std::mt19937_64& rng) {
  Slice s;
  s.front = code;
  auto set = [&](float lo, float a, float b, float hi) {
    s.lo = lo;
    s.nom = uniform53(rng, a, b);
    s.hi = hi;
  };
  switch (code) {
    case 'b': set(3.0f, 3.2f, 4.0f, 4.9f); break;
    case 'o': set(2.6f, 2.8f, 3.4f, 4.3f); break;
    case 'f': set(3.8f, 4.2f, 5.0f, 6.4f); break;
    case 'l': set(5.0f, 5.2f, 6.2f, 8.0f); break;
    case 'k': set(2.8f, 3.0f, 3.8f, 4.9f); break;
    case 'd': set(3.0f, 3.2f, 3.8f, 4.9f); break;
    case 'e': set(1.8f, 2.0f, 2.4f, 3.1f); break;
    case 'a': set(2.0f, 2.2f, 2.6f, 3.4f); break;
    case 'j': set(1.8f, 1.9f, 2.3f, 3.1f); break;
    case 't': set(1.45f, 1.5f, 1.7f, 2.2f); break;
    case 'c': set(1.45f, 1.5f, 1.75f, 2.2f); break;
    default: set(3.0f, 3.0f, 3.5f, 4.5f); break;
  }
  return s;
}

/// Depth range of a small room as the back cell of a column, metres.
std::pair<float, float> backDepth(char code) {
  switch (code) {
    case 'a': return {2.0f, 2.5f};
    case 'j': return {1.8f, 2.3f};
    default: return {1.45f, 1.8f};  // c, t
  }
}

Slice columnFor(char front, char back, std::mt19937_64& rng) {
  const Slice f = sliceFor(front, rng), b = sliceFor(back, rng);
  Slice s;
  s.front = front;
  s.back = back;
  s.lo = std::max(f.lo, b.lo);
  s.nom = std::max(f.nom, b.nom);
  s.hi = std::min(2.8f, std::max(f.hi, b.hi));
  const auto d = backDepth(back);
  s.backLo = d.first;
  s.backHi = d.second;
  return s;
}

float moduleSum(const Module& m, float Slice::*field) {
  float s = 0;
  for (const auto& x : m) s += x.*field;
  return s;
}

struct StripSums {
  float lo = 0, nom = 0, hi = 0;
};
StripSums sums(const std::vector<Module>& strip) {
  StripSums s;
  for (const auto& m : strip) {
    s.lo += moduleSum(m, &Slice::lo);
    s.nom += moduleSum(m, &Slice::nom);
    s.hi += moduleSum(m, &Slice::hi);
  }
  return s;
}

/// Sets every slice's width so that the strip is `length` long (proportional to the room each
/// slice has to grow or shrink within [lo, hi]; beyond that, proportionally).
void stretch(std::vector<Module>& strip, float length) {
  const StripSums s = sums(strip);
  const float delta = length - s.nom;
  const float room = delta >= 0 ? s.hi - s.nom : s.nom - s.lo;
  const bool within = room >= std::abs(delta) - kEps && room > kEps;
  for (auto& m : strip) {
    for (auto& x : m) {
      if (within) {
        const float r = delta >= 0 ? x.hi - x.nom : x.nom - x.lo;
        x.width = x.nom + delta * r / room;
      } else {
        x.width = x.nom * length / s.nom;
      }
    }
  }
}

/// Modules of a strip's rooms (codes in draw order).
std::vector<Module> makeModules(const std::vector<char>& codes, std::mt19937_64& rng, double twinShare) {
  std::vector<Module> mods;
  std::vector<char> small;
  const bool hasD = std::count(codes.begin(), codes.end(), 'd') > 0;
  const bool hasE = std::count(codes.begin(), codes.end(), 'e') > 0;
  for (char c : codes) {
    if (!isThrough(c)) {
      small.push_back(c);
      continue;
    }
    if ((c == 'd' && hasD) || (c == 'e' && hasE)) continue;  // placed with k / l
    if (c == 'k' && hasD) {
      Module m{sliceFor('k', rng), sliceFor('d', rng)};
      if (chance53(rng, 0.5)) std::swap(m[0], m[1]);
      mods.push_back(m);
    } else if (c == 'l' && hasE) {
      Module m{sliceFor('e', rng), sliceFor('l', rng)};
      if (chance53(rng, 0.5)) std::swap(m[0], m[1]);
      mods.push_back(m);
    } else {
      mods.push_back(Module{sliceFor(c, rng)});
    }
  }
  std::vector<bool> hasColumn(mods.size(), false);
  // First slice (module, slice) whose room is one of `prefs` (in preference order).
  auto findHost = [&](const char* prefs) -> std::pair<int, int> {
    for (const char* p = prefs; *p; ++p) {
      for (size_t m = 0; m < mods.size(); ++m) {
        if (hasColumn[m]) continue;
        for (size_t s = 0; s < mods[m].size(); ++s) {
          if (mods[m][s].front == *p && mods[m][s].back == 0) return {int(m), int(s)};
        }
      }
    }
    return {-1, -1};
  };
  auto take = [&](const char* prefs) -> char {
    for (const char* p = prefs; *p; ++p) {
      auto it = std::find(small.begin(), small.end(), *p);
      if (it != small.end()) {
        small.erase(it);
        return *p;
      }
    }
    return 0;
  };
  // A column goes next to its host slice, at an end of the module (never between kitchen and
  // dining or entry and living).
  auto attach = [&](Slice col, std::pair<int, int> host) {
    Module& m = mods[size_t(host.first)];
    const bool first = host.second == 0, last = host.second + 1 == int(m.size());
    const bool after = last && (!first || chance53(rng, 0.5));
    col.hostSide = after ? -1 : +1;
    m.insert(m.begin() + host.second + (after ? 1 : 0), col);
    hasColumn[size_t(host.first)] = true;
  };
  // Closets: off a bedroom, with an ensuite bathroom behind them or a small room in front.
  while (take("c")) {
    auto host = findHost("bofl");
    Slice col;
    if (char p = take("a")) {
      col = columnFor('c', p, rng);
    } else if (char q = take("jtc")) {
      col = columnFor(q, 'c', rng);
    } else {
      col = sliceFor('c', rng);
    }
    if (host.first >= 0) {
      attach(col, host);
    } else {
      mods.push_back(Module{col});
      hasColumn.push_back(true);
    }
  }
  // Toilets: a powder room in front of a storage closet or laundry, off a living area or
  // office; alone (it would span the strip's depth) it becomes a bathroom.
  while (take("t")) {
    auto host = findHost("olfekdb");
    const char back = host.first >= 0 ? take("cj") : 0;
    if (back) {
      attach(columnFor('t', back, rng), host);
    } else {
      small.push_back('a');
    }
  }
  for (char c : small) mods.push_back(Module{sliceFor(c, rng)});
  // Twin bedrooms side by side (the paper's ambiguity).
  std::vector<size_t> plain;
  for (size_t m = 0; m < mods.size(); ++m) {
    if (mods[m].size() == 1 && mods[m][0].front == 'b' && mods[m][0].back == 0) plain.push_back(m);
  }
  if (plain.size() >= 2 && chance53(rng, twinShare)) {
    Slice a = mods[plain[0]][0];
    a.nom = 0.5f * (a.nom + mods[plain[1]][0].nom);
    a.twin = true;
    mods[plain[0]] = Module{a, a};
    mods.erase(mods.begin() + long(plain[1]));
  }
  return mods;
}

/// One way to split modules between the two strips (bit m of `mask` set = module m goes north)
/// and the strip lengths it allows.
struct Split {
  uint32_t mask = 0;
  float lo = 0, hi = 0, nom = 0;  ///< common length range and the longer nominal length, m
  float imbalance = 0;            ///< difference of the nominal lengths, m
};

/// Every split with both strips non-empty whose length ranges overlap (`relaxed`: any length
/// above 0.8 x the shortest), most even first.
std::vector<Split> splits(const std::vector<Module>& mods, bool relaxed) {
  std::vector<Split> out;
  const size_t n = mods.size();
  if (n < 2 || n > 16) return out;
  for (uint32_t mask = 1; mask + 1 < (1u << n); ++mask) {
    StripSums a, b;
    for (size_t m = 0; m < n; ++m) {
      StripSums& x = (mask >> m) & 1u ? b : a;
      x.lo += moduleSum(mods[m], &Slice::lo);
      x.nom += moduleSum(mods[m], &Slice::nom);
      x.hi += moduleSum(mods[m], &Slice::hi);
    }
    Split s;
    s.mask = mask;
    s.lo = relaxed ? 0.8f * std::max(a.lo, b.lo) : std::max(a.lo, b.lo);
    s.hi = relaxed ? 1e30f : std::min(a.hi, b.hi);
    s.nom = std::max(a.nom, b.nom);
    s.imbalance = std::abs(a.nom - b.nom);
    if (s.lo <= s.hi + kEps) out.push_back(s);
  }
  std::stable_sort(out.begin(), out.end(), [](const Split& x, const Split& y) { return x.imbalance < y.imbalance; });
  return out;
}

void split(const std::vector<Module>& mods, uint32_t mask, std::vector<Module>& south, std::vector<Module>& north) {
  for (size_t m = 0; m < mods.size(); ++m) ((mask >> m) & 1u ? north : south).push_back(mods[m]);
}

bool contains(const std::vector<Module>& strip, char code) {
  for (const auto& m : strip) {
    for (const auto& s : m) {
      if (s.front == code || s.back == code) return true;
    }
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// Room lists.

/// Private rooms (bedrooms and their satellites) of a one-floor house or an upper floor.
std::vector<char> privateRooms(int count, std::mt19937_64& rng, bool upper) {
  std::vector<char> v;
  auto n = [&](char c) { return int(std::count(v.begin(), v.end(), c)); };
  if (count >= 1) v.push_back('b');
  if (count >= 2) v.push_back('a');
  if (upper && count >= 3) v.push_back('b');
  while (int(v.size()) < count) {
    const int nb = n('b');
    const double w[] = {
        nb < 4 ? 3.0 : 0.0,                                  // b
        n('c') < nb ? 2.2 : 0.0,                             // c
        n('o') < (count >= 8 ? 2 : 1) ? 1.4 : 0.0,           // o
        n('j') < 1 ? 1.3 : 0.0,                              // j
        n('a') < 1 + nb / 2 ? 1.3 : 0.0,                     // a
        (!upper && n('t') < 1 && n('a') >= 1) ? 0.6 : 0.0,   // t
        (n('f') < 1 && count >= 6) ? 0.5 : 0.0,              // f
    };
    const char codes[] = {'b', 'c', 'o', 'j', 'a', 't', 'f'};
    double total = 0;
    for (double x : w) total += x;
    if (total <= 0) {
      v.push_back('o');
      continue;
    }
    double r = unit53(rng) * total;
    size_t k = 0;
    while (k + 1 < std::size(w) && r >= w[k]) r -= w[k++];
    v.push_back(codes[k]);
  }
  return v;
}

/// Ground-floor rooms of a two-floor house besides the stairs region.
std::vector<char> groundRooms(int count, std::mt19937_64& rng) {
  std::vector<char> v{'l', 'k', 'd'};
  const char pool[] = {'e', 'o', 'f', 't', 'j', 'a', 'b', 'c'};
  const double weight[] = {1.2, 1.0, 0.8, 1.0, 1.0, 0.6, 0.5, 0.7};
  std::vector<bool> used(std::size(pool), false);
  while (int(v.size()) < count) {
    double total = 0;
    for (size_t k = 0; k < std::size(pool); ++k) total += used[k] ? 0.0 : weight[k];
    if (total <= 0) {
      v.push_back('o');
      continue;
    }
    double r = unit53(rng) * total;
    size_t pick = 0;
    for (size_t k = 0; k < std::size(pool); ++k) {
      if (used[k]) continue;
      pick = k;
      if (r < weight[k]) break;
      r -= weight[k];
    }
    used[pick] = true;
    v.push_back(pool[pick]);
  }
  return v;
}

// ---------------------------------------------------------------------------------------------
// Doorway geometry shared by the floor planner and the house builder (plan coordinates: u along
// the wall, c across it).

constexpr float kLeafThickness = 0.04f;  ///< door leaf, m

bool overlap(const PlanRect& a, const PlanRect& b) {
  return a.x0 < b.x1 - kEps && b.x0 < a.x1 - kEps && a.y0 < b.y1 - kEps && b.y0 < a.y1 - kEps;
}
bool inside(const PlanRect& a, const PlanRect& b) {
  return a.x0 >= b.x0 - kEps && a.y0 >= b.y0 - kEps && a.x1 <= b.x1 + kEps && a.y1 <= b.y1 + kEps;
}
PlanRect shrink(const PlanRect& r, float d) { return {r.x0 + d, r.y0 + d, r.x1 - d, r.y1 - d}; }
PlanRect fromWall(bool alongX, float u0, float u1, float c0, float c1) {
  return alongX ? PlanRect{u0, std::min(c0, c1), u1, std::max(c0, c1)} : PlanRect{std::min(c0, c1), u0, std::max(c0, c1), u1};
}
/// +1 when room rectangle q lies on the + side of the wall line, else -1.
float sideOf(const PlanRect& q, bool alongX, float line) {
  return (alongX ? 0.5f * (q.y0 + q.y1) : 0.5f * (q.x0 + q.x1)) > line ? 1.0f : -1.0f;
}
/// The floor in front of a doorway on room q's side: the doorway's width plus 0.1 m either side,
/// from the wall face `from` to `to` metres into the room.
PlanRect doorZone(const PlanRect& q, bool alongX, float line, float u0, float u1, float h, float from, float to) {
  const float side = sideOf(q, alongX, line);
  return fromWall(alongX, u0 - 0.1f, u1 + 0.1f, line + side * (h + from), line + side * (h + to));
}

/// An open door leaf: hinge (u, c) and unit direction (du, dc) towards its free edge.
struct LeafPose {
  float hingeU = 0, hingeC = 0, du = 0, dc = 0, width = 0;
};
LeafPose leafPose(const PlanDoorway& d, const PlanRect& leafRoom, float wallThickness) {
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
PlanRect leafFootprint(const PlanDoorway& d, const PlanRect& leafRoom, float wallThickness) {
  const LeafPose p = leafPose(d, leafRoom, wallThickness);
  const float tu = p.hingeU + p.du * p.width, tc = p.hingeC + p.dc * p.width;
  return fromWall(d.alongX, std::min(p.hingeU, tu) - 0.05f, std::max(p.hingeU, tu) + 0.05f,
                  std::min(p.hingeC, tc) - 0.05f, std::max(p.hingeC, tc) + 0.05f);
}

// ---------------------------------------------------------------------------------------------
// The floor planner: rooms, doorways, the front door and windows.

struct Adjacency {
  int a = -1, b = -1;
  bool alongX = true;
  float line = 0, s0 = 0, s1 = 0;  ///< shared wall segment (centre lines), m
  float weight = 0;
};

/// Decides a house's floor plan from its options: levels, rooms, doorways, windows, stairs.
class FloorPlanner {
 public:
  FloorPlanner(const HouseOptions& o, std::mt19937_64& rng) : opt_(o), rng_(rng) {}

  HousePlan run() {
    validate();
    const bool two = chance53(rng_, opt_.twoFloorShare) && opt_.maxRooms >= 10;
    const int lo = two ? std::max(opt_.minRooms, 10) : opt_.minRooms;
    const int rooms = uniformInt(rng_, lo, opt_.maxRooms);
    const float c0 = uniform53(rng_, opt_.minCeiling, opt_.maxCeiling);
    const float c1 = uniform53(rng_, opt_.minCeiling, opt_.maxCeiling);
    const float slab = uniform53(rng_, 0.25f, 0.3f);
    for (int attempt = 0; attempt <= kAttempts; ++attempt) {
      relaxed_ = attempt == kAttempts;
      plan_ = HousePlan{};
      plan_.scan = opt_.scan.empty() ? defaultScanName(opt_.seed) : opt_.scan;
      plan_.wallThickness = opt_.wallThickness;
      plan_.levels.push_back(Level{0, 0.0f, c0});
      if (two) plan_.levels.push_back(Level{1, c0 + slab, c0 + slab + c1});
      cell_.clear();
      const bool ok = two ? layoutTwoFloors(rooms) : layoutOneFloor(rooms);
      if (ok && placeDoorways() && validRooms()) {
        placeFrontDoor();
        placeWindows();
        return plan_;
      }
    }
    throw Error("procedural house " + plan_.scan + ": no valid floor plan (internal error)");
  }

 private:
  static constexpr int kAttempts = 40;

  void validate() const {
    auto bad = [](const std::string& m) { throw InvalidArgument("house options: " + m); };
    if (opt_.minRooms < 5) bad("minRooms must be at least 5, got " + std::to_string(opt_.minRooms));
    if (opt_.maxRooms > 20) bad("maxRooms must be at most 20, got " + std::to_string(opt_.maxRooms));
    if (opt_.minRooms > opt_.maxRooms) {
      bad("minRooms (" + std::to_string(opt_.minRooms) + ") exceeds maxRooms (" + std::to_string(opt_.maxRooms) + ")");
    }
    if (!(opt_.twoFloorShare >= 0 && opt_.twoFloorShare <= 1)) bad("twoFloorShare must be in [0, 1]");
    if (!(opt_.wallThickness >= 0.08f && opt_.wallThickness <= 0.2f)) bad("wallThickness must be in [0.08, 0.2] m");
    if (!(opt_.minCeiling >= 2.3f && opt_.maxCeiling <= 3.5f && opt_.minCeiling <= opt_.maxCeiling)) {
      bad("ceiling heights must satisfy 2.3 <= minCeiling <= maxCeiling <= 3.5 m");
    }
    if (!(opt_.doorLeafShare >= 0 && opt_.doorLeafShare <= 1)) bad("doorLeafShare must be in [0, 1]");
    if (!(opt_.ambiguityShare >= 0 && opt_.ambiguityShare <= 1)) bad("ambiguityShare must be in [0, 1]");
  }

  int addRoom(char code, int level, PlanRect r, int cellKind) {
    PlanRoom room;
    room.index = int(plan_.rooms.size());
    room.code = code;
    room.level = level;
    room.rect = r;
    plan_.rooms.push_back(room);
    cell_.push_back(cellKind);
    return room.index;
  }

  float stripDepth(const std::vector<Module>& a, const std::vector<Module>& b) {
    const bool living = contains(a, 'l') || contains(b, 'l') || contains(a, 'f') || contains(b, 'f');
    return living ? uniform53(rng_, 4.2f, 4.8f) : uniform53(rng_, 3.5f, 4.4f);
  }

  /// Lays a strip's modules along x from x0, y in [y0, y1]; the band is at y1 (south strip) or
  /// at y0 (north strip).
  void layStrip(std::vector<Module>& strip, int level, float x0, float y0, float y1, bool bandAtY1) {
    float x = x0;
    const float depth = y1 - y0;
    for (auto& m : strip) {
      std::vector<int> sliceRoom(m.size(), -1);
      std::vector<std::vector<int>> cells(m.size());
      for (size_t k = 0; k < m.size(); ++k) {
        const Slice& s = m[k];
        const float xa = x, xb = x + s.width;
        x = xb;
        if (s.back == 0) {
          const int r = addRoom(s.front, level, {xa, y0, xb, y1}, 0);
          sliceRoom[k] = r;
          cells[k].push_back(r);
          continue;
        }
        const float bd = std::clamp(uniform53(rng_, s.backLo, s.backHi), 1.45f, std::max(1.45f, depth - 1.45f));
        int f, b;
        if (bandAtY1) {
          f = addRoom(s.front, level, {xa, y0 + bd, xb, y1}, 1);
          b = addRoom(s.back, level, {xa, y0, xb, y0 + bd}, 2);
        } else {
          f = addRoom(s.front, level, {xa, y0, xb, y1 - bd}, 1);
          b = addRoom(s.back, level, {xa, y1 - bd, xb, y1}, 2);
        }
        cells[k] = {f, b};
      }
      for (size_t k = 0; k < m.size(); ++k) {
        if (m[k].hostSide == 0) continue;
        const long h = long(k) + m[k].hostSide;
        if (h < 0 || h >= long(m.size()) || sliceRoom[size_t(h)] < 0) continue;
        for (int c : cells[k]) plan_.rooms[size_t(c)].partner = sliceRoom[size_t(h)];
      }
      std::vector<int> twins;
      for (size_t k = 0; k < m.size(); ++k) {
        if (m[k].twin && sliceRoom[k] >= 0) twins.push_back(sliceRoom[k]);
      }
      if (twins.size() == 2) {
        plan_.rooms[size_t(twins[0])].twin = twins[1];
        plan_.rooms[size_t(twins[1])].twin = twins[0];
      }
    }
  }

  // One floor: public wing [0, Wp] x [0, D], hallway band and strips at x in [Wp, W]. When the
  // private rooms do not split evenly into two strips, the kitchen (+ dining) module moves from
  // the wing into a strip, next to the wing; failing that, one strip with the hallway along the
  // exterior.
  bool layoutOneFloor(int rooms) {
    std::vector<char> pub{'l', 'k'};
    if (rooms >= 7 || chance53(rng_, 0.5)) pub.push_back('d');
    if (rooms >= 9 && chance53(rng_, 0.5)) pub.push_back('e');
    const bool hasD = std::count(pub.begin(), pub.end(), 'd') > 0;
    const bool hasE = std::count(pub.begin(), pub.end(), 'e') > 0;
    const int privateCount = rooms - int(pub.size()) - 1;
    const std::vector<char> priv = privateRooms(privateCount, rng_, false);
    std::vector<Module> mods = makeModules(priv, rng_, opt_.ambiguityShare);
    Module kd{sliceFor('k', rng_)};
    if (hasD) kd.push_back(sliceFor('d', rng_));
    if (chance53(rng_, 0.5)) std::reverse(kd.begin(), kd.end());
    Module le{sliceFor('l', rng_)};
    if (hasE) {
      if (chance53(rng_, 0.5)) le.insert(le.begin(), sliceFor('e', rng_)); else le.push_back(sliceFor('e', rng_));
    }
    // Variant 0: the private rooms alone in the strips; 1: the living room (+ entry) joins them
    // and kitchen / dining form the wing's two rows; 2: kitchen (+ dining) joins them.
    std::vector<Module> south, north;
    int moved = -1;
    float length = 0;
    for (int variant = 0; variant < 3 && moved < 0; ++variant) {
      if (variant == 1 && !hasD) continue;
      std::vector<Module> all = mods;
      if (variant == 1) all.insert(all.begin(), le);
      if (variant == 2) all.insert(all.begin(), kd);
      const auto options = splits(all, relaxed_);
      if (options.empty()) continue;
      south.clear();
      north.clear();
      split(all, options[0].mask, south, north);
      length = std::clamp(options[0].nom, options[0].lo, options[0].hi);
      moved = variant;
      // A moved module (module 0) leads its strip, next to the wing.
      shuffleVector(rng_, south, moved > 0 && !(options[0].mask & 1u) ? 1 : 0);
      shuffleVector(rng_, north, moved > 0 && (options[0].mask & 1u) ? 1 : 0);
    }
    const bool twoStrips = moved >= 0;
    if (!twoStrips) {
      south = mods;
      north.clear();
      shuffleVector(rng_, south, 0);
      length = sums(south).nom;
    }
    stretch(south, length);
    if (twoStrips) stretch(north, length);
    const float hw = uniform53(rng_, 1.2f, 1.5f);
    const float dS = stripDepth(south, {});
    const float dN = twoStrips ? stripDepth(north, {}) : 0.0f;
    const float D = dS + hw + dN;
    // Public wing rows (a row boundary on a band edge, so that the hallway meets one room).
    struct Row {
      float y0, y1;
      std::vector<char> codes;
    };
    std::vector<Row> rows;
    auto codesOf = [](const Module& m) {
      std::vector<char> v;
      for (const auto& x : m) v.push_back(x.front);
      return v;
    };
    if (twoStrips) {
      std::vector<std::vector<char>> two;  // deeper row first
      if (moved == 0) {
        two = {codesOf(le), codesOf(kd)};
      } else if (moved == 1) {
        two = {{'k'}, {'d'}};
        if (chance53(rng_, 0.5)) std::swap(two[0], two[1]);
      } else {
        two = {{'l'}};
        if (hasE) two = {{'l'}, {'e'}};
      }
      if (two.size() == 1) {
        rows.push_back(Row{0, D, two[0]});
      } else {
        const float yb = chance53(rng_, 0.5) ? dS : dS + hw;
        const bool firstSouth = yb >= D - yb;
        rows.push_back(Row{0, yb, firstSouth ? two[0] : two[1]});
        rows.push_back(Row{yb, D, firstSouth ? two[1] : two[0]});
      }
    } else {
      // One row: living next to dining next to kitchen, the entry at the living room's end.
      std::vector<char> row{'l'};
      if (hasD) row.push_back('d');
      row.push_back('k');
      if (chance53(rng_, 0.5)) std::reverse(row.begin(), row.end());
      if (hasE) {
        if (row.front() == 'l') row.insert(row.begin(), 'e'); else row.push_back('e');
      }
      rows.push_back(Row{0, D, row});
    }
    auto area = [&](char c) {
      switch (c) {
        case 'l': return uniform53(rng_, 22.0f, 30.0f);
        case 'k': return hasD ? uniform53(rng_, 11.0f, 15.0f) : uniform53(rng_, 15.0f, 20.0f);
        case 'd': return uniform53(rng_, 11.0f, 14.0f);
        default: return uniform53(rng_, 4.5f, 6.5f);  // e
      }
    };
    std::vector<std::vector<float>> need(rows.size());
    float wing = moved == 1 ? 3.0f : 4.2f;
    for (size_t r = 0; r < rows.size(); ++r) {
      const float depth = rows[r].y1 - rows[r].y0;
      float sum = 0;
      for (char c : rows[r].codes) {
        const float minW = c == 'l' ? (depth < 5.0f ? 5.0f : 4.2f) : c == 'k' ? 2.8f : c == 'd' ? 3.0f : 1.8f;
        const float w = std::max(minW, area(c) / depth);
        need[r].push_back(w);
        sum += w;
      }
      wing = std::max(wing, sum);
    }
    for (size_t r = 0; r < rows.size(); ++r) {
      const float sum = std::accumulate(need[r].begin(), need[r].end(), 0.0f);
      float x = 0;
      for (size_t k = 0; k < rows[r].codes.size(); ++k) {
        const float w = k + 1 == rows[r].codes.size() ? wing - x : need[r][k] * wing / sum;
        addRoom(rows[r].codes[k], 0, {x, rows[r].y0, x + w, rows[r].y1}, 0);
        x += w;
      }
    }
    const float W = wing + length;
    plan_.width = W;
    plan_.depth = D;
    addRoom('h', 0, {wing, dS, W, dS + hw}, 0);
    layStrip(south, 0, wing, 0, dS, true);
    if (twoStrips) layStrip(north, 0, wing, dS + hw, D, false);
    return true;
  }

  // Two floors: identical footprints; the ground-floor band is the stair hall, the upper band
  // the hallway around the stairwell.
  bool layoutTwoFloors(int rooms) {
    const int upperCount = std::max(3, (rooms - 2) / 2);
    const int groundCount = rooms - 2 - upperCount;
    const std::vector<char> ground = groundRooms(groundCount, rng_);
    const std::vector<char> upper = privateRooms(upperCount, rng_, true);
    std::vector<Module> gMods = makeModules(ground, rng_, 0.0);
    std::vector<Module> uMods = makeModules(upper, rng_, opt_.ambiguityShare);
    // The staircase.
    const float h = 0.5f * opt_.wallThickness;
    const float H = plan_.levels[1].floorZ;
    PlanStairs st;
    st.present = true;
    st.risers = int(std::ceil(H / 0.19f));
    st.rise = H / float(st.risers);
    st.tread = uniform53(rng_, 0.28f, 0.30f);
    const float laneW = uniform53(rng_, 1.0f, 1.2f);
    const float walk = uniform53(rng_, 0.95f, 1.1f);
    const float run = float(st.risers - 1) * st.tread;
    const float landing = 1.0f;
    const float minLength = 2 * h + 2 * landing + run + 0.2f;
    // The most even pair of splits whose lengths agree (and fit the stairs).
    const auto gs = splits(gMods, relaxed_), us = splits(uMods, relaxed_);
    const Split* bg = nullptr;
    const Split* bu = nullptr;
    float bestCost = 1e30f, length = 0;
    for (const auto& g : gs) {
      for (const auto& u : us) {
        const float lo = std::max({g.lo, u.lo, minLength}), hi = std::min(g.hi, u.hi);
        if (lo > hi + kEps) continue;
        const float len = std::clamp(std::max(g.nom, u.nom), lo, hi);
        const float cost = g.imbalance + u.imbalance + 0.5f * (len - std::min(g.nom, u.nom));
        if (cost < bestCost - 1e-5f) {
          bestCost = cost;
          bg = &g;
          bu = &u;
          length = len;
        }
      }
    }
    if (!bg) return false;
    std::vector<Module> gS, gN, uS, uN;
    split(gMods, bg->mask, gS, gN);
    split(uMods, bu->mask, uS, uN);
    for (auto* s : {&gS, &gN, &uS, &uN}) {
      shuffleVector(rng_, *s, 0);
      stretch(*s, length);
    }
    const float dS = stripDepth(gS, uS);
    const float dN = stripDepth(gN, uN);
    const float bw = laneW + 2 * walk + opt_.wallThickness;
    const float D = dS + bw + dN;
    plan_.width = length;
    plan_.depth = D;
    st.room = addRoom('s', 0, {0, dS, length, dS + bw}, 0);
    layStrip(gS, 0, 0, 0, dS, true);
    layStrip(gN, 0, 0, dS + bw, D, false);
    st.upperRoom = addRoom('h', 1, {0, dS, length, dS + bw}, 0);
    layStrip(uS, 1, 0, 0, dS, true);
    layStrip(uN, 1, 0, dS + bw, D, false);
    const float yc = dS + 0.5f * bw;
    st.y0 = yc - 0.5f * laneW;
    st.y1 = yc + 0.5f * laneW;
    st.x0 = uniform53(rng_, h + landing + 0.1f, length - h - landing - 0.1f - run);
    plan_.stairs = st;
    return true;
  }

  // -------------------------------------------------------------------------------------------
  // Doorways.

  std::vector<Adjacency> adjacencies() const {
    std::vector<Adjacency> out;
    const auto& R = plan_.rooms;
    for (size_t i = 0; i < R.size(); ++i) {
      for (size_t j = i + 1; j < R.size(); ++j) {
        if (R[i].level != R[j].level) continue;
        const PlanRect& a = R[i].rect;
        const PlanRect& b = R[j].rect;
        Adjacency adj;
        adj.a = int(i);
        adj.b = int(j);
        if (near(a.y1, b.y0) || near(a.y0, b.y1)) {
          adj.alongX = true;
          adj.line = near(a.y1, b.y0) ? a.y1 : a.y0;
          adj.s0 = std::max(a.x0, b.x0);
          adj.s1 = std::min(a.x1, b.x1);
        } else if (near(a.x1, b.x0) || near(a.x0, b.x1)) {
          adj.alongX = false;
          adj.line = near(a.x1, b.x0) ? a.x1 : a.x0;
          adj.s0 = std::max(a.y0, b.y0);
          adj.s1 = std::min(a.y1, b.y1);
        } else {
          continue;
        }
        if (adj.s1 - adj.s0 < kMinDoor + 2 * kMinDoorMargin) continue;
        adj.weight = weight(int(i), int(j));
        out.push_back(adj);
      }
    }
    std::stable_sort(out.begin(), out.end(), [](const Adjacency& x, const Adjacency& y) { return x.weight < y.weight; });
    return out;
  }

  /// Preference of a doorway between two rooms (lower is better).
  float weight(int i, int j) const {
    const char a = plan_.rooms[size_t(i)].code, b = plan_.rooms[size_t(j)].code;
    auto is = [&](char x, char y) { return (a == x && b == y) || (a == y && b == x); };
    float w = 8.0f;
    if (is('k', 'd')) {
      w = 0.2f;
    } else if (is('l', 'd') || is('l', 'e')) {
      w = 0.3f;
    } else if (is('f', 'l') || is('f', 'k') || is('f', 'd')) {
      w = 0.6f;
    } else if (is('l', 'k')) {
      w = 0.9f;
    } else if (a == 'h' || a == 's' || b == 'h' || b == 's') {
      const char o = (a == 'h' || a == 's') ? b : a;
      w = (o == 'h' || o == 's') ? 0.5f : o == 'c' ? 4.0f : o == 'k' ? 1.4f : (o == 'l' || o == 'e') ? 0.8f : 1.0f;
    } else if (is('e', 'd') || is('e', 'k') || is('e', 'o') || is('e', 'f')) {
      w = 1.5f;
    } else if (is('c', 'b')) {
      w = 0.4f;
    } else if (is('a', 'b')) {
      w = 2.0f;
    } else if (is('o', 'l') || is('o', 'f')) {
      w = 2.0f;
    } else if (is('j', 'k')) {
      w = 1.2f;
    } else if (is('t', 'l') || is('t', 'e') || is('t', 'f') || is('t', 'o')) {
      w = 2.5f;
    }
    // Closets and back cells open into the room they belong to.
    const PlanRoom& ri = plan_.rooms[size_t(i)];
    const PlanRoom& rj = plan_.rooms[size_t(j)];
    const bool partners = ri.partner == j || rj.partner == i;
    if (partners) {
      const int cellI = cell_[size_t(i)], cellJ = cell_[size_t(j)];
      const bool closet = a == 'c' || b == 'c';
      const bool backCell = cellI == 2 || cellJ == 2;
      if (closet || backCell) w = std::min(w, 0.4f) * 0.1f;
    }
    return w;
  }

  float doorWidth(char a, char b) {
    if (isOpenPlan(a) && isOpenPlan(b)) return uniform53(rng_, 1.0f, 1.2f);
    const char* small = "catj";
    if (std::strchr(small, a) || std::strchr(small, b)) return kMinDoor;
    return uniform53(rng_, 0.9f, 1.0f);
  }

  bool placeDoorways() {
    const auto adj = adjacencies();
    const auto& R = plan_.rooms;
    const size_t n = R.size();
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
      while (parent[size_t(x)] != x) x = parent[size_t(x)] = parent[size_t(parent[size_t(x)])];
      return x;
    };
    std::vector<bool> used(adj.size(), false);
    auto unite = [&](size_t e) {
      const int a = find(adj[e].a), b = find(adj[e].b);
      if (a == b) return false;
      parent[size_t(a)] = b;
      used[e] = true;
      return true;
    };
    // Through rooms first, then everything (in case small rooms are needed as passages: rare).
    for (size_t e = 0; e < adj.size(); ++e) {
      if (isThrough(R[size_t(adj[e].a)].code) && isThrough(R[size_t(adj[e].b)].code)) unite(e);
    }
    auto throughConnected = [&]() {
      for (int level = 0; level < int(plan_.levels.size()); ++level) {
        int root = -1;
        for (size_t i = 0; i < n; ++i) {
          if (R[i].level != level || !isThrough(R[i].code)) continue;
          if (root < 0) root = find(int(i));
          if (find(int(i)) != root) return false;
        }
      }
      return true;
    };
    if (!throughConnected()) {
      for (size_t e = 0; e < adj.size(); ++e) unite(e);
    }
    // Small rooms as leaves: each off its best neighbour that is already connected.
    for (bool progress = true; progress;) {
      progress = false;
      for (size_t i = 0; i < n; ++i) {
        bool attached = false;
        for (size_t e = 0; e < adj.size(); ++e) {
          if (used[e] && (adj[e].a == int(i) || adj[e].b == int(i))) attached = true;
        }
        if (attached || isThrough(R[i].code)) continue;
        for (size_t e = 0; e < adj.size(); ++e) {
          if (adj[e].a != int(i) && adj[e].b != int(i)) continue;
          const int other = adj[e].a == int(i) ? adj[e].b : adj[e].a;
          if (!isThrough(R[size_t(other)].code)) {
            bool otherAttached = false;
            for (size_t f = 0; f < adj.size(); ++f) {
              if (used[f] && (adj[f].a == other || adj[f].b == other)) otherAttached = true;
            }
            if (!otherAttached) continue;
          }
          if (unite(e)) {
            progress = true;
            break;
          }
        }
      }
    }
    // Every level connected.
    for (int level = 0; level < int(plan_.levels.size()); ++level) {
      int root = -1;
      for (size_t i = 0; i < n; ++i) {
        if (R[i].level != level) continue;
        if (root < 0) root = find(int(i));
        if (find(int(i)) != root) return false;
      }
    }
    // A few extra loops between open rooms.
    int extra = 0;
    for (size_t e = 0; e < adj.size() && extra < 2; ++e) {
      if (used[e] || adj[e].weight > 1.5f) continue;
      if (!isThrough(R[size_t(adj[e].a)].code) || !isThrough(R[size_t(adj[e].b)].code)) continue;
      if (chance53(rng_, 0.35)) {
        used[e] = true;
        ++extra;
      }
    }
    for (size_t e = 0; e < adj.size(); ++e) {
      if (used[e]) makeDoorway(adj[e]);
    }
    placeTwinDoorways();
    settleLeaves();
    return true;
  }

  /// Open leaves must stay inside their room and off the other doorways' clear zones and the
  /// other leaves: else the hinge moves to the other jamb, else the doorway has no leaf.
  void settleLeaves() {
    const float t = opt_.wallThickness, h = 0.5f * t;
    std::vector<std::pair<int, PlanRect>> placed;  // (room, leaf footprint)
    for (size_t i = 0; i < plan_.doorways.size(); ++i) {
      PlanDoorway& d = plan_.doorways[i];
      if (!d.leaf || d.leafRoom < 0) continue;
      const PlanRect& L = plan_.rooms[size_t(d.leafRoom)].rect;
      bool ok = false;
      for (int attempt = 0; attempt < 2 && !ok; ++attempt) {
        if (attempt == 1) d.hingeAtU0 = !d.hingeAtU0;
        const PlanRect f = leafFootprint(d, L, t);
        ok = inside(f, shrink(L, h - 0.02f));
        for (size_t j = 0; j < plan_.doorways.size() && ok; ++j) {
          const PlanDoorway& e = plan_.doorways[j];
          if (j == i || e.level != d.level || (e.roomA != d.leafRoom && e.roomB != d.leafRoom)) continue;
          ok = !overlap(f, doorZone(L, e.alongX, e.line, e.u0, e.u1, h, 0.0f, kDoorZone));
        }
        for (const auto& [room, g] : placed) ok = ok && (room != d.leafRoom || !overlap(f, g));
      }
      if (ok) {
        placed.push_back({d.leafRoom, leafFootprint(d, L, t)});
      } else {
        d.leaf = false;
      }
    }
  }

  void makeDoorway(const Adjacency& a) {
    const PlanRoom& A = plan_.rooms[size_t(a.a)];
    const PlanRoom& B = plan_.rooms[size_t(a.b)];
    PlanDoorway d;
    d.level = A.level;
    d.roomA = a.a;
    d.roomB = a.b;
    d.alongX = a.alongX;
    d.line = a.line;
    const float len = a.s1 - a.s0;
    const float margin = std::min(kDoorMargin, 0.5f * (len - kMinDoor));
    const float w = std::min(doorWidth(A.code, B.code), len - 2 * margin);
    d.height = kDoorHeight;
    const bool open = isOpenPlan(A.code) && isOpenPlan(B.code);
    const bool wet = std::strchr("at", A.code) || std::strchr("at", B.code);
    d.leafRoom = privacyRank(B.code) > privacyRank(A.code) ? a.b : a.a;
    // A closable doorway sits near a corner of the room its leaf opens into, hinged on that
    // side, so that the open leaf stands along the wall meeting it.
    const PlanRect& L = plan_.rooms[size_t(d.leafRoom)].rect;
    const bool cornerLo = near(a.s0, a.alongX ? L.x0 : L.y0), cornerHi = near(a.s1, a.alongX ? L.x1 : L.y1);
    const float slack = len - 2 * margin - w;
    if (!open && (cornerLo || cornerHi)) {
      const bool lo = cornerLo && (!cornerHi || chance53(rng_, 0.5));
      const float jitter = uniform53(rng_, 0.0f, std::min(0.2f, slack));
      d.u0 = lo ? a.s0 + margin + jitter : a.s1 - margin - jitter - w;
      d.hingeAtU0 = lo;
    } else {
      d.u0 = uniform53(rng_, a.s0 + margin, a.s1 - margin - w);
      d.hingeAtU0 = chance53(rng_, 0.5);
    }
    d.u1 = d.u0 + w;
    d.leaf = !open && margin >= kDoorMargin - kEps &&
             chance53(rng_, wet ? std::max(opt_.doorLeafShare, 0.85) : opt_.doorLeafShare);
    d.openAngle = uniform53(rng_, 80.0f, 95.0f) * kPi / 180.0f;
    plan_.doorways.push_back(d);
  }

  /// Twin bedrooms: their doorways to the band side by side at their shared wall, alike.
  void placeTwinDoorways() {
    for (const auto& r : plan_.rooms) {
      if (r.twin < 0 || r.twin < r.index) continue;
      const PlanRoom& t = plan_.rooms[size_t(r.twin)];
      PlanDoorway* dr = nullptr;
      PlanDoorway* dt = nullptr;
      for (auto& d : plan_.doorways) {
        const int other = d.roomA == r.index ? d.roomB : d.roomB == r.index ? d.roomA : -2;
        const int otherT = d.roomA == t.index ? d.roomB : d.roomB == t.index ? d.roomA : -2;
        if (other >= 0 && isCirculation(plan_.rooms[size_t(other)].code)) dr = &d;
        if (otherT >= 0 && isCirculation(plan_.rooms[size_t(otherT)].code)) dt = &d;
      }
      if (!dr || !dt || !dr->alongX || !dt->alongX || !near(dr->line, dt->line)) continue;
      const bool rWest = r.rect.x1 <= t.rect.x0 + kEps;
      const float xm = rWest ? r.rect.x1 : r.rect.x0;
      const float w = dr->u1 - dr->u0;
      PlanDoorway* west = rWest ? dr : dt;
      PlanDoorway* east = rWest ? dt : dr;
      west->u1 = xm - 0.3f;
      west->u0 = west->u1 - w;
      east->u0 = xm + 0.3f;
      east->u1 = east->u0 + w;
      east->leaf = west->leaf;
      east->openAngle = west->openAngle;
      west->hingeAtU0 = false;  // hinges at the shared wall: mirror images
      east->hingeAtU0 = true;
    }
  }

  bool validRooms() const {
    for (const auto& r : plan_.rooms) {
      bool any = false;
      for (const auto& d : plan_.doorways) any = any || d.roomA == r.index || d.roomB == r.index;
      if (!any) return false;
    }
    return true;
  }

  // -------------------------------------------------------------------------------------------
  // Exterior openings.

  struct Edge {
    bool alongX;
    float line, s0, s1;
  };
  /// Exterior walls of a room: edges on the footprint boundary.
  std::vector<Edge> exteriorEdges(const PlanRoom& r) const {
    std::vector<Edge> e;
    const PlanRect& q = r.rect;
    if (near(q.y0, 0)) e.push_back({true, q.y0, q.x0, q.x1});
    if (near(q.y1, plan_.depth)) e.push_back({true, q.y1, q.x0, q.x1});
    if (near(q.x0, 0)) e.push_back({false, q.x0, q.y0, q.y1});
    if (near(q.x1, plan_.width)) e.push_back({false, q.x1, q.y0, q.y1});
    std::stable_sort(e.begin(), e.end(), [](const Edge& a, const Edge& b) { return a.s1 - a.s0 > b.s1 - b.s0; });
    return e;
  }

  void placeFrontDoor() {
    int room = -1;
    for (char want : {'e', 'l'}) {
      for (const auto& r : plan_.rooms) {
        if (room < 0 && r.level == 0 && r.code == want) room = r.index;
      }
    }
    if (room < 0) return;
    const auto edges = exteriorEdges(plan_.rooms[size_t(room)]);
    if (edges.empty()) return;
    const Edge& e = edges.front();
    const float w = 1.0f;
    if (e.s1 - e.s0 < w + 1.0f) return;
    PlanDoorway d;
    d.level = 0;
    d.roomA = room;
    d.roomB = -1;
    d.alongX = e.alongX;
    d.line = e.line;
    d.u0 = uniform53(rng_, e.s0 + 0.5f, e.s1 - 0.5f - w);
    d.u1 = d.u0 + w;
    d.height = kDoorHeight;
    d.leaf = true;
    d.leafRoom = -1;
    plan_.doorways.push_back(d);
  }

  void placeWindows() {
    for (const auto& r : plan_.rooms) {
      if (r.code == 'c') continue;
      const Level& lv = plan_.levels[size_t(r.level)];
      const float ceiling = lv.ceilingZ - lv.floorZ;
      const bool wet = r.code == 'a' || r.code == 't';
      const bool big = r.code == 'l' || r.code == 'f' || r.code == 'd';
      const bool band = r.code == 'h' || r.code == 's';
      const auto edges = exteriorEdges(r);
      for (size_t k = 0; k < edges.size(); ++k) {
        const Edge& e = edges[k];
        if (k > 0 && !big && !band && !chance53(rng_, 0.5)) continue;
        float a = e.s0 + 0.45f, b = e.s1 - 0.45f;
        // Keep clear of the front door.
        for (const auto& d : plan_.doorways) {
          if (d.roomB >= 0 || d.roomA != r.index || d.alongX != e.alongX || !near(d.line, e.line)) continue;
          if (d.u0 - a > b - d.u1) {
            b = std::min(b, d.u0 - 0.35f);
          } else {
            a = std::max(a, d.u1 + 0.35f);
          }
        }
        const float usable = b - a;
        if (usable < (wet ? 0.6f : 0.9f)) continue;
        int count = 1;
        if (big && usable > 3.6f) count = 2;
        if (band && e.alongX) count = std::max(1, int(usable / 3.0f));
        const float part = usable / float(count);
        for (int i = 0; i < count; ++i) {
          float w = wet ? uniform53(rng_, 0.6f, 0.8f) : uniform53(rng_, 1.0f, 1.8f);
          w = std::min(w, part - 0.2f);
          if (w < 0.55f) continue;
          const float c0 = a + part * (float(i) + 0.5f);
          const float jitter = std::min(0.15f, 0.5f * (part - w) - 0.05f);
          const float c = c0 + (jitter > 0 ? uniform53(rng_, -jitter, jitter) : 0.0f);
          PlanWindow win;
          win.level = r.level;
          win.room = r.index;
          win.alongX = e.alongX;
          win.line = e.line;
          win.u0 = c - 0.5f * w;
          win.u1 = c + 0.5f * w;
          win.head = std::min(kDoorHeight + 0.05f, ceiling - 0.25f);
          win.sill = wet ? 1.3f : r.code == 'k' ? 1.05f : uniform53(rng_, 0.8f, 0.95f);
          plan_.windows.push_back(win);
        }
      }
    }
  }

  const HouseOptions& opt_;
  std::mt19937_64& rng_;
  HousePlan plan_;
  std::vector<int> cell_;  ///< per room: 0 spans its strip, 1 front cell, 2 back cell
  bool relaxed_ = false;
};

// ---------------------------------------------------------------------------------------------
// Geometry.

/// The hole a doorway or window cuts in the wall runs of its level: along the wall u0..u1,
/// heights zb..zt absolute.
struct WallCutout {
  int level;
  bool alongX;
  float line, u0, u1, zb, zt;
};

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

Rect toRect(const PlanRect& r) { return Rect{r.x0, r.y0, r.x1, r.y1}; }

bool clipTo(PlanRect& r, const PlanRect& bound) {
  r = {std::max(r.x0, bound.x0), std::max(r.y0, bound.y0), std::min(r.x1, bound.x1), std::min(r.y1, bound.y1)};
  return r.x1 > r.x0 + kEps && r.y1 > r.y0 + kEps;
}

Vec3f cross(const Vec3f& a, const Vec3f& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/// A box with centre c, right-handed unit axes u, v (w = u x v) and half sizes.
void addOrientedBox(MeshBuilder& mb, const Vec3f& c, const Vec3f& u, const Vec3f& v, float hu, float hv, float hw,
                    int material, const SemanticIds& sem) {
  const Vec3f w = cross(u, v);
  auto at = [&](float su, float sv, float sw) {
    return Vec3f{c.x + su * hu * u.x + sv * hv * v.x + sw * hw * w.x, c.y + su * hu * u.y + sv * hv * v.y + sw * hw * w.y,
                 c.z + su * hu * u.z + sv * hv * v.z + sw * hw * w.z};
  };
  // Faces +u, +v, +w and their opposites, counter-clockwise seen from outside.
  mb.addQuad(at(1, -1, -1), at(1, 1, -1), at(1, 1, 1), at(1, -1, 1), material, sem);
  mb.addQuad(at(-1, -1, 1), at(-1, 1, 1), at(-1, 1, -1), at(-1, -1, -1), material, sem);
  mb.addQuad(at(1, 1, -1), at(-1, 1, -1), at(-1, 1, 1), at(1, 1, 1), material, sem);
  mb.addQuad(at(1, -1, 1), at(-1, -1, 1), at(-1, -1, -1), at(1, -1, -1), material, sem);
  mb.addQuad(at(-1, -1, 1), at(1, -1, 1), at(1, 1, 1), at(-1, 1, 1), material, sem);
  mb.addQuad(at(-1, 1, -1), at(1, 1, -1), at(1, -1, -1), at(-1, -1, -1), material, sem);
}

/// Builds a house's geometry and metadata from its plan: walls, floors, ceilings, doorways,
/// windows, stairs and furniture.
class HouseBuilder {
 public:
  HouseBuilder(const HousePlan& plan, const HouseOptions& opt, std::mt19937_64& rng, Scene& scene)
      : plan_(plan), opt_(opt), rng_(rng), s_(scene), mb_(scene), h_(0.5f * plan.wallThickness) {}

  void run() {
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

 private:
  struct Look {
    int wall = 0, floor = 0;
  };

  int pick(const std::vector<int>& v, int fallback) {
    if (v.empty()) return fallback;
    return pickOne(rng_, v);
  }

  void chooseLooks() {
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

  void collectCutouts() {
    for (const auto& d : plan_.doorways) {
      const float fz = plan_.levels[size_t(d.level)].floorZ;
      cutouts_.push_back({d.level, d.alongX, d.line, d.u0, d.u1, fz, fz + d.height});
    }
    for (const auto& w : plan_.windows) {
      const float fz = plan_.levels[size_t(w.level)].floorZ;
      cutouts_.push_back({w.level, w.alongX, w.line, w.u0, w.u1, fz + w.sill, fz + w.head});
    }
  }

  float wallTop(int level) const {
    if (level + 1 < int(plan_.levels.size())) return plan_.levels[size_t(level) + 1].floorZ;
    return plan_.levels[size_t(level)].ceilingZ;
  }

  void metadata() {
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

  /// A wall run on centre line `line`, occupying [c0, c1] across it and [a, b] along it, from z0
  /// to z1, with this level's openings cut out.
  void wallRun(int level, bool alongX, float line, float c0, float c1, float a, float b, float z0, float z1,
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

  void walls(const PlanRoom& r) {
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

  void floorAndCeiling(const PlanRoom& r) {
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

  int addObject(int room, const char* category, const Vec3f& c, const Vec3f& a0, const Vec3f& a1, const Vec3f& half) {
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

  /// An axis-aligned box given along / across a wall (u along, c across), heights absolute.
  void wallBox(bool alongX, float u0, float u1, float c0, float c1, float z0, float z1, int material,
               const SemanticIds& sem) {
    if (u1 - u0 < 1e-3f || c1 - c0 < 1e-3f || z1 - z0 < 1e-3f) return;
    if (alongX) {
      mb_.addBox(0.5f * (u0 + u1), 0.5f * (c0 + c1), z0, 0.5f * (u1 - u0), 0.5f * (c1 - c0), z1 - z0, 0, material, sem);
    } else {
      mb_.addBox(0.5f * (c0 + c1), 0.5f * (u0 + u1), z0, 0.5f * (c1 - c0), 0.5f * (u1 - u0), z1 - z0, 0, material, sem);
    }
  }

  Vec3f planPoint(bool alongX, float u, float c, float z) const { return alongX ? Vec3f{u, c, z} : Vec3f{c, u, z}; }

  void doorway(const PlanDoorway& d) {
    const float fz = plan_.levels[size_t(d.level)].floorZ;
    const float t = plan_.wallThickness;
    const int doorCat = mpcat40Index("door");
    int obj = -1;
    const float leafW = d.u1 - d.u0 - 2 * kJamb - 0.01f;
    const float leafH = d.height - kJamb - 0.02f;
    const float leafT = kLeafThickness;
    const int room = d.leafRoom >= 0 ? d.leafRoom : d.roomA;
    Vec3f leafC, ax0, ax1;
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
        yaw = std::atan2(dir.y, dir.x);
      }
      ax0 = {std::cos(yaw), std::sin(yaw), 0};
      ax1 = {-std::sin(yaw), std::cos(yaw), 0};
      obj = addObject(room, "door", leafC, ax0, ax1, {0.5f * leafW, 0.5f * leafT, 0.5f * leafH});
      const SemanticIds leafSem{doorCat, obj, room};
      mb_.addBox(leafC.x, leafC.y, fz + 0.01f, 0.5f * leafW, 0.5f * leafT, leafH, yaw, style_.door, leafSem);
      // Lever handles on both faces, near the free edge, 1 m above the floor.
      const float along = 0.5f * leafW - 0.07f;
      for (float sgn : {-1.0f, 1.0f}) {
        auto at = [&](float a, float b) {
          return Vec3f{leafC.x + a * ax0.x + b * ax1.x, leafC.y + a * ax0.y + b * ax1.y, fz + 1.0f};
        };
        const Vec3f up{0, 0, 1};
        const Vec3f n{sgn * ax1.x, sgn * ax1.y, 0};
        const Vec3f t = cross(n, up);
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

  void window(const PlanWindow& w) {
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

  /// A railing run along x (alongX) or y at across-coordinates [c0, c1], from u0 to u1, standing
  /// on z0: posts, balusters, a bottom rail and a top rail.
  void guardRail(bool alongX, float u0, float u1, float c0, float c1, float z0, int material, const SemanticIds& sem) {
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

  void stairs() {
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
      const Vec3f mid{0.5f * (bottom.x + top.x), yc, 0.5f * (bottom.z + top.z)};
      const float len = std::hypot(top.x - bottom.x, top.z - bottom.z);
      const Vec3f u{(top.x - bottom.x) / len, 0, (top.z - bottom.z) / len};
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

  // -------------------------------------------------------------------------------------------
  // Furniture.

  void furnish() {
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

  const HousePlan& plan_;
  const HouseOptions& opt_;
  std::mt19937_64& rng_;
  Scene& s_;
  MeshBuilder mb_;
  float h_;
  HouseStyle style_;
  std::vector<Look> looks_;
  std::vector<WallCutout> cutouts_;
};

}  // namespace

std::string defaultScanName(uint64_t seed) { return "house" + std::to_string(seed); }

HousePlan planHouse(const HouseOptions& options) {
  std::mt19937_64 rng(options.seed);
  return FloorPlanner(options, rng).run();
}

std::shared_ptr<const Scene> generateHouse(const HouseOptions& options) {
  std::mt19937_64 rng(options.seed);
  const HousePlan plan = FloorPlanner(options, rng).run();
  auto scene = std::make_shared<Scene>();
  scene->name = plan.scan;
  scene->source = plan.scan + " (procedural house, seed " + std::to_string(options.seed) + ")";
  HouseBuilder(plan, options, rng, *scene).run();
  scene->finalize();
  return scene;
}

}  // namespace justask::scene
