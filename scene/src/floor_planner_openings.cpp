// The floor planner of the procedural houses: doorways (a spanning tree over the rooms' shared
// walls, open leaves settled), the front door and the windows.

#include "floor_planner.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <utility>

#include "house_common.h"
#include "random.h"

namespace justask::scene::house {

std::vector<Adjacency> FloorPlanner::adjacencies() const {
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

float FloorPlanner::weight(int i, int j) const {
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

float FloorPlanner::doorWidth(char a, char b) {
  if (isOpenPlan(a) && isOpenPlan(b)) return uniform53(rng_, 1.0f, 1.2f);
  const char* small = "catj";
  if (std::strchr(small, a) || std::strchr(small, b)) return kMinDoor;
  return uniform53(rng_, 0.9f, 1.0f);
}

bool FloorPlanner::placeDoorways() {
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

void FloorPlanner::settleLeaves() {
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

void FloorPlanner::makeDoorway(const Adjacency& a) {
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

void FloorPlanner::placeTwinDoorways() {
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

bool FloorPlanner::validRooms() const {
  for (const auto& r : plan_.rooms) {
    bool any = false;
    for (const auto& d : plan_.doorways) any = any || d.roomA == r.index || d.roomB == r.index;
    if (!any) return false;
  }
  return true;
}

std::vector<FloorPlanner::Edge> FloorPlanner::exteriorEdges(const PlanRoom& r) const {
  std::vector<Edge> e;
  const PlanRect& q = r.rect;
  if (near(q.y0, 0)) e.push_back({true, q.y0, q.x0, q.x1});
  if (near(q.y1, plan_.depth)) e.push_back({true, q.y1, q.x0, q.x1});
  if (near(q.x0, 0)) e.push_back({false, q.x0, q.y0, q.y1});
  if (near(q.x1, plan_.width)) e.push_back({false, q.x1, q.y0, q.y1});
  std::stable_sort(e.begin(), e.end(), [](const Edge& a, const Edge& b) { return a.s1 - a.s0 > b.s1 - b.s0; });
  return e;
}

void FloorPlanner::placeFrontDoor() {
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

void FloorPlanner::placeWindows() {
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

}  // namespace justask::scene::house
