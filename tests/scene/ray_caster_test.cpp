#include "justask/scene/ray_caster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <thread>

#include "justask/core/error.h"
#include "justask/scene/mesh_builder.h"
#include "justask/scene/robot.h"

namespace justask::scene {
namespace {

constexpr int kWall = 1, kFloor = 2, kCeiling = 17, kStairs = 16;  // mpcat40 indices

// A floor quad (facing up) over [x0, x1] x [y0, y1] at height z.
void addFloor(MeshBuilder& mb, float x0, float y0, float x1, float y1, float z, const SemanticIds& sem) {
  mb.addQuad({x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}, 0, sem);
}
// A ceiling quad (facing down).
void addCeiling(MeshBuilder& mb, float x0, float y0, float x1, float y1, float z, const SemanticIds& sem) {
  mb.addQuad({x0, y0, z}, {x0, y1, z}, {x1, y1, z}, {x1, y0, z}, 0, sem);
}
// An axis-aligned box [x0, x1] x [y0, y1] x [z0, z1].
void addAabb(MeshBuilder& mb, float x0, float y0, float z0, float x1, float y1, float z1, const SemanticIds& sem) {
  mb.addBox(0.5f * (x0 + x1), 0.5f * (y0 + y1), z0, 0.5f * (x1 - x0), 0.5f * (y1 - y0), z1 - z0, 0.0f, 0, sem);
}

std::shared_ptr<const Scene> finish(Scene& s) {
  s.name = "test";
  s.finalize();
  return std::make_shared<const Scene>(std::move(s));
}

// A 4 x 3 m room, 2.5 m high, walls 0.1 m thick outside [0, 4] x [0, 3].
std::shared_ptr<const Scene> boxRoom() {
  Scene s;
  MeshBuilder mb(s);
  addFloor(mb, 0, 0, 4, 3, 0, {kFloor, -1, 0});
  addCeiling(mb, 0, 0, 4, 3, 2.5f, {kCeiling, -1, 0});
  addAabb(mb, -0.1f, -0.1f, 0, 0, 3.1f, 2.5f, {kWall, 1, 0});
  addAabb(mb, 4, -0.1f, 0, 4.1f, 3.1f, 2.5f, {kWall, 2, 0});
  addAabb(mb, 0, -0.1f, 0, 4, 0, 2.5f, {kWall, 3, 0});
  addAabb(mb, 0, 3, 0, 4, 3.1f, 2.5f, {kWall, 4, 0});
  return finish(s);
}

// Two 5 x 4 m rooms side by side, a 0.1 m wall at x = 5 with a doorway at y in [1.5, 2.5];
// a 0.5 m platform at x in [10, 12] (room 1's far end) and a 0.2 m one at y in [6, 8].
std::shared_ptr<const Scene> twoRooms() {
  Scene s;
  MeshBuilder mb(s);
  addFloor(mb, 0, 0, 14, 10, 0, {kFloor, -1, 0});
  addAabb(mb, 4.95f, 0, 0, 5.05f, 1.5f, 2.5f, {kWall, 1, -1});
  addAabb(mb, 4.95f, 2.5f, 0, 5.05f, 4, 2.5f, {kWall, 1, -1});
  addAabb(mb, 10, 0, 0, 12, 4, 0.5f, {kStairs, -1, 1});
  addAabb(mb, 10, 6, 0, 12, 8, 0.2f, {kStairs, -1, 1});
  return finish(s);
}

TEST(RayCaster, ClosestHitDistanceNormalAndSemantics) {
  RayCaster rc(boxRoom());
  // Towards the +x wall.
  RayHit h = rc.closestHit({1, 1, 1}, {1, 0, 0});
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.distance, 3.0f, 1e-5f);
  EXPECT_NEAR(h.point.x(), 4.0f, 1e-5f);
  EXPECT_NEAR(h.normal.x(), -1.0f, 1e-6f);
  EXPECT_NEAR(h.normal.y(), 0.0f, 1e-6f);
  EXPECT_EQ(h.semantics, (SemanticIds{kWall, 2, 0}));
  EXPECT_TRUE(h.frontFace);  // the box's outward face
  EXPECT_GE(h.triangle, 0);
  // Down to the floor, with a direction that is not unit.
  h = rc.closestHit({1, 1, 1}, {0, 0, -5});
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.distance, 1.0f, 1e-6f);
  EXPECT_NEAR(h.normal.z(), 1.0f, 1e-6f);
  EXPECT_EQ(h.semantics.category, kFloor);
  EXPECT_TRUE(h.frontFace);
  // Up to the ceiling.
  h = rc.closestHit({1, 1, 1}, {0, 0, 1});
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.distance, 1.5f, 1e-6f);
  EXPECT_NEAR(h.normal.z(), -1.0f, 1e-6f);
  EXPECT_EQ(h.semantics.category, kCeiling);
  // Diagonal: distance in metres.
  h = rc.closestHit({1, 1, 1}, {1, 1, 0});
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.distance, 2.0f * std::sqrt(2.0f), 1e-5f);  // hits y = 3 at x = 3
  EXPECT_NEAR(h.point.y(), 3.0f, 1e-5f);
  // From outside, the normal faces the origin.
  h = rc.closestHit({-1, 1, 1}, {1, 0, 0});
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.distance, 0.9f, 1e-5f);
  EXPECT_NEAR(h.normal.x(), -1.0f, 1e-6f);
  EXPECT_EQ(h.semantics.instance, 1);
  // The floor seen from below: two-sided, normal towards the origin, back face.
  h = rc.closestHit({1, 1, -1}, {0, 0, 1});
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.distance, 1.0f, 1e-6f);
  EXPECT_NEAR(h.normal.z(), -1.0f, 1e-6f);
  EXPECT_FALSE(h.frontFace);
  // tnear / tfar limits.
  EXPECT_FALSE(rc.closestHit({1, 1, 1}, {0, 0, -1}, 0.0f, 0.5f).hit);
  h = rc.closestHit({1, 1, 1}, {1, 0, 0}, 3.05f);  // starts inside the wall
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.distance, 3.1f, 1e-5f);
  EXPECT_FALSE(rc.closestHit({1, 1, 1}, {0, 0, 0}).hit);
  EXPECT_FALSE(rc.closestHit({10, 10, 10}, {1, 0, 0}).hit);
}

TEST(RayCaster, Occlusion) {
  RayCaster rc(boxRoom());
  EXPECT_FALSE(rc.occluded({1, 1, 1}, {3, 2, 1.5f}));
  EXPECT_TRUE(rc.occluded({1, 1, 1}, {5, 1, 1}));
  EXPECT_TRUE(rc.occluded({1, 1, 1}, {1, 1, 3}));
  // The segment is open: ending on the floor is not occluded.
  EXPECT_FALSE(rc.occluded({1, 1, 1}, {1, 1, 0}));
  EXPECT_FALSE(rc.occluded({1, 1, 1}, {1, 1, 1}));
  EXPECT_TRUE(rc.occludedRay({1, 1, 1}, {0, -1, 0}, 0.0f, 2.0f));
  EXPECT_FALSE(rc.occludedRay({1, 1, 1}, {0, -1, 0}, 0.0f, 0.9f));
}

TEST(RayCaster, FloorsBelowStackedFloors) {
  Scene s;
  MeshBuilder mb(s);
  addFloor(mb, 0, 0, 4, 4, 0, {kFloor, -1, 0});
  addAabb(mb, 0, 0, 2.8f, 4, 4, 3.0f, {kFloor, -1, 1});  // upper floor slab
  addCeiling(mb, 0, 0, 4, 4, 5.6f, {kCeiling, -1, 1});
  // A 45 degree ramp at x in [5, 6] (normal z = 0.707).
  mb.addQuad({5, 0, 0}, {6, 0, 1}, {6, 1, 1}, {5, 1, 0}, 0, {kFloor, -1, 2});
  RayCaster rc(finish(s));
  std::vector<float> z = rc.floorsBelow(1, 1, 10);
  // Ceiling (from above), slab top, slab bottom (seen from inside), ground floor.
  ASSERT_EQ(z.size(), 4u);
  EXPECT_NEAR(z[0], 5.6f, 1e-5f);
  EXPECT_NEAR(z[1], 3.0f, 1e-5f);
  EXPECT_NEAR(z[2], 2.8f, 1e-5f);
  EXPECT_NEAR(z[3], 0.0f, 1e-5f);
  z = rc.floorsBelow(1, 1, 2.9f);
  ASSERT_EQ(z.size(), 2u);
  EXPECT_NEAR(z[0], 2.8f, 1e-5f);
  EXPECT_NEAR(z[1], 0.0f, 1e-5f);
  EXPECT_TRUE(rc.floorsBelow(1, 1, -0.1f).empty());
  EXPECT_TRUE(rc.floorsBelow(20, 20, 10).empty());
  // On a shared edge of the floor's two triangles: still one floor.
  z = rc.floorsBelow(2, 2, 2.9f);
  ASSERT_EQ(z.size(), 2u);
  EXPECT_NEAR(z[0], 2.8f, 1e-5f);
  EXPECT_NEAR(z[1], 0.0f, 1e-5f);
  // The ramp counts at minNormalZ 0.7, not at 0.8.
  z = rc.floorsBelow(5.5f, 0.5f, 10);
  ASSERT_EQ(z.size(), 1u);
  EXPECT_NEAR(z[0], 0.5f, 1e-5f);
  EXPECT_TRUE(rc.floorsBelow(5.5f, 0.5f, 10, 0.8f).empty());
}

TEST(RayCaster, StandableNeedsClearanceHeadroomAndFloor) {
  RayCaster rc(boxRoom());
  const Robot robot;  // radius 0.2, body 1.6, step 0.3
  auto standable = [&](float x, float y, float z) {
    return rc.standable({x, y, z}, float(robot.baseRadius), float(robot.bodyHeight), float(robot.maxStep));
  };
  EXPECT_TRUE(standable(2, 1.5f, 0));
  EXPECT_TRUE(standable(0.25f, 1.5f, 0));
  EXPECT_FALSE(standable(0.15f, 1.5f, 0));     // too close to the wall
  EXPECT_FALSE(standable(2, 1.5f, 1.0f));      // no floor under the footprint
  EXPECT_FALSE(standable(5, 1.5f, 0));         // outside: no floor
}

TEST(RayCaster, ClearSweepWallDoorwayAndSteps) {
  RayCaster rc(twoRooms());
  const float r = 0.2f, body = 1.6f, step = 0.3f;
  // Blocked by the wall, through the doorway it passes.
  EXPECT_FALSE(rc.clearSweep({4, 0.8f, 0}, {6, 0.8f, 0}, r, body, step));
  EXPECT_FALSE(rc.clearSweep({4, 3.2f, 0}, {6, 3.2f, 0}, r, body, step));
  EXPECT_TRUE(rc.clearSweep({4, 2, 0}, {6, 2, 0}, r, body, step));
  EXPECT_TRUE(rc.clearSweep({3, 1.2f, 0}, {7, 2.8f, 0}, r, body, step));  // diagonal through it
  // The centre line passes the doorway but the body does not (0.15 m from the jamb).
  EXPECT_FALSE(rc.clearSweep({4, 1.65f, 0}, {6, 1.65f, 0}, r, body, step));
  // Around the end of the wall.
  EXPECT_TRUE(rc.clearSweep({4, 4.5f, 0}, {6, 4.5f, 0}, r, body, step));
  // A 0.5 m step is too high, a 0.2 m one is climbed (both ways).
  EXPECT_FALSE(rc.clearSweep({9, 2, 0}, {11, 2, 0.5f}, r, body, step));
  EXPECT_FALSE(rc.clearSweep({11, 2, 0.5f}, {9, 2, 0}, r, body, step));
  EXPECT_TRUE(rc.clearSweep({9, 7, 0}, {11, 7, 0.2f}, r, body, step));
  EXPECT_TRUE(rc.clearSweep({11, 7, 0.2f}, {9, 7, 0}, r, body, step));
  // Along the edge of the 0.2 m platform: the body overlaps the step edge, the floor under
  // the lateral lines changes by 0.2 <= maxStep; this is allowed.
  EXPECT_TRUE(rc.clearSweep({10.5f, 5.9f, 0}, {11.5f, 5.9f, 0}, r, body, step));
  // Along the 0.5 m platform's side, the body would hit it.
  EXPECT_FALSE(rc.clearSweep({10.5f, 4.1f, 0}, {11.5f, 4.1f, 0}, r, body, step));
  // Off the floor.
  EXPECT_FALSE(rc.clearSweep({13, 9, 0}, {15, 9, 0}, r, body, step));
  // Zero length.
  EXPECT_TRUE(rc.clearSweep({2, 2, 0}, {2, 2, 0}, r, body, step));
}

TEST(RayCaster, ClearSweepFailsOverAHoleAndUnderALowBeam) {
  Scene s;
  MeshBuilder mb(s);
  addFloor(mb, 0, 0, 3, 4, 0, {kFloor, -1, 0});
  addFloor(mb, 3.5f, 0, 8, 4, 0, {kFloor, -1, 0});  // a 0.5 m gap at x in [3, 3.5]
  addAabb(mb, 5.9f, 2, 1.2f, 6.1f, 4, 1.3f, {kWall, -1, 0});  // a beam at 1.2-1.3 m over y > 2
  RayCaster rc(finish(s));
  EXPECT_FALSE(rc.clearSweep({2, 1, 0}, {4.5f, 1, 0}, 0.2f, 1.6f, 0.3f));
  EXPECT_TRUE(rc.clearSweep({4.5f, 1, 0}, {7.5f, 1, 0}, 0.2f, 1.6f, 0.3f));
  EXPECT_FALSE(rc.clearSweep({4.5f, 3, 0}, {7.5f, 3, 0}, 0.2f, 1.6f, 0.3f));
  EXPECT_TRUE(rc.clearSweep({4.5f, 3, 0}, {7.5f, 3, 0}, 0.2f, 1.1f, 0.3f));  // a shorter robot
}

TEST(RayCaster, BatchIntersectEqualsClosestHit) {
  RayCaster rc(boxRoom());
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> ux(0.1f, 3.9f), uy(0.1f, 2.9f), uz(0.1f, 2.4f), ud(-1, 1);
  const size_t n = 1000;
  std::vector<Vec3f> origins(n), dirs(n);
  for (size_t i = 0; i < n; ++i) {
    origins[i] = {ux(rng), uy(rng), uz(rng)};
    dirs[i] = {ud(rng), ud(rng), ud(rng)};
  }
  dirs[5] = {0, 0, 0};
  origins[6] = {-5, -5, -5};
  dirs[6] = {-1, 0, 0};
  std::vector<RayHit> hits(n);
  rc.intersect(origins.data(), dirs.data(), n, hits.data());
  int hitCount = 0;
  for (size_t i = 0; i < n; ++i) {
    const RayHit one = rc.closestHit(origins[i], dirs[i]);
    ASSERT_EQ(hits[i].hit, one.hit) << i;
    if (!one.hit) continue;
    ++hitCount;
    EXPECT_EQ(hits[i].triangle, one.triangle) << i;
    EXPECT_NEAR(hits[i].distance, one.distance, 1e-4f) << i;
    EXPECT_NEAR(hits[i].normal.x(), one.normal.x(), 1e-6f);
    EXPECT_NEAR(hits[i].normal.y(), one.normal.y(), 1e-6f);
    EXPECT_NEAR(hits[i].normal.z(), one.normal.z(), 1e-6f);
    EXPECT_EQ(hits[i].semantics, one.semantics);
  }
  EXPECT_EQ(hitCount, int(n) - 2);  // a closed room: every real ray hits
  // A short tfar limits every ray.
  rc.intersect(origins.data(), dirs.data(), n, hits.data(), 0.05f);
  for (size_t i = 0; i < n; ++i) {
    const RayHit one = rc.closestHit(origins[i], dirs[i], 0.0f, 0.05f);
    EXPECT_EQ(hits[i].hit, one.hit) << i;
  }
}

TEST(RayCaster, PortableAndNativeKernelsAgreeAwayFromEdges) {
  // Both kernels answer the same query API; only rays that graze an edge may differ, and random
  // rays in a box room hit faces well inside.
  const RayCaster portable(boxRoom(), RayKernels::Portable), native(boxRoom(), RayKernels::Native);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> ux(0.1f, 3.9f), uy(0.1f, 2.9f), uz(0.1f, 2.4f), ud(-1, 1);
  for (int i = 0; i < 500; ++i) {
    const Vec3f o{ux(rng), uy(rng), uz(rng)}, d{ud(rng), ud(rng), ud(rng)};
    const RayHit a = portable.closestHit(o, d), b = native.closestHit(o, d);
    ASSERT_EQ(a.hit, b.hit) << i;
    if (!a.hit) continue;
    EXPECT_EQ(a.triangle / 2, b.triangle / 2) << i;  // the same quad (its diagonal may split it)
    EXPECT_NEAR(a.distance, b.distance, 1e-4f) << i;
  }
}

TEST(RayCaster, EmptySceneAndThreads) {
  auto s = std::make_shared<Scene>();
  RayCaster empty(s);
  EXPECT_FALSE(empty.closestHit({0, 0, 0}, {1, 0, 0}).hit);
  EXPECT_TRUE(empty.floorsBelow(0, 0, 10).empty());
  EXPECT_THROW(RayCaster(nullptr), Error);
  // Concurrent queries agree with serial ones.
  RayCaster rc(boxRoom());
  std::vector<std::thread> threads;
  std::vector<int> bad(4, 0);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 500; ++i) {
        const float x = 0.5f + 0.006f * float(i);
        const RayHit h = rc.closestHit({x, 1, 1}, {0, 0, -1});
        if (!h.hit || std::abs(h.distance - 1.0f) > 1e-6f) ++bad[size_t(t)];
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(bad, std::vector<int>(4, 0));
}

}  // namespace
}  // namespace justask::scene
