#include "justask/navgraph/graph_builder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "justask/core/error.h"
#include "justask/navgraph/graph_stats.h"
#include "justask/core/file_util.h"
#include "justask/scene/mesh_builder.h"
#include "justask/scene/procedural_house.h"
#include "justask/scene/scene_export.h"
#include "test_util.h"

namespace justask::navgraph {
namespace {

using scene::MeshBuilder;
using scene::Scene;
using scene::SemanticIds;

constexpr int kWall = 1, kFloor = 2, kTable = 5, kStairs = 16, kCeiling = 17;  // mpcat40 indices

void addFloor(MeshBuilder& mb, float x0, float y0, float x1, float y1, float z, const SemanticIds& sem) {
  mb.addQuad({x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}, 0, sem);
}
void addCeiling(MeshBuilder& mb, float x0, float y0, float x1, float y1, float z, const SemanticIds& sem) {
  mb.addQuad({x0, y0, z}, {x0, y1, z}, {x1, y1, z}, {x1, y0, z}, 0, sem);
}
void addAabb(MeshBuilder& mb, float x0, float y0, float z0, float x1, float y1, float z1, const SemanticIds& sem) {
  mb.addBox(0.5f * (x0 + x1), 0.5f * (y0 + y1), z0, 0.5f * (x1 - x0), 0.5f * (y1 - y0), z1 - z0, 0.0f, 0, sem);
}

std::shared_ptr<const Scene> finish(Scene& s, const std::string& name) {
  s.name = name;
  s.finalize();
  return std::make_shared<const Scene>(std::move(s));
}

constexpr float kDoorLo = 1.5f, kDoorHi = 2.5f, kWallX = 5.0f;

// Two 5 x 4 m rooms, 2.6 m high, a 0.1 m wall at x = 5 with a 1 m doorway (y in [1.5, 2.5],
// 2.1 m high), a table in the left room.
std::shared_ptr<const Scene> twoRooms() {
  Scene s;
  MeshBuilder mb(s);
  addFloor(mb, 0, 0, 10, 4, 0, {kFloor, -1, 0});
  addCeiling(mb, 0, 0, 10, 4, 2.6f, {kCeiling, -1, 0});
  addAabb(mb, -0.1f, -0.1f, 0, 0, 4.1f, 2.6f, {kWall, -1, 0});
  addAabb(mb, 10, -0.1f, 0, 10.1f, 4.1f, 2.6f, {kWall, -1, 1});
  addAabb(mb, 0, -0.1f, 0, 10, 0, 2.6f, {kWall, -1, 0});
  addAabb(mb, 0, 4, 0, 10, 4.1f, 2.6f, {kWall, -1, 0});
  addAabb(mb, kWallX - 0.05f, 0, 0, kWallX + 0.05f, kDoorLo, 2.6f, {kWall, -1, 0});
  addAabb(mb, kWallX - 0.05f, kDoorHi, 0, kWallX + 0.05f, 4, 2.6f, {kWall, -1, 0});
  addAabb(mb, kWallX - 0.05f, kDoorLo, 2.1f, kWallX + 0.05f, kDoorHi, 2.6f, {kWall, -1, 0});  // lintel
  addAabb(mb, 1.0f, 2.8f, 0, 2.2f, 3.6f, 0.75f, {kTable, 0, 0});
  return finish(s, "tworooms");
}

constexpr float kRise = 0.18f, kRun = 0.3f;
constexpr int kSteps = 16;  // the 16th step is the upper floor

// A 4 x 4 m lower floor, a straight 1 m wide staircase without side walls (15 treads), a
// 4 x 4 m upper floor at 2.88 m, a ceiling over everything at 5.5 m.
std::shared_ptr<const Scene> staircase() {
  Scene s;
  MeshBuilder mb(s);
  addFloor(mb, 0, 0, 4, 4, 0, {kFloor, -1, 0});
  for (int k = 1; k < kSteps; ++k) {
    addAabb(mb, 4 + kRun * float(k - 1), 1.5f, 0, 4 + kRun * float(k), 2.5f, kRise * float(k), {kStairs, -1, 1});
  }
  const float x1 = 4 + kRun * float(kSteps - 1);
  addAabb(mb, x1, 0, 0, x1 + 4, 4, kRise * kSteps, {kFloor, -1, 2});
  addCeiling(mb, 0, 0, x1 + 4, 4, 5.5f, {kCeiling, -1, 0});
  return finish(s, "stairs");
}

GraphStats statsOf(const GraphBuildResult& r) {
  NavGraphSet set;
  set.add(r.graph);
  return computeGraphStats(set);
}

TEST(GraphBuilder, TwoRoomsDoorwayNotWall) {
  const scene::Robot robot;
  GraphBuildOptions o;
  const GraphBuildResult r = buildNavGraph(twoRooms(), robot, o, "tworooms");
  const NavGraph& g = *r.graph;
  ASSERT_GE(g.size(), 6);
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(r.regions, 1);  // the roof and the table top are dropped
  for (const Viewpoint& v : g.viewpoints()) {
    EXPECT_NEAR(v.floorHeight(), 0.0, 1e-4) << v.id;  // on the floor, not on the table or roof
    EXPECT_NEAR(v.height, 1.5, 1e-12);
    EXPECT_TRUE(v.included);
    EXPECT_EQ(v.id.size(), 32u);
    EXPECT_EQ(v.id.find_first_not_of("0123456789abcdef"), std::string::npos) << v.id;
    // Matterport's skybox frame: rows (-1 0 0), (0 0 -1), (0 -1 0).
    EXPECT_EQ(v.pose(0, 0), -1.0);
    EXPECT_EQ(v.pose(1, 2), -1.0);
    EXPECT_EQ(v.pose(2, 1), -1.0);
    EXPECT_EQ(v.pose(3, 3), 1.0);
  }
  // Every edge that crosses the wall's plane does so inside the doorway; at least one does.
  int through = 0;
  for (const GraphEdge& e : g.edges()) {
    const Vec3& a = g.viewpoint(e.a).position;
    const Vec3& b = g.viewpoint(e.b).position;
    EXPECT_TRUE(g.unobstructed(e.a, e.b) && g.unobstructed(e.b, e.a));
    EXPECT_TRUE(g.visible(e.a, e.b));  // travelled straight, so in sight
    if ((a.x() - kWallX) * (b.x() - kWallX) >= 0) continue;
    const double t = (kWallX - a.x()) / (b.x() - a.x());
    const double y = a.y() + t * (b.y() - a.y());
    EXPECT_GE(y, kDoorLo + robot.baseRadius - 0.01) << g.viewpoint(e.a).id << " - " << g.viewpoint(e.b).id;
    EXPECT_LE(y, kDoorHi - robot.baseRadius + 0.01) << g.viewpoint(e.a).id << " - " << g.viewpoint(e.b).id;
    ++through;
  }
  EXPECT_GE(through, 1);
  // Viewpoints are spread over both rooms.
  int left = 0;
  for (const Viewpoint& v : g.viewpoints()) left += v.position.x() < kWallX ? 1 : 0;
  EXPECT_GE(left, 2);
  EXPECT_GE(g.size() - left, 2);
  const GraphStats st = statsOf(r);
  EXPECT_GE(st.meanEdge, 1.5);
  EXPECT_LE(st.meanEdge, 3.0);
  EXPECT_EQ(st.components, 1);
  EXPECT_EQ(st.isolated, 0);
  // visible is symmetric and false on the diagonal, as in Matterport files.
  for (int i = 0; i < g.size(); ++i) {
    EXPECT_FALSE(g.visible(i, i));
    EXPECT_FALSE(g.unobstructed(i, i));
    for (int j = 0; j < g.size(); ++j) EXPECT_EQ(g.visible(i, j), g.visible(j, i));
  }
}

TEST(GraphBuilder, JsonRoundTripAndDeterminism) {
  const scene::Robot robot;
  GraphBuildOptions o;
  o.threads = 1;
  const GraphBuildResult a = buildNavGraph(twoRooms(), robot, o, "tworooms");
  o.threads = 3;
  const GraphBuildResult b = buildNavGraph(twoRooms(), robot, o, "tworooms");
  const std::string json = a.graph->toJson();
  EXPECT_EQ(json, b.graph->toJson());
  auto parsed = NavGraph::parse("tworooms", json, "memory");
  EXPECT_EQ(parsed->toJson(), json);
  ASSERT_EQ(parsed->size(), a.graph->size());
  ASSERT_EQ(parsed->edges().size(), a.graph->edges().size());
  for (size_t k = 0; k < parsed->edges().size(); ++k) {
    EXPECT_EQ(parsed->edges()[k].a, a.graph->edges()[k].a);
    EXPECT_EQ(parsed->edges()[k].b, a.graph->edges()[k].b);
    EXPECT_DOUBLE_EQ(parsed->edges()[k].weight, a.graph->edges()[k].weight);
  }
  // Another seed gives other ids; another scan name too.
  o.seed = 2;
  const GraphBuildResult c = buildNavGraph(twoRooms(), robot, o, "tworooms");
  EXPECT_NE(c.graph->viewpoint(0).id, a.graph->viewpoint(0).id);
  EXPECT_NE(builtViewpointId("x", 1, 0), builtViewpointId("y", 1, 0));
  EXPECT_NE(builtViewpointId("x", 1, 0), builtViewpointId("x", 1, 1));
  EXPECT_EQ(builtViewpointId("x", 1, 0), builtViewpointId("x", 1, 0));
}

TEST(GraphBuilder, StaircaseViewpointsOnTreadsJoinBothFloors) {
  const scene::Robot robot;
  GraphBuildOptions o;
  const GraphBuildResult r = buildNavGraph(staircase(), robot, o, "stairs");
  const NavGraph& g = *r.graph;
  EXPECT_EQ(r.components, 1);
  int lower = -1, upper = -1, treads = 0;
  for (const Viewpoint& v : g.viewpoints()) {
    const double f = v.floorHeight();
    if (std::abs(f) < 1e-3) lower = v.index;
    if (std::abs(f - kRise * kSteps) < 1e-3) upper = v.index;
    if (f > 0.1 && f < kRise * kSteps - 0.1) {
      ++treads;
      // On a tread: a whole number of rises up, over the staircase.
      EXPECT_NEAR(f / kRise, std::round(f / kRise), 1e-3) << f;
      EXPECT_GT(v.position.x(), 4.0);
      EXPECT_GT(v.position.y(), 1.5);
      EXPECT_LT(v.position.y(), 2.5);
    }
  }
  EXPECT_GE(treads, 1);
  ASSERT_GE(lower, 0);
  ASSERT_GE(upper, 0);
  const std::vector<int> path = g.shortestPath(lower, upper);
  ASSERT_GE(path.size(), 3u);
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    // No edge climbs more than the staircase's slope allows.
    const Vec3& a = g.viewpoint(path[k]).position;
    const Vec3& b = g.viewpoint(path[k + 1]).position;
    EXPECT_LE(std::abs(b.z() - a.z()), kRise / kRun * std::hypot(b.x() - a.x(), b.y() - a.y()) + kRise + 0.01);
  }
}

TEST(GraphBuilder, BadOptionsAndEmptyScene) {
  const scene::Robot robot;
  GraphBuildOptions o;
  o.spacing = 0;
  EXPECT_THROW(buildNavGraph(twoRooms(), robot, o, "x"), InvalidArgument);
  o = GraphBuildOptions{};
  scene::Robot bad;
  bad.baseRadius = -1;
  EXPECT_THROW(buildNavGraph(twoRooms(), bad, o, "x"), InvalidArgument);
  // A scene without walkable floor gives an empty graph.
  Scene s;
  MeshBuilder mb(s);
  addAabb(mb, 0, 0, 0, 0.2f, 0.2f, 3, {kWall, -1, -1});
  const GraphBuildResult r = buildNavGraph(finish(s, "pole"), robot, o, "pole");
  EXPECT_EQ(r.graph->size(), 0);
  EXPECT_EQ(r.graph->toJson(), "[]");
}

TEST(GraphBuilder, ProceduralHousesAreMatterportLike) {
  const scene::Robot robot;
  for (uint64_t seed : {2u, 11u}) {  // one floor; two floors with a staircase
    scene::HouseOptions ho;
    ho.seed = seed;
    const auto house = scene::generateHouse(ho);
    GraphBuildOptions o;
    o.seed = seed;
    const GraphBuildResult r = buildNavGraph(house, robot, o, house->name);
    const NavGraph& g = *r.graph;
    SCOPED_TRACE(house->name);
    // Every walkable region is one graph piece (repair joined what sweeps left apart).
    EXPECT_EQ(r.components, r.regions);
    const GraphStats st = statsOf(r);
    EXPECT_GE(st.meanEdge, 1.6);
    EXPECT_LE(st.meanEdge, 2.8);
    EXPECT_GE(st.meanDegree, 3.0);
    EXPECT_LE(st.meanDegree, 5.5);
    EXPECT_LT(r.seconds, 10.0);
    // Viewpoints stand on a level's floor or on the stairs, under the ceiling.
    int offLevel = 0;
    for (const Viewpoint& v : g.viewpoints()) {
      bool onLevel = false;
      for (const auto& level : house->levels) onLevel = onLevel || std::abs(v.floorHeight() - level.floorZ) < 0.05;
      offLevel += onLevel ? 0 : 1;
    }
    if (house->levels.size() >= 2) {
      EXPECT_GE(offLevel, 1);  // on treads
      int low = -1, high = -1;
      for (const Viewpoint& v : g.viewpoints()) {
        if (std::abs(v.floorHeight() - house->levels[0].floorZ) < 0.05) low = v.index;
        if (std::abs(v.floorHeight() - house->levels[1].floorZ) < 0.05) high = v.index;
      }
      ASSERT_GE(low, 0);
      ASSERT_GE(high, 0);
      EXPECT_TRUE(std::isfinite(g.distance(low, high)));
    } else {
      EXPECT_EQ(offLevel, 0);
    }
  }
}

TEST(GraphBuilder, ProceduralGraphIsTheSameOnEveryCpu) {
  // The ray casts behind a graph use Embree's portable kernels, so a house's graph is the same
  // bytes on every x86-64 CPU (the widest kernels gave other edges on AVX2 than on AVX-512). A
  // change of these figures means the default dataset changed: every figure made on it too.
  scene::HouseOptions ho;
  ho.seed = 11;  // two floors with a staircase
  const auto house = scene::generateHouse(ho);
  GraphBuildOptions o;
  o.seed = 11;
  o.threads = 2;
  const GraphBuildResult r = buildNavGraph(house, scene::Robot(), o, house->name);
  const std::string json = r.graph->toJson();
  uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (unsigned char c : json) h = (h ^ c) * 1099511628211ull;
  EXPECT_EQ(r.graph->size(), 62u);
  EXPECT_EQ(r.graph->edges().size(), 130u);
  EXPECT_EQ(h, 0x2086a8f704dec5adull) << std::hex << h;
}

TEST(GraphBuilder, CommandLineWritesConnectivityFolder) {
  JUSTASK_REQUIRE_PROGRAM();
  const std::string dir = justask::testing::freshDir("navgraph_build");
  const std::string mesh = dir + "/tworooms.obj";
  scene::writeObj(*twoRooms(), mesh);
  const std::string out = dir + "/connectivity";
  std::filesystem::create_directories(out);
  const std::string cmd = std::string(JUSTASK_BINARY) + " navgraph build --scene '" + mesh + "' --out '" + out +
                          "' --seed 3 > '" + dir + "/log.txt' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << readFile(dir + "/log.txt");
  const std::string log = readFile(dir + "/log.txt");
  EXPECT_NE(log.find("mean length"), std::string::npos) << log;
  EXPECT_NE(log.find("build"), std::string::npos) << log;
  const std::string first = readFile(out + "/tworooms_connectivity.json");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << readFile(dir + "/log.txt");
  EXPECT_EQ(readFile(out + "/tworooms_connectivity.json"), first);  // deterministic
  EXPECT_EQ(readFile(out + "/scans.txt"), "tworooms\n");             // listed once
  const NavGraphSet set = NavGraphSet::load(out);
  ASSERT_EQ(set.size(), 1);
  EXPECT_GE(set.at(0).size(), 6);
  EXPECT_EQ(computeGraphStats(set).components, 1);
  // A file target and a missing mesh.
  const std::string file = dir + "/one.json";
  ASSERT_EQ(std::system((std::string(JUSTASK_BINARY) + " navgraph build --scene '" + mesh + "' --out '" + file +
                         "' --scan other > /dev/null 2>&1").c_str()),
            0);
  EXPECT_EQ(NavGraph::loadFile(file)->scan(), "one");
  EXPECT_NE(std::system((std::string(JUSTASK_BINARY) + " navgraph build --scene '" + dir +
                         "/missing.obj' --out '" + file + "' > /dev/null 2>&1").c_str()),
            0);
}

}  // namespace
}  // namespace justask::navgraph
