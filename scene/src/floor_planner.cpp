// The floor planner of the procedural houses: levels and rooms (the strips and the public
// wing of one-floor houses, the two floors and the staircase of two-floor houses).

#include "floor_planner.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "house_common.h"
#include "justask/core/error.h"
#include "random.h"

namespace justask::scene::house {

HousePlan FloorPlanner::run() {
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

void FloorPlanner::validate() const {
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

int FloorPlanner::addRoom(char code, int level, PlanRect r, int cellKind) {
  PlanRoom room;
  room.index = int(plan_.rooms.size());
  room.code = code;
  room.level = level;
  room.rect = r;
  plan_.rooms.push_back(room);
  cell_.push_back(cellKind);
  return room.index;
}

float FloorPlanner::stripDepth(const std::vector<Module>& a, const std::vector<Module>& b) {
  const bool living = contains(a, 'l') || contains(b, 'l') || contains(a, 'f') || contains(b, 'f');
  return living ? uniform53(rng_, 4.2f, 4.8f) : uniform53(rng_, 3.5f, 4.4f);
}

void FloorPlanner::layStrip(std::vector<Module>& strip, int level, float x0, float y0, float y1, bool bandAtY1) {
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

bool FloorPlanner::layoutOneFloor(int rooms) {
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

bool FloorPlanner::layoutTwoFloors(int rooms) {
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

}  // namespace justask::scene::house
