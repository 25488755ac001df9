// Procedural textures, furniture placement and the GLB / OBJ exporters.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "../../scene/src/furniture.h"
#include "../../scene/src/textures.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/scene/mesh_builder.h"
#include "justask/scene/mesh_io.h"
#include "justask/scene/mpcat40.h"
#include "justask/scene/scene_export.h"
#include "justask/scene/semantic_json.h"
#include "test_util.h"

namespace fs = std::filesystem;
using namespace justask::scene;

namespace {

const char kRoomCodes[] = "bakldhocjtfez";

// A room of the given code with a doorway on its south wall and a window on its north
// wall, like the ones the house generator passes in.
RoomSpace sampleRoom(char code, int roomIndex, float x0, float y0, float w, float d) {
  RoomSpace r;
  r.room = roomIndex;
  r.code = code;
  r.interior = {x0, y0, x0 + w, y0 + d};
  r.floorZ = 0;
  r.ceilingZ = 2.6f;
  const float doorX = x0 + std::min(0.5f, w * 0.2f);
  r.wallOpenings.push_back({doorX, y0 - 0.1f, doorX + 0.9f, y0});                     // doorway
  r.keepClear.push_back({doorX, y0, doorX + 0.9f, y0 + 0.9f});                        // in front of it
  const float winX = x0 + w * 0.5f;
  if (w > 2.0f) r.wallOpenings.push_back({winX - 0.5f, y0 + d, winX + 0.5f, y0 + d + 0.1f});  // window
  if (d > 3.0f) {  // a second doorway on the east wall
    r.wallOpenings.push_back({x0 + w, y0 + d - 1.4f, x0 + w + 0.1f, y0 + d - 0.5f});
    r.keepClear.push_back({x0 + w - 0.9f, y0 + d - 1.4f, x0 + w, y0 + d - 0.5f});
  }
  return r;
}

// Room sizes that suit each type.
std::pair<float, float> sizeFor(char code) {
  switch (code) {
    case 'b': return {3.6f, 4.0f};
    case 'a': return {2.4f, 2.8f};
    case 'k': return {3.8f, 4.2f};
    case 'l': return {4.6f, 5.2f};
    case 'f': return {4.2f, 4.6f};
    case 'd': return {3.6f, 4.0f};
    case 'h': return {1.3f, 5.0f};
    case 'o': return {3.0f, 3.2f};
    case 'c': return {1.6f, 1.8f};
    case 'j': return {2.2f, 2.6f};
    case 't': return {1.3f, 1.8f};
    case 'e': return {2.2f, 2.6f};
    default: return {3.0f, 3.0f};
  }
}

struct Furnished {
  Scene scene;
  HouseStyle style;
  std::vector<RoomSpace> rooms;
};

// Style + one furnished room per code, rooms side by side along x, each with a floor quad.
Furnished furnishAll(uint64_t seed, const std::string& codes) {
  Furnished f;
  f.scene.name = "test_house";
  MeshBuilder mb(f.scene);
  std::mt19937_64 rng(seed);
  f.style = makeHouseStyle(rng, mb);
  float x = 0;
  for (size_t k = 0; k < codes.size(); ++k) {
    const auto [w, d] = sizeFor(codes[k]);
    RoomSpace r = sampleRoom(codes[k], int(k), x, 0, w, d);
    Room room;
    room.index = int(k);
    room.code = codes[k];
    room.type = regionTypeName(codes[k]);
    room.polygon = {{x, 0}, {x + w, 0}, {x + w, d}, {x, d}};
    room.box.extend({x, 0, 0});
    room.box.extend({x + w, d, 2.6f});
    f.scene.rooms.push_back(room);
    mb.addQuad({x, 0, 0}, {x + w, 0, 0}, {x + w, d, 0}, {x, d, 0}, f.style.floorWood,
               SemanticIds{mpcat40Index("floor"), -1, int(k)});
    furnishRoom(r, f.style, rng, mb, f.scene.objects);
    f.rooms.push_back(r);
    x += w + 0.2f;
  }
  f.scene.levels.push_back({0, 0.0f, 2.6f});
  f.scene.finalize();
  return f;
}

// World corners (x, y) of an object's box footprint.
std::vector<Vec2f> footCorners(const SceneObject& o) {
  std::vector<Vec2f> c;
  for (float a : {-1.0f, 1.0f}) {
    for (float b : {-1.0f, 1.0f}) {
      c.push_back({o.center.x() + a * o.halfSize.x() * o.axis0.x() + b * o.halfSize.y() * o.axis1.x(),
                   o.center.y() + a * o.halfSize.x() * o.axis0.y() + b * o.halfSize.y() * o.axis1.y()});
    }
  }
  return c;
}

Rect footRect(const SceneObject& o) {
  Rect r{1e9f, 1e9f, -1e9f, -1e9f};
  for (const auto& p : footCorners(o)) {
    r.x0 = std::min(r.x0, p.x());
    r.y0 = std::min(r.y0, p.y());
    r.x1 = std::max(r.x1, p.x());
    r.y1 = std::max(r.y1, p.y());
  }
  return r;
}

bool rectsOverlap(const Rect& a, const Rect& b, float tol) {
  return a.x0 < b.x1 - tol && b.x0 < a.x1 - tol && a.y0 < b.y1 - tol && b.y0 < a.y1 - tol;
}

// Whether the robot (a disc of `radius`) can get between every pair of keepClear areas,
// with furniture standing on the floor (bottom below 0.3 m) as obstacles; 5 cm cells.
bool keepClearConnected(const RoomSpace& r, const std::vector<SceneObject>& objects, float radius) {
  const float cell = 0.05f;
  const int nx = int(std::ceil((r.interior.x1 - r.interior.x0) / cell));
  const int ny = int(std::ceil((r.interior.y1 - r.interior.y0) / cell));
  std::vector<Rect> obstacles;
  for (const auto& o : objects) {
    if (o.room == r.room && o.center.z() - o.halfSize.z() < r.floorZ + 0.3f) obstacles.push_back(footRect(o));
  }
  auto free = [&](int i, int j) {
    const float px = r.interior.x0 + (float(i) + 0.5f) * cell, py = r.interior.y0 + (float(j) + 0.5f) * cell;
    for (const auto& b : obstacles) {
      const float dx = std::max({b.x0 - px, 0.0f, px - b.x1}), dy = std::max({b.y0 - py, 0.0f, py - b.y1});
      if (dx * dx + dy * dy < radius * radius) return false;
    }
    return true;
  };
  std::vector<int> label(size_t(nx * ny), -1);
  std::vector<int> stack;
  int comps = 0;
  for (int s = 0; s < nx * ny; ++s) {
    if (label[size_t(s)] >= 0 || !free(s % nx, s / nx)) continue;
    stack.assign(1, s);
    label[size_t(s)] = comps;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      const int i = c % nx, j = c / nx;
      const int nb[4][2] = {{i + 1, j}, {i - 1, j}, {i, j + 1}, {i, j - 1}};
      for (const auto& n : nb) {
        if (n[0] < 0 || n[1] < 0 || n[0] >= nx || n[1] >= ny) continue;
        const int k = n[1] * nx + n[0];
        if (label[size_t(k)] < 0 && free(n[0], n[1])) {
          label[size_t(k)] = comps;
          stack.push_back(k);
        }
      }
    }
    ++comps;
  }
  std::set<int> reached;
  for (const auto& k : r.keepClear) {
    std::set<int> here;
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const float px = r.interior.x0 + (float(i) + 0.5f) * cell, py = r.interior.y0 + (float(j) + 0.5f) * cell;
        if (px > k.x0 + radius && px < k.x1 - radius && py > k.y0 && py < k.y1 && label[size_t(j * nx + i)] >= 0) {
          here.insert(label[size_t(j * nx + i)]);
        }
      }
    }
    if (here.empty()) return false;
    reached.insert(*here.begin());
  }
  return reached.size() <= 1;
}

std::string tempDir(const std::string& name) { return justask::testing::freshDir(name); }

bool sameFileBytes(const std::string& a, const std::string& b) { return justask::readFile(a) == justask::readFile(b); }

}  // namespace

// ---------------------------------------------------------------------------------------------

TEST(TexturesTest, DeterministicDistinctAndSeamless) {
  const TextureKind kinds[] = {TextureKind::Wood,   TextureKind::Tile,       TextureKind::Carpet,
                               TextureKind::Paint,  TextureKind::Fabric,     TextureKind::Marble,
                               TextureKind::WoodPlanks, TextureKind::Brick,  TextureKind::Painting};
  for (TextureKind kind : kinds) {
    std::mt19937_64 a(7), b(7), c(8);
    const auto ta = makeTexture(kind, a), tb = makeTexture(kind, b), tc = makeTexture(kind, c);
    ASSERT_EQ(ta->width, 256);
    ASSERT_EQ(ta->height, 256);
    ASSERT_EQ(ta->rgb.size(), 256u * 256u * 3u);
    EXPECT_EQ(ta->rgb, tb->rgb) << "kind " << int(kind);
    EXPECT_NE(ta->rgb, tc->rgb) << "kind " << int(kind);
    if (kind == TextureKind::Painting) continue;
    // Seamless: the step across the wrap-around edge is like a step inside the image.
    auto px = [&](int x, int y, int ch) { return float(ta->rgb[(size_t(y) * 256 + size_t(x)) * 3 + size_t(ch)]); };
    double wrapX = 0, innerX = 0, wrapY = 0, innerY = 0;
    for (int k = 0; k < 256; ++k) {
      for (int ch = 0; ch < 3; ++ch) {
        wrapX += std::abs(px(255, k, ch) - px(0, k, ch));
        innerX += std::abs(px(127, k, ch) - px(128, k, ch));
        wrapY += std::abs(px(k, 255, ch) - px(k, 0, ch));
        innerY += std::abs(px(k, 127, ch) - px(k, 128, ch));
      }
    }
    EXPECT_LE(wrapX, 2.5 * innerX + 3 * 256) << "kind " << int(kind);
    EXPECT_LE(wrapY, 2.5 * innerY + 3 * 256) << "kind " << int(kind);
  }
}

TEST(TexturesTest, HouseStyleHasEveryMaterial) {
  Scene s;
  MeshBuilder mb(s);
  std::mt19937_64 rng(3);
  const HouseStyle st = makeHouseStyle(rng, mb);
  const int n = int(s.materials.size());
  for (int m : {st.floorWood, st.floorTile, st.floorCarpet, st.floorMarble, st.bathroomWallTile, st.ceiling, st.door,
                st.doorFrame, st.windowGlass, st.windowFrame, st.stairs, st.railing, st.lightWood, st.darkWood, st.metal,
                st.ceramic, st.mirror, st.screen, st.plant, st.pot, st.counterTop, st.bedding, st.towel, st.lamp,
                st.brick, st.paintedWood, st.soil}) {
    EXPECT_GE(m, 0);
    EXPECT_LT(m, n);
  }
  for (const auto* v : {&st.wallPaints, &st.fabrics, &st.pictures, &st.accents}) {
    EXPECT_FALSE(v->empty());
    for (int m : *v) {
      EXPECT_GE(m, 0);
      EXPECT_LT(m, n);
    }
  }
  EXPECT_GE(s.textures.size(), 12u);
  EXPECT_LE(s.textures.size(), 20u);
  std::set<std::string> names;
  for (const auto& t : s.textures) names.insert(t->name);
  EXPECT_EQ(names.size(), s.textures.size()) << "texture names are unique";
  for (const auto& m : s.materials) {
    for (float c : {m.diffuse.x(), m.diffuse.y(), m.diffuse.z()}) {
      EXPECT_GE(c, 0.0f);
      EXPECT_LE(c, 1.0f);
    }
    if (m.texture >= 0) {
      const Vec3f mean = meanColor(*s.textures[size_t(m.texture)]);
      EXPECT_NEAR(m.diffuse.x(), mean.x(), 1e-6f) << m.name;
      EXPECT_NEAR(m.diffuse.z(), mean.z(), 1e-6f) << m.name;
    }
  }
  // Houses differ.
  Scene s2;
  MeshBuilder mb2(s2);
  std::mt19937_64 rng2(4);
  makeHouseStyle(rng2, mb2);
  ASSERT_EQ(s2.textures.size(), s.textures.size());
  EXPECT_NE(s2.textures[size_t(s2.materials[size_t(st.floorWood)].texture)]->rgb,
            s.textures[size_t(s.materials[size_t(st.floorWood)].texture)]->rgb);
}

TEST(FurnitureTest, EveryRoomCodeGivesConsistentObjects) {
  for (uint64_t seed : {1u, 2u, 3u, 4u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Furnished f = furnishAll(seed, kRoomCodes);
    const Scene& s = f.scene;
    std::vector<int> perRoom(f.rooms.size(), 0);
    std::vector<size_t> tris(s.objects.size(), 0);
    for (size_t k = 0; k < s.objects.size(); ++k) {
      const SceneObject& o = s.objects[k];
      EXPECT_EQ(o.index, int(k));
      ASSERT_GE(o.room, 0);
      ASSERT_LT(size_t(o.room), f.rooms.size());
      const RoomSpace& r = f.rooms[size_t(o.room)];
      SCOPED_TRACE(std::string("room code ") + r.code + ", " + o.categoryName);
      ++perRoom[size_t(o.room)];
      ASSERT_GE(o.category, 0);
      ASSERT_LT(o.category, kMpcat40Count);
      EXPECT_EQ(o.categoryName, mpcat40()[size_t(o.category)].name);
      for (const auto& p : footCorners(o)) {
        EXPECT_GE(p.x(), r.interior.x0 - 1e-3f);
        EXPECT_LE(p.x(), r.interior.x1 + 1e-3f);
        EXPECT_GE(p.y(), r.interior.y0 - 1e-3f);
        EXPECT_LE(p.y(), r.interior.y1 + 1e-3f);
      }
      EXPECT_GE(o.center.z() - o.halfSize.z(), r.floorZ - 1e-3f);
      EXPECT_LE(o.center.z() + o.halfSize.z(), r.ceilingZ + 1e-3f);
      for (const auto& k : r.keepClear) EXPECT_FALSE(rectsOverlap(footRect(o), k, 1e-4f)) << "in a keepClear area";
    }
    // Triangle semantics agree with the objects, and every vertex lies in its object's box.
    for (size_t t = 0; t < s.triangleCount(); ++t) {
      const SemanticIds& ids = s.triangleSemantics[t];
      if (ids.instance < 0) continue;
      ASSERT_LT(size_t(ids.instance), s.objects.size());
      const SceneObject& o = s.objects[size_t(ids.instance)];
      EXPECT_EQ(ids.category, o.category);
      EXPECT_EQ(ids.room, o.room);
      ++tris[size_t(ids.instance)];
      for (int v = 0; v < 3; ++v) {
        const Vec3f& p = s.positions[s.indices[3 * t + size_t(v)]];
        const Vec3f d{p.x() - o.center.x(), p.y() - o.center.y(), p.z() - o.center.z()};
        const float a = d.x() * o.axis0.x() + d.y() * o.axis0.y(), b = d.x() * o.axis1.x() + d.y() * o.axis1.y();
        ASSERT_LE(std::abs(a), o.halfSize.x() + 1e-3f) << o.categoryName;
        ASSERT_LE(std::abs(b), o.halfSize.y() + 1e-3f) << o.categoryName;
        ASSERT_LE(std::abs(d.z()), o.halfSize.z() + 1e-3f) << o.categoryName;
      }
    }
    for (size_t k = 0; k < tris.size(); ++k) EXPECT_GT(tris[k], 0u) << "object " << k << " has no triangles";
    for (size_t r = 0; r < f.rooms.size(); ++r) {
      EXPECT_GE(perRoom[r], 3) << "room code " << f.rooms[r].code;
      EXPECT_TRUE(keepClearConnected(f.rooms[r], s.objects, 0.2f)) << "room code " << f.rooms[r].code
                                                                    << ": the doorways are not connected";
    }
  }
}

TEST(FurnitureTest, FloorFurnitureDoesNotOverlap) {
  auto tucks = [](const std::string& a, const std::string& b) {
    const bool seat = a == "chair" || a == "stool", under = b == "table" || b == "counter";
    return seat && under;
  };
  for (uint64_t seed : {11u, 12u, 13u, 14u}) {
    const Furnished f = furnishAll(seed, kRoomCodes);
    const auto& objs = f.scene.objects;
    for (size_t i = 0; i < objs.size(); ++i) {
      for (size_t j = i + 1; j < objs.size(); ++j) {
        const SceneObject &a = objs[i], &b = objs[j];
        if (a.room != b.room || a.categoryName == "curtain" || b.categoryName == "curtain") continue;
        if (a.center.z() - a.halfSize.z() > 0.05f || b.center.z() - b.halfSize.z() > 0.05f) continue;  // not on the floor
        if (tucks(a.categoryName, b.categoryName) || tucks(b.categoryName, a.categoryName)) continue;
        EXPECT_FALSE(rectsOverlap(footRect(a), footRect(b), 0.01f))
            << a.categoryName << " " << i << " and " << b.categoryName << " " << j << " overlap (seed " << seed << ")";
      }
    }
  }
}

TEST(FurnitureTest, HouseReachesManyCategoriesAndTriangles) {
  const std::string codes = "lkdbbaohc";
  std::set<std::string> all;
  size_t tris = 0;
  for (uint64_t seed : {21u, 22u, 23u}) {
    const Furnished f = furnishAll(seed, codes);
    std::set<std::string> cats;
    for (const auto& o : f.scene.objects) cats.insert(o.categoryName);
    all.insert(cats.begin(), cats.end());
    EXPECT_GE(cats.size(), 15u) << "seed " << seed;
    tris += f.scene.triangleCount();
    std::cout << "[ figures  ] seed " << seed << ": rooms " << codes << ", objects " << f.scene.objects.size()
              << ", categories " << cats.size() << ", triangles " << f.scene.triangleCount() << "\n";
  }
  {
    const Furnished f = furnishAll(21, codes);
    std::map<std::string, size_t> perCat;
    for (const auto& ids : f.scene.triangleSemantics) {
      if (ids.instance >= 0) perCat[f.scene.objects[size_t(ids.instance)].categoryName]++;
    }
    std::string line;
    for (const auto& [c, n] : perCat) line += c + " " + std::to_string(n) + ", ";
    std::cout << "[ figures  ] triangles per category (seed 21): " << line << "\n";
  }
  std::string list;
  for (const auto& c : all) list += c + " ";
  std::cout << "[ figures  ] categories over 3 houses (" << all.size() << "): " << list << "\n";
  EXPECT_GE(all.size(), 20u);
  EXPECT_GE(tris / 3, 30000u);
  // Per room type.
  {
    Scene s;
    MeshBuilder mb(s);
    std::mt19937_64 rng(9);
    const auto t0 = std::chrono::steady_clock::now();
    const HouseStyle st = makeHouseStyle(rng, mb);
    const auto t1 = std::chrono::steady_clock::now();
    float x = 0;
    for (char c : codes) {
      const auto [w, d] = sizeFor(c);
      furnishRoom(sampleRoom(c, 0, x, 0, w, d), st, rng, mb, s.objects);
      x += w + 0.2f;
    }
    const auto t2 = std::chrono::steady_clock::now();
    std::cout << "[ figures  ] makeHouseStyle " << std::chrono::duration<double, std::milli>(t1 - t0).count()
              << " ms, furnishRoom x" << codes.size() << " " << std::chrono::duration<double, std::milli>(t2 - t1).count()
              << " ms\n";
  }
  for (const char* c = kRoomCodes; *c; ++c) {
    const Furnished f = furnishAll(5, std::string(1, *c));
    std::set<std::string> cats;
    for (const auto& o : f.scene.objects) cats.insert(o.categoryName);
    std::cout << "[ figures  ] room '" << *c << "': " << f.scene.objects.size() << " objects, " << cats.size()
              << " categories, " << f.scene.triangleCount() << " triangles\n";
  }
}

TEST(FurnitureTest, DeterministicFromTheSeed) {
  const Furnished a = furnishAll(31, "blk"), b = furnishAll(31, "blk"), c = furnishAll(32, "blk");
  ASSERT_EQ(a.scene.positions.size(), b.scene.positions.size());
  EXPECT_EQ(0, std::memcmp(a.scene.positions.data(), b.scene.positions.data(), a.scene.positions.size() * sizeof(Vec3f)));
  EXPECT_EQ(a.scene.objects.size(), b.scene.objects.size());
  const bool same = a.scene.positions.size() == c.scene.positions.size() &&
                    std::memcmp(a.scene.positions.data(), c.scene.positions.data(),
                                a.scene.positions.size() * sizeof(Vec3f)) == 0;
  EXPECT_FALSE(same);
}

TEST(FurnitureTest, RoomWithoutSpaceStaysEmpty) {
  Scene s;
  MeshBuilder mb(s);
  std::mt19937_64 rng(1);
  const HouseStyle st = makeHouseStyle(rng, mb);
  RoomSpace r;
  r.code = 'b';
  r.interior = {0, 0, 0.6f, 0.6f};
  r.keepClear.push_back({0, 0, 0.6f, 0.6f});
  std::vector<SceneObject> objects;
  furnishRoom(r, st, rng, mb, objects);
  for (const auto& o : objects) {
    EXPECT_FALSE(rectsOverlap(footRect(o), r.keepClear[0], 1e-4f)) << o.categoryName;
  }
}

// ---------------------------------------------------------------------------------------------

namespace {

Furnished exportScene() { return furnishAll(41, "ba"); }

std::set<std::string> expectedGroupNames(const Scene& s) {
  std::set<std::string> names;
  for (size_t t = 0; t < s.triangleCount(); ++t) {
    names.insert(semanticMeshName(s.triangleSemantics[t]) + "_m" + std::to_string(s.triangleMaterial[t]));
  }
  return names;
}

void checkImported(const aiScene* imp, const Scene& s, const std::string& what) {
  ASSERT_NE(imp, nullptr) << what;
  size_t faces = 0;
  std::set<std::string> names;
  for (unsigned k = 0; k < imp->mNumMeshes; ++k) {
    faces += imp->mMeshes[k]->mNumFaces;
    const std::string name = imp->mMeshes[k]->mName.C_Str();
    SemanticIds ids;
    EXPECT_TRUE(parseSemanticMeshName(name, ids)) << what << ": mesh '" << name << "'";
    names.insert(name);
  }
  EXPECT_EQ(faces, s.triangleCount()) << what;
  const std::set<std::string> expected = expectedGroupNames(s);
  for (const auto& n : expected) EXPECT_TRUE(names.count(n)) << what << ": no mesh named " << n;
}

}  // namespace

TEST(SceneExportTest, GlbIsByteStableAndLoadsBack) {
  const Furnished f = exportScene();
  const std::string dir = tempDir("glb_export");
  writeGlb(f.scene, dir + "/a.glb");
  writeGlb(f.scene, dir + "/b.glb");
  EXPECT_TRUE(sameFileBytes(dir + "/a.glb", dir + "/b.glb"));
  const std::string bytes = justask::readFile(dir + "/a.glb");
  ASSERT_GE(bytes.size(), 12u);
  EXPECT_EQ(bytes.substr(0, 4), "glTF");

  Assimp::Importer importer;
  const aiScene* imp = importer.ReadFile(dir + "/a.glb", 0);
  ASSERT_NE(imp, nullptr) << importer.GetErrorString();
  checkImported(imp, f.scene, "GLB");
  // Every texture is embedded (the JSON lists one PNG image each); assimp imports the ones
  // that the meshes' materials use.
  uint32_t jsonLength = 0;
  std::memcpy(&jsonLength, bytes.data() + 12, 4);
  const std::string json = bytes.substr(20, jsonLength);
  size_t images = 0;
  for (size_t at = json.find("image/png"); at != std::string::npos; at = json.find("image/png", at + 1)) ++images;
  EXPECT_EQ(images, f.scene.textures.size());
  std::set<int> usedTextures;
  for (int m : f.scene.triangleMaterial) {
    if (f.scene.materials[size_t(m)].texture >= 0) usedTextures.insert(f.scene.materials[size_t(m)].texture);
  }
  EXPECT_EQ(imp->mNumTextures, unsigned(usedTextures.size()));
  int textured = 0;
  for (unsigned k = 0; k < imp->mNumMaterials; ++k) {
    aiString path;
    if (imp->mMaterials[k]->GetTexture(aiTextureType_DIFFUSE, 0, &path) == AI_SUCCESS) {
      ++textured;
      EXPECT_EQ(path.C_Str()[0], '*');
      const aiTexture* tex = imp->GetEmbeddedTexture(path.C_Str());
      ASSERT_NE(tex, nullptr) << path.C_Str();
      EXPECT_EQ(tex->mHeight, 0u) << "compressed (PNG) texture";
      EXPECT_TRUE(tex->CheckFormat("png"));
      aiColor4D base;
      if (imp->mMaterials[k]->Get(AI_MATKEY_BASE_COLOR, base) == AI_SUCCESS) {
        EXPECT_FLOAT_EQ(base.r, 1.0f) << "textured materials are not tinted";
      }
    }
  }
  EXPECT_EQ(textured, int(usedTextures.size()));
  // No temporary files left behind.
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos);
}

TEST(SceneExportTest, ObjIsByteStableAndLoadsBack) {
  const Furnished f = exportScene();
  const std::string a = tempDir("obj_export_a"), b = tempDir("obj_export_b");
  writeObj(f.scene, a + "/house.obj");
  writeObj(f.scene, b + "/house.obj");
  EXPECT_TRUE(sameFileBytes(a + "/house.obj", b + "/house.obj"));
  EXPECT_TRUE(sameFileBytes(a + "/house.mtl", b + "/house.mtl"));
  size_t pngs = 0;
  for (const auto& e : fs::directory_iterator(a + "/textures")) {
    ++pngs;
    EXPECT_TRUE(sameFileBytes(e.path().string(), b + "/textures/" + e.path().filename().string()));
  }
  EXPECT_EQ(pngs, f.scene.textures.size());
  const std::string mtl = justask::readFile(a + "/house.mtl");
  EXPECT_NE(mtl.find("map_Kd textures/"), std::string::npos);
  EXPECT_NE(justask::readFile(a + "/house.obj").find("mtllib house.mtl"), std::string::npos);

  Assimp::Importer importer;
  const aiScene* imp = importer.ReadFile(a + "/house.obj", 0);
  ASSERT_NE(imp, nullptr) << importer.GetErrorString();
  checkImported(imp, f.scene, "OBJ");
  // Materials come back with their textures.
  int textured = 0;
  for (unsigned k = 0; k < imp->mNumMaterials; ++k) {
    aiString path;
    if (imp->mMaterials[k]->GetTexture(aiTextureType_DIFFUSE, 0, &path) == AI_SUCCESS) {
      ++textured;
      EXPECT_TRUE(fs::exists(a + "/" + path.C_Str())) << path.C_Str();
    }
  }
  EXPECT_GT(textured, 10);
}

namespace {

// Per-triangle key (quantized corner positions in order) -> (semantic ids, centroid UV).
std::map<std::array<long, 9>, std::pair<SemanticIds, Vec2f>> triangleTable(const Scene& s) {
  std::map<std::array<long, 9>, std::pair<SemanticIds, Vec2f>> table;
  for (size_t t = 0; t < s.triangleCount(); ++t) {
    std::array<long, 9> key{};
    Vec2f uv{0, 0};
    for (size_t c = 0; c < 3; ++c) {
      const uint32_t v = s.indices[3 * t + c];
      key[3 * c] = std::lround(s.positions[v].x() * 1e4f);  // the OBJ keeps 0.1 mm
      key[3 * c + 1] = std::lround(s.positions[v].y() * 1e4f);
      key[3 * c + 2] = std::lround(s.positions[v].z() * 1e4f);
      if (!s.uvs.empty()) uv = {uv.x() + s.uvs[v].x() / 3.0f, uv.y() + s.uvs[v].y() / 3.0f};
    }
    // Corners in a canonical rotation (the winding stays part of the key).
    std::array<long, 9> best = key;
    for (int r = 1; r < 3; ++r) {
      std::array<long, 9> rot{};
      for (int k = 0; k < 9; ++k) rot[size_t(k)] = key[size_t((k + 3 * r) % 9)];
      best = std::min(best, rot);
    }
    table[best] = {s.triangleSemantics[t], uv};
  }
  return table;
}

// loadScene gives back the triangles with their semantic ids and UVs.
void checkRoundTrip(const Scene& original, const std::string& path) {
  const auto loaded = loadScene(path);
  ASSERT_EQ(loaded->triangleCount(), original.triangleCount()) << path;
  const auto want = triangleTable(original), got = triangleTable(*loaded);
  size_t same = 0, sameUv = 0;
  for (const auto& [key, value] : got) {
    auto it = want.find(key);
    if (it == want.end()) continue;
    same += it->second.first == value.first;
    sameUv += std::abs(it->second.second.x() - value.second.x()) < 2e-3f && std::abs(it->second.second.y() - value.second.y()) < 2e-3f;
  }
  EXPECT_GE(double(same), 0.99 * double(want.size())) << path << ": semantic ids lost";
  EXPECT_GE(double(sameUv), 0.99 * double(want.size())) << path << ": UVs changed (flipped?)";
  EXPECT_EQ(loaded->objects.size(), original.objects.size()) << path << ": semantic sidecar";
}

}  // namespace

TEST(SceneExportTest, LoadSceneReadsBackIdsAndUvs) {
  Furnished f = exportScene();
  f.scene.name = "roundTrip";
  const std::string dir = tempDir("scan_round_trip");
  writeScanFolder(f.scene, dir);
  checkRoundTrip(f.scene, dir + "/roundTrip/roundTrip.glb");
  checkRoundTrip(f.scene, dir + "/roundTrip/roundTrip.obj");
}

TEST(SceneExportTest, ScanFolderHasEveryFile) {
  Furnished f = exportScene();
  f.scene.name = "procHouse0001";
  const std::string dir = tempDir("scan_folder");
  writeScanFolder(f.scene, dir);
  const std::string scan = dir + "/procHouse0001/procHouse0001";
  for (const char* ext : {".glb", ".obj", ".mtl", "_semantic.json"}) EXPECT_TRUE(fs::exists(scan + ext)) << ext;
  EXPECT_EQ(justask::readFile(scan + "_semantic.json"), semanticJson(f.scene));
  Scene back;
  readSemanticJson(scan + "_semantic.json", back);
  EXPECT_EQ(back.objects.size(), f.scene.objects.size());
  EXPECT_EQ(back.rooms.size(), f.scene.rooms.size());
  size_t pngs = 0;
  for (const auto& e : fs::directory_iterator(dir + "/procHouse0001/textures")) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, f.scene.textures.size());
  // Writing again gives the same bytes.
  const std::string dir2 = tempDir("scan_folder_again");
  writeScanFolder(f.scene, dir2);
  for (const char* ext : {".glb", ".obj", ".mtl", "_semantic.json"}) {
    EXPECT_TRUE(sameFileBytes(scan + ext, dir2 + "/procHouse0001/procHouse0001" + ext)) << ext;
  }
}

TEST(SceneExportTest, RejectsSceneWithoutUsableName) {
  Furnished f = exportScene();
  const std::string dir = tempDir("scan_bad_name");
  for (const char* name : {"", "a/b", ".."}) {
    f.scene.name = name;
    EXPECT_THROW(writeScanFolder(f.scene, dir), justask::InvalidArgument) << name;
  }
}

TEST(SceneExportTest, HouseSizedSceneFigures) {
  const Furnished f = furnishAll(51, "lkdbbbaaohc");
  const std::string dir = tempDir("scan_figures");
  Scene s = f.scene;
  s.name = "figures";
  const auto t0 = std::chrono::steady_clock::now();
  writeScanFolder(s, dir);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto size = [&](const std::string& p) { return double(fs::file_size(dir + "/figures/" + p)) / 1e6; };
  double textures = 0;
  for (const auto& e : fs::directory_iterator(dir + "/figures/textures")) textures += double(fs::file_size(e.path())) / 1e6;
  std::cout << "[ figures  ] " << s.triangleCount() << " triangles, " << s.objects.size() << " objects, "
            << s.textures.size() << " textures: glb " << size("figures.glb") << " MB, obj " << size("figures.obj")
            << " MB, textures " << textures << " MB; writeScanFolder " << seconds << " s\n";
  EXPECT_GT(s.triangleCount(), 20000u);
}
