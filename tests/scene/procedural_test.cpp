// The procedural houses: floor plans (room counts, sizes, types, reachability, two floors),
// the generated geometry (walls around doorways, stairs, categories, triangles, objects in
// their rooms), determinism, and `justask scene generate` writing the same bytes twice.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <queue>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "justask/core/error.h"
#include "justask/scene/mpcat40.h"
#include "justask/scene/procedural_house.h"
#include "justask/scene/ray_caster.h"
#include "test_util.h"

namespace fs = std::filesystem;
using namespace justask::scene;

namespace {

HousePlan plan(uint64_t seed) {
  HouseOptions o;
  o.seed = seed;
  return planHouse(o);
}

float width(const PlanRect& r) { return r.x1 - r.x0; }
float depth(const PlanRect& r) { return r.y1 - r.y0; }
float minSide(const PlanRect& r) { return std::min(width(r), depth(r)); }
float maxSide(const PlanRect& r) { return std::max(width(r), depth(r)); }
float overlapArea(const PlanRect& a, const PlanRect& b) {
  const float w = std::min(a.x1, b.x1) - std::max(a.x0, b.x0), h = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  return w > 0 && h > 0 ? w * h : 0.0f;
}

/// Rooms reachable from room 0 through doorways and the staircase.
std::vector<bool> reachable(const HousePlan& p) {
  std::vector<bool> seen(p.rooms.size(), false);
  std::queue<int> q;
  q.push(0);
  seen[0] = true;
  while (!q.empty()) {
    const int r = q.front();
    q.pop();
    auto visit = [&](int o) {
      if (o >= 0 && !seen[size_t(o)]) {
        seen[size_t(o)] = true;
        q.push(o);
      }
    };
    for (const auto& d : p.doorways) {
      if (d.roomB < 0) continue;
      if (d.roomA == r) visit(d.roomB);
      if (d.roomB == r) visit(d.roomA);
    }
    if (p.stairs.present && p.stairs.room == r) visit(p.stairs.upperRoom);
    if (p.stairs.present && p.stairs.upperRoom == r) visit(p.stairs.room);
  }
  return seen;
}

/// Axis-aligned bounds of triangle t.
Bounds triBounds(const Scene& s, size_t t) {
  Bounds b;
  for (int k = 0; k < 3; ++k) b.extend(s.positions[s.indices[3 * t + size_t(k)]]);
  return b;
}
bool overlaps(const Bounds& a, const Bounds& b) {
  return a.min.x() < b.max.x() && a.max.x() > b.min.x() && a.min.y() < b.max.y() && a.max.y() > b.min.y() && a.min.z() < b.max.z() &&
         a.max.z() > b.min.z();
}
/// A box given along / across a wall line.
Bounds wallBox(bool alongX, float u0, float u1, float c0, float c1, float z0, float z1) {
  Bounds b;
  b.extend(alongX ? Vec3f{u0, c0, z0} : Vec3f{c0, u0, z0});
  b.extend(alongX ? Vec3f{u1, c1, z1} : Vec3f{c1, u1, z1});
  return b;
}

bool inPolygon(const std::vector<Vec2f>& poly, float x, float y, float tol) {
  float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;  // the polygons are rectangles
  for (const auto& p : poly) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  return x >= x0 - tol && x <= x1 + tol && y >= y0 - tol && y <= y1 + tol;
}

/// Free floor of one level for a robot of radius `radius` (a 5 cm grid over the footprint):
/// every triangle between 0.1 and 1.5 m above the floor is an obstacle, grown by the radius.
struct FreeGrid {
  float cell = 0.05f;
  int nx = 0, ny = 0;
  std::vector<uint8_t> blocked;
  int at(float x, float y) const {
    const int i = int(std::floor(x / cell)), j = int(std::floor(y / cell));
    return i < 0 || j < 0 || i >= nx || j >= ny ? -1 : j * nx + i;
  }
};

FreeGrid freeGrid(const Scene& s, const HousePlan& p, int level, float radius) {
  FreeGrid g;
  g.nx = int(std::ceil(p.width / g.cell)) + 1;
  g.ny = int(std::ceil(p.depth / g.cell)) + 1;
  std::vector<uint8_t> hard(size_t(g.nx) * size_t(g.ny), 0);
  const float z0 = p.levels[size_t(level)].floorZ + 0.1f, z1 = p.levels[size_t(level)].floorZ + 1.5f;
  auto mark = [&](float x, float y) {
    const int c = g.at(x, y);
    if (c >= 0) hard[size_t(c)] = 1;
  };
  for (size_t t = 0; t < s.triangleCount(); ++t) {
    const Vec3f& a = s.positions[s.indices[3 * t]];
    const Vec3f& b = s.positions[s.indices[3 * t + 1]];
    const Vec3f& c = s.positions[s.indices[3 * t + 2]];
    if (std::max({a.z(), b.z(), c.z()}) < z0 || std::min({a.z(), b.z(), c.z()}) > z1) continue;
    // Edges sampled every 2 cm, the inside by barycentric sampling (projected to the floor).
    const float len = std::max({std::hypot(b.x() - a.x(), b.y() - a.y()), std::hypot(c.x() - b.x(), c.y() - b.y()), std::hypot(a.x() - c.x(), a.y() - c.y())});
    const int n = std::max(1, int(len / 0.02f));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const float u = float(i) / float(n), v = float(j) / float(n), w = 1 - u - v;
        mark(u * a.x() + v * b.x() + w * c.x(), u * a.y() + v * b.y() + w * c.y());
      }
    }
  }
  g.blocked = hard;
  const int r = int(std::ceil(radius / g.cell));
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      if (!hard[size_t(j * g.nx + i)]) continue;
      for (int dj = -r; dj <= r; ++dj) {
        for (int di = -r; di <= r; ++di) {
          const int x = i + di, y = j + dj;
          if (x < 0 || y < 0 || x >= g.nx || y >= g.ny || float(di * di + dj * dj) * g.cell * g.cell > radius * radius) continue;
          g.blocked[size_t(y * g.nx + x)] = 1;
        }
      }
    }
  }
  return g;
}

/// Free cells reachable from `start` (4-neighbour flood fill).
std::vector<uint8_t> flood(const FreeGrid& g, int start) {
  std::vector<uint8_t> seen(g.blocked.size(), 0);
  if (start < 0 || g.blocked[size_t(start)]) return seen;
  std::vector<int> stack{start};
  seen[size_t(start)] = 1;
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    const int i = c % g.nx, j = c / g.nx;
    const int next[4][2] = {{i + 1, j}, {i - 1, j}, {i, j + 1}, {i, j - 1}};
    for (const auto& q : next) {
      if (q[0] < 0 || q[1] < 0 || q[0] >= g.nx || q[1] >= g.ny) continue;
      const int k = q[1] * g.nx + q[0];
      if (!g.blocked[size_t(k)] && !seen[size_t(k)]) {
        seen[size_t(k)] = 1;
        stack.push_back(k);
      }
    }
  }
  return seen;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(ProceduralHousePlan, RoomCountsSizesAndTiling) {
  for (uint64_t seed = 1; seed <= 300; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const HousePlan p = plan(seed);
    ASSERT_GE(p.rooms.size(), 6u);
    ASSERT_LE(p.rooms.size(), 14u);
    EXPECT_EQ(p.scan, "house" + std::to_string(seed));
    ASSERT_GE(p.levels.size(), 1u);
    ASSERT_LE(p.levels.size(), 2u);
    for (const auto& lv : p.levels) {
      const float ceiling = lv.ceilingZ - lv.floorZ;
      EXPECT_GE(ceiling, 2.5f - 1e-4f);
      EXPECT_LE(ceiling, 2.8f + 1e-4f);
      float area = 0;
      for (const auto& r : p.rooms) {
        if (r.level == lv.index) area += width(r.rect) * depth(r.rect);
      }
      EXPECT_NEAR(area, p.width * p.depth, 1e-2f) << "the rooms of level " << lv.index << " tile the footprint";
    }
    for (size_t i = 0; i < p.rooms.size(); ++i) {
      const PlanRoom& r = p.rooms[i];
      EXPECT_EQ(r.index, int(i));
      for (size_t j = i + 1; j < p.rooms.size(); ++j) {
        if (p.rooms[j].level == r.level) {
          EXPECT_LT(overlapArea(r.rect, p.rooms[j].rect), 1e-3f) << i << " " << j;
        }
      }
      const PlanRect& q = r.rect;
      switch (r.code) {
        case 'c': EXPECT_GE(minSide(q), 1.4f); EXPECT_LE(width(q) * depth(q), 7.5f); break;
        case 'b': EXPECT_GE(minSide(q), 2.95f); EXPECT_GE(maxSide(q), 3.45f); break;
        case 'l': EXPECT_GE(minSide(q), 3.95f); EXPECT_GE(maxSide(q), 4.95f); break;
        case 'a': EXPECT_GE(minSide(q), 1.95f); break;
        case 'k': case 'd': EXPECT_GE(minSide(q), 2.75f); break;
        default: EXPECT_GE(minSide(q), 1.0f);
      }
    }
  }
}

TEST(ProceduralHousePlan, EveryRoomReachableThroughDoorways) {
  for (uint64_t seed = 1; seed <= 300; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const HousePlan p = plan(seed);
    const auto seen = reachable(p);
    for (size_t r = 0; r < seen.size(); ++r) EXPECT_TRUE(seen[r]) << "room " << r << " (" << p.rooms[r].code << ")";
    const float h = 0.5f * p.wallThickness;
    for (const auto& d : p.doorways) {
      EXPECT_GE(d.u1 - d.u0, 0.9f - 1e-4f);
      EXPECT_LE(d.u1 - d.u0, 1.2f + 1e-4f);
      EXPECT_FLOAT_EQ(d.height, 2.1f);
      // The opening lies on the rooms' shared wall, clear of the walls meeting it.
      for (int room : {d.roomA, d.roomB}) {
        if (room < 0) continue;
        const PlanRect& q = p.rooms[size_t(room)].rect;
        const float e0 = d.alongX ? q.x0 : q.y0, e1 = d.alongX ? q.x1 : q.y1;
        const float l0 = d.alongX ? q.y0 : q.x0, l1 = d.alongX ? q.y1 : q.x1;
        EXPECT_TRUE(std::abs(d.line - l0) < 1e-4f || std::abs(d.line - l1) < 1e-4f);
        EXPECT_GE(d.u0, e0 + h + 0.02f);
        EXPECT_LE(d.u1, e1 - h - 0.02f);
      }
    }
    // Closets open into a bedroom (or the room they belong to), never a hallway.
    for (const auto& r : p.rooms) {
      if (r.code != 'c') continue;
      int doors = 0;
      for (const auto& d : p.doorways) doors += d.roomA == r.index || d.roomB == r.index;
      EXPECT_EQ(doors, 1) << "closet " << r.index;
    }
  }
}

TEST(ProceduralHousePlan, RequiredRoomTypesAppearAcrossSeeds) {
  std::set<char> codes;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    for (const auto& r : plan(seed).rooms) codes.insert(r.code);
  }
  for (char c : std::string("bakldhocj")) EXPECT_TRUE(codes.count(c)) << "no room of type '" << c << "' in seeds 1..12";
}

TEST(ProceduralHousePlan, AboutAQuarterHaveTwoFloorsWithStairs) {
  int two = 0, twins = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const HousePlan p = plan(seed);
    const bool twoFloors = p.levels.size() == 2;
    two += twoFloors;
    EXPECT_EQ(p.stairs.present, twoFloors);
    int stairsRooms = 0;
    for (const auto& r : p.rooms) {
      stairsRooms += r.code == 's';
      twins += r.twin >= 0;
    }
    EXPECT_EQ(stairsRooms, twoFloors ? 1 : 0);
    if (!twoFloors) continue;
    const PlanStairs& st = p.stairs;
    EXPECT_EQ(p.rooms[size_t(st.room)].code, 's');
    EXPECT_EQ(p.rooms[size_t(st.room)].level, 0);
    EXPECT_EQ(p.rooms[size_t(st.upperRoom)].level, 1);
    EXPECT_GE(st.rise, 0.17f);
    EXPECT_LE(st.rise, 0.19f);
    EXPECT_GE(st.tread, 0.28f);
    EXPECT_LE(st.tread, 0.30f);
    EXPECT_GE(st.y1 - st.y0, 1.0f - 1e-4f);
    EXPECT_LE(st.y1 - st.y0, 1.2f + 1e-4f);
    EXPECT_NEAR(float(st.risers) * st.rise, p.levels[1].floorZ, 1e-3f);
    // Landings at both ends, inside the stairs region and the hallway above it.
    const PlanRect& lower = p.rooms[size_t(st.room)].rect;
    EXPECT_GE(st.x0 - lower.x0, 1.0f);
    EXPECT_GE(lower.x1 - st.x1(), 1.0f);
    EXPECT_GE(st.y0 - lower.y0, 0.9f);
    EXPECT_GE(lower.y1 - st.y1, 0.9f);
  }
  EXPECT_GE(two, 5) << "two-floor houses among seeds 1..40";
  EXPECT_LE(two, 16) << "two-floor houses among seeds 1..40";
  EXPECT_GE(twins / 2, 3) << "houses with twin bedrooms among seeds 1..40";
}

TEST(ProceduralHousePlan, BadOptionsAreRejected) {
  HouseOptions o;
  o.minRooms = 9;
  o.maxRooms = 7;
  EXPECT_THROW(planHouse(o), justask::InvalidArgument);
  o = HouseOptions{};
  o.twoFloorShare = 1.5;
  EXPECT_THROW(planHouse(o), justask::InvalidArgument);
  o = HouseOptions{};
  o.minRooms = 10;
  o.maxRooms = 10;
  o.twoFloorShare = 1.0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    o.seed = seed;
    const HousePlan p = planHouse(o);
    EXPECT_EQ(p.rooms.size(), 10u);
    EXPECT_EQ(p.levels.size(), 2u);
  }
}

TEST(ProceduralHouse, GeneratedHousesHoldTogether) {
  std::vector<size_t> triangles;
  std::vector<size_t> categories;
  double seconds = 0;
  const int wallCat = mpcat40Index("wall"), doorCat = mpcat40Index("door"), stairsCat = mpcat40Index("stairs");
  const int railCat = mpcat40Index("railing"), floorCat = mpcat40Index("floor");
  const uint64_t kSeeds = 12;
  for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    HouseOptions o;
    o.seed = seed;
    const auto t0 = std::chrono::steady_clock::now();
    const auto scene = generateHouse(o);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const HousePlan p = planHouse(o);
    const Scene& s = *scene;
    EXPECT_EQ(s.name, p.scan);
    ASSERT_EQ(s.rooms.size(), p.rooms.size());
    ASSERT_EQ(s.levels.size(), p.levels.size());
    for (size_t r = 0; r < s.rooms.size(); ++r) {
      EXPECT_EQ(s.rooms[r].code, p.rooms[r].code);
      EXPECT_EQ(s.rooms[r].type, regionTypeName(p.rooms[r].code));
      ASSERT_EQ(s.rooms[r].polygon.size(), 4u);
      float area2 = 0;  // shoelace: positive = counter-clockwise
      for (size_t k = 0; k < 4; ++k) {
        const Vec2f& a = s.rooms[r].polygon[k];
        const Vec2f& b = s.rooms[r].polygon[(k + 1) % 4];
        area2 += a.x() * b.y() - b.x() * a.y();
      }
      EXPECT_GT(area2, 0.0f) << "room " << r << " polygon is counter-clockwise";
    }
    std::set<int> cats;
    for (const auto& t : s.triangleSemantics) cats.insert(t.category);
    triangles.push_back(s.triangleCount());
    categories.push_back(cats.size());
    EXPECT_GE(cats.size(), 15u);
    const bool twoFloors = s.levels.size() == 2;
    EXPECT_EQ(cats.count(stairsCat) > 0, twoFloors);
    EXPECT_EQ(cats.count(railCat) > 0 || !twoFloors, true);
    // Semantic ids are consistent.
    for (size_t t = 0; t < s.triangleCount(); ++t) {
      const SemanticIds& id = s.triangleSemantics[t];
      ASSERT_GE(id.room, 0);
      ASSERT_LT(id.room, int(s.rooms.size()));
      ASSERT_LT(id.instance, int(s.objects.size()));
      if (id.instance >= 0) {
        ASSERT_EQ(s.objects[size_t(id.instance)].category, id.category) << "triangle " << t;
      }
    }
    // Walls never cross a doorway or a window opening.
    const float h = 0.5f * p.wallThickness;
    std::vector<Bounds> walls, others;
    for (size_t t = 0; t < s.triangleCount(); ++t) {
      const int c = s.triangleSemantics[t].category;
      if (c == wallCat) walls.push_back(triBounds(s, t));
      else if (c != doorCat && c != floorCat) others.push_back(triBounds(s, t));
    }
    for (const auto& d : p.doorways) {
      const float fz = p.levels[size_t(d.level)].floorZ;
      const Bounds opening = wallBox(d.alongX, d.u0 + 0.02f, d.u1 - 0.02f, d.line - h - 0.02f, d.line + h + 0.02f,
                                     fz + 0.01f, fz + d.height - 0.02f);
      for (const auto& w : walls) ASSERT_FALSE(overlaps(w, opening)) << "a wall crosses a doorway of room " << d.roomA;
      if (d.roomB < 0) continue;
      // Nothing but the door itself stands in the passage (0.3 m either side of the wall).
      const Bounds passage = wallBox(d.alongX, d.u0 + 0.06f, d.u1 - 0.06f, d.line - h - 0.3f, d.line + h + 0.3f,
                                     fz + 0.05f, fz + 1.8f);
      for (const auto& b : others) ASSERT_FALSE(overlaps(b, passage)) << "something blocks the doorway " << d.roomA << "-" << d.roomB;
    }
    for (const auto& w : p.windows) {
      const float fz = p.levels[size_t(w.level)].floorZ;
      const Bounds opening = wallBox(w.alongX, w.u0 + 0.06f, w.u1 - 0.06f, w.line - h - 0.02f, w.line + h + 0.02f,
                                     fz + w.sill + 0.06f, fz + w.head - 0.06f);
      for (const auto& b : walls) ASSERT_FALSE(overlaps(b, opening)) << "a wall crosses a window of room " << w.room;
    }
    // Treads: free headroom over the lane's middle (the upper floor is cut away).
    if (twoFloors) {
      const PlanStairs& st = p.stairs;
      for (int k = 1; k < st.risers; ++k) {
        const float xa = st.x0 + float(k - 1) * st.tread;
        const float z = float(k) * st.rise;
        Bounds above;
        above.extend({xa + 0.02f, st.y0 + 0.1f, z + 0.02f});
        above.extend({xa + st.tread - 0.02f, st.y1 - 0.1f, z + 2.0f});
        for (size_t t = 0; t < s.triangleCount(); ++t) {
          ASSERT_FALSE(overlaps(triBounds(s, t), above))
              << "tread " << k << " is blocked by a " << mpcat40()[size_t(s.triangleSemantics[t].category)].name;
        }
      }
    }
    // Objects stand in their rooms.
    for (const auto& ob : s.objects) {
      ASSERT_GE(ob.room, 0);
      ASSERT_LT(ob.room, int(s.rooms.size()));
      const Room& r = s.rooms[size_t(ob.room)];
      EXPECT_TRUE(inPolygon(r.polygon, ob.center.x(), ob.center.y(), 0.1f))
          << ob.categoryName << " " << ob.index << " outside room " << r.index << " (" << r.type << ")";
      EXPECT_GE(ob.center.z(), r.box.min.z() - 0.05f) << ob.categoryName << " " << ob.index;
      EXPECT_LE(ob.center.z(), std::max(r.box.max.z(), s.levels[size_t(r.level)].ceilingZ) + 0.05f) << ob.categoryName;
    }
  }
  std::vector<size_t> sorted = triangles;
  std::sort(sorted.begin(), sorted.end());
  const size_t median = sorted[sorted.size() / 2];
  std::printf("[ procedural ] seeds 1..%d: triangles %zu..%zu (median %zu), categories %zu..%zu, %.3f s per house\n",
              int(kSeeds), sorted.front(), sorted.back(), median, *std::min_element(categories.begin(), categories.end()),
              *std::max_element(categories.begin(), categories.end()), seconds / double(kSeeds));
  EXPECT_GE(median, 50000u);
  EXPECT_LE(sorted.back(), 500000u);
  EXPECT_GE(sorted.front(), 25000u);
}

TEST(ProceduralHouse, RobotReachesEveryRoom) {
  // A robot of radius 0.2 m reaches free floor in every room from every other room of its
  // level, through the doorways and past the furniture; in two-floor houses it climbs the
  // stairs (the ray caster's clearance sweep, as the graph builder uses it).
  const float radius = 0.2f;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    HouseOptions o;
    o.seed = seed;
    const auto scene = generateHouse(o);
    const HousePlan p = planHouse(o);
    const float h = 0.5f * p.wallThickness;
    for (const auto& lv : p.levels) {
      const FreeGrid g = freeGrid(*scene, p, lv.index, radius);
      // Start in the level's largest free area: the middle of its hallway / stairs band.
      std::vector<uint8_t> seen;
      size_t best = 0;
      for (const auto& r : p.rooms) {
        if (r.level != lv.index || (r.code != 'h' && r.code != 's' && r.code != 'l')) continue;
        for (float x = r.rect.x0 + h + radius; x < r.rect.x1 - h - radius && best == 0; x += 0.1f) {
          auto reach = flood(g, g.at(x, 0.5f * (r.rect.y0 + r.rect.y1)));
          size_t n = size_t(std::count(reach.begin(), reach.end(), 1));
          if (n > best) {
            best = n;
            seen = std::move(reach);
          }
        }
      }
      ASSERT_GT(best, 0u) << "no free start cell on level " << lv.index;
      for (const auto& r : p.rooms) {
        if (r.level != lv.index) continue;
        int reached = 0;
        for (float y = r.rect.y0 + h; y < r.rect.y1 - h; y += g.cell) {
          for (float x = r.rect.x0 + h; x < r.rect.x1 - h; x += g.cell) {
            const int c = g.at(x, y);
            reached += c >= 0 && seen[size_t(c)];
          }
        }
        EXPECT_GE(float(reached) * g.cell * g.cell, 0.25f)
            << "room " << r.index << " (" << regionTypeName(r.code) << ") has no reachable floor";
      }
    }
    if (p.stairs.present) {
      const RayCaster rays(scene);
      const PlanStairs& st = p.stairs;
      const float yc = 0.5f * (st.y0 + st.y1), top = p.levels[1].floorZ;
      EXPECT_TRUE(rays.clearSweep({st.x0 - 0.6f, yc, 0}, {st.x1() + 0.6f, yc, top}, radius, 1.5f, 0.3f));
      for (int k = 1; k < st.risers; ++k) {
        EXPECT_TRUE(rays.standable({st.x0 + (float(k) - 0.5f) * st.tread, yc, float(k) * st.rise}, radius, 1.5f, 0.3f))
            << "tread " << k;
      }
    }
  }
}

TEST(ProceduralHouse, SameSeedSameSceneOtherSeedOtherScene) {
  for (uint64_t seed : {1u, 3u}) {
    HouseOptions o;
    o.seed = seed;
    const auto a = generateHouse(o);
    const auto b = generateHouse(o);
    ASSERT_EQ(a->positions.size(), b->positions.size());
    EXPECT_EQ(0, std::memcmp(a->positions.data(), b->positions.data(), a->positions.size() * sizeof(Vec3f)));
    EXPECT_EQ(0, std::memcmp(a->uvs.data(), b->uvs.data(), a->uvs.size() * sizeof(Vec2f)));
    EXPECT_EQ(a->indices, b->indices);
    EXPECT_EQ(a->triangleMaterial, b->triangleMaterial);
    EXPECT_TRUE(a->triangleSemantics == b->triangleSemantics);
    ASSERT_EQ(a->textures.size(), b->textures.size());
    for (size_t t = 0; t < a->textures.size(); ++t) EXPECT_EQ(a->textures[t]->rgb, b->textures[t]->rgb);
    ASSERT_EQ(a->objects.size(), b->objects.size());
    for (size_t k = 0; k < a->objects.size(); ++k) {
      EXPECT_EQ(a->objects[k].categoryName, b->objects[k].categoryName);
      EXPECT_EQ(0, std::memcmp(&a->objects[k].center, &b->objects[k].center, sizeof(Vec3f)));
    }
    ASSERT_EQ(a->rooms.size(), b->rooms.size());
    o.seed = seed + 1;
    const auto c = generateHouse(o);
    EXPECT_TRUE(c->positions.size() != a->positions.size() ||
                std::memcmp(a->positions.data(), c->positions.data(), a->positions.size() * sizeof(Vec3f)) != 0);
  }
}

TEST(ProceduralHouse, SceneGenerateWritesTheSameBytesTwice) {
  JUSTASK_REQUIRE_PROGRAM();
  // A small house: writing the GLB / OBJ / PNGs dominates the time.
  const std::string a = justask::testing::freshDir("scene_generate_a");
  const std::string b = justask::testing::freshDir("scene_generate_b");
  for (const auto& dir : {a, b}) {
    const std::string cmd = std::string(JUSTASK_BINARY) + " scene generate --seed 5 --rooms-min 6 --rooms-max 6 --out '" + dir + "' > '" + dir +
                            "/log.txt' 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir + "/log.txt");
  }
  const std::string log = slurp(a + "/log.txt");
  EXPECT_NE(log.find("house5"), std::string::npos) << log;
  EXPECT_NE(log.find("triangles"), std::string::npos) << log;
  const fs::path scanA = fs::path(a) / "house5", scanB = fs::path(b) / "house5";
  for (const char* f : {"house5.glb", "house5.obj", "house5.mtl", "house5_semantic.json"}) {
    EXPECT_TRUE(fs::exists(scanA / f)) << f;
  }
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(scanA)) {
    if (e.is_regular_file()) files.push_back(fs::relative(e.path(), scanA).string());
  }
  std::sort(files.begin(), files.end());
  EXPECT_GE(files.size(), 5u);
  for (const auto& f : files) {
    ASSERT_TRUE(fs::exists(scanB / f)) << f;
    EXPECT_TRUE(slurp(scanA / f) == slurp(scanB / f)) << f << " differs between two runs";
  }
  // scene info reads it back.
  const std::string info = a + "/info.txt";
  const std::string cmd = std::string(JUSTASK_BINARY) + " scene info --mesh '" + (scanA / "house5.glb").string() +
                          "' > '" + info + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(info);
  EXPECT_NE(slurp(info).find("triangles"), std::string::npos) << slurp(info);
}
