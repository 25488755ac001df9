// The Embree ray-cast backend against analytic expectations: exact depths in a box room,
// the Lit / Unlit formula, bilinear REPEAT texturing, semantic ids, antialiasing, threads.

#include <algorithm>
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "justask/core/error.h"
#include "justask/renderer/camera.h"
#include "justask/renderer/image.h"
#include "justask/renderer/renderer.h"
#include "justask/scene/mesh_builder.h"
#include "justask/scene/procedural_house.h"
#include "justask/scene/ray_caster.h"
#include "test_util.h"

namespace justask::renderer {
namespace {

using scene::MeshBuilder;
using scene::Scene;
using scene::SemanticIds;
using scene::Vec3f;

constexpr double kPi = 3.14159265358979323846;
// The box room: [0, 4] x [0, 3] x [0, 2.5] metres.
constexpr double kRoomMax[3] = {4.0, 3.0, 2.5};

std::unique_ptr<Renderer> embree(int threads = 0) {
  BackendRequest req;
  req.backend = Backend::Embree;
  req.threads = threads;
  return createRenderer(req);
}

// The box room with one material per face kind and mpcat40 ids: walls 1, floor 2, ceiling 17;
// each face its own instance (x- 0, x+ 1, y- 2, y+ 3, floor 4, ceiling 5).
std::shared_ptr<const Scene> boxRoom(Vec3f wall = {0.6f, 0.4f, 0.2f}) {
  auto s = std::make_shared<Scene>();
  s->name = "box_room";
  MeshBuilder mb(*s);
  const int mWall = mb.addMaterial({"wall", wall, -1});
  const int mFloor = mb.addMaterial({"floor", {0.2f, 0.5f, 0.3f}, -1});
  const int mCeil = mb.addMaterial({"ceiling", {0.9f, 0.9f, 0.9f}, -1});
  const float X = 4, Y = 3, Z = 2.5f;
  mb.addQuad({0, 0, 0}, {0, Y, 0}, {0, Y, Z}, {0, 0, Z}, mWall, {1, 0, -1});
  mb.addQuad({X, 0, 0}, {X, 0, Z}, {X, Y, Z}, {X, Y, 0}, mWall, {1, 1, -1});
  mb.addQuad({0, 0, 0}, {0, 0, Z}, {X, 0, Z}, {X, 0, 0}, mWall, {1, 2, -1});
  mb.addQuad({0, Y, 0}, {X, Y, 0}, {X, Y, Z}, {0, Y, Z}, mWall, {1, 3, -1});
  mb.addQuad({0, 0, 0}, {X, 0, 0}, {X, Y, 0}, {0, Y, 0}, mFloor, {2, 4, -1});
  mb.addQuad({0, 0, Z}, {0, Y, Z}, {X, Y, Z}, {X, 0, Z}, mCeil, {17, 5, -1});
  s->finalize();
  return s;
}

// Exact ray parameter of the box room's wall hit from inside, and which face (instance id).
double boxHit(const CameraPose& p, const Eigen::Vector3d& d, int& face) {
  const Eigen::Vector3d& o = p.position;
  double best = 1e30;
  for (int a = 0; a < 3; ++a) {
    if (d[size_t(a)] == 0) continue;
    const double bound = d[size_t(a)] > 0 ? kRoomMax[a] : 0.0;
    const double t = (bound - o[a]) / d[size_t(a)];
    if (t < best) {
      best = t;
      face = a == 2 ? (d[2] > 0 ? 5 : 4) : 2 * a + (d[size_t(a)] > 0 ? 1 : 0);
    }
  }
  return best;
}

double norm(const Eigen::Vector3d& d) { return d.norm(); }

int toByte(double c) { return int(std::lround(std::clamp(c, 0.0, 1.0) * 255.0)); }

void saveOnFailure(const ImageRGB& img, const std::string& name) {
  if (!::testing::Test::HasFailure()) return;
  const std::string path = ::testing::TempDir() + name + ".png";
  writeImage(path, img);
  std::cout << "actual image written to " << path << "\n";
}

TEST(EmbreeRenderer, DescribesItself) {
  auto r = embree(2);
  EXPECT_EQ(r->backend(), Backend::Embree);
  EXPECT_NE(r->description().find("embree"), std::string::npos);
  EXPECT_NE(r->description().find("2 threads"), std::string::npos);
}

TEST(EmbreeRenderer, BoxRoomExactDepths) {
  auto r = embree();
  r->setScene(boxRoom());
  RenderSettings s;
  s.width = 64;
  s.height = 48;
  s.rgb = false;
  s.depth = true;
  for (const CameraPose& pose : {CameraPose{{2.0, 1.0, 1.25}, 0.0, 0.0}, CameraPose{{1.3, 2.2, 1.5}, 2.3, -0.4},
                                CameraPose{{3.1, 0.7, 0.9}, 5.1, 0.6}}) {
    const auto basis = cameraBasis(pose.heading, pose.elevation);
    for (bool euclid : {false, true}) {
      s.euclideanDepth = euclid;
      const Frame f = r->render(pose, s);
      ASSERT_EQ(f.depth.width, 64);
      ASSERT_EQ(f.depth.data.size(), size_t(64 * 48));
      EXPECT_TRUE(f.rgb.data.empty());
      EXPECT_TRUE(f.labels.category.empty());
      for (int y = 0; y < s.height; ++y) {
        for (int x = 0; x < s.width; ++x) {
          const auto d = pixelRay(basis, s, x + 0.5, y + 0.5);
          int face = -1;
          const double t = boxHit(pose, d, face);  // the ray's forward component is 1: t = z-depth
          const double expected = euclid ? t * norm(d) : t;
          ASSERT_NEAR(f.depth.data[size_t(y * s.width + x)], expected, 1e-3) << x << "," << y;
        }
      }
    }
  }
  // The centre pixel of the first pose looks straight at the wall y = 3, 2 m away.
  s.euclideanDepth = false;
  s.width = 65;
  s.height = 49;
  const Frame f = r->render({{2.0, 1.0, 1.25}, 0.0, 0.0}, s);
  EXPECT_NEAR(f.depth.data[size_t(24 * 65 + 32)], 2.0, 1e-4);
}

TEST(EmbreeRenderer, NearAndFarPlanesClip) {
  auto r = embree();
  r->setScene(boxRoom());
  RenderSettings s;
  s.width = 16;
  s.height = 12;
  s.depth = true;
  s.semantic = true;
  s.farPlane = 1.5f;  // the wall is 2 m away: nothing
  Frame f = r->render({{2.0, 1.0, 1.25}, 0.0, 0.0}, s);
  const size_t c = size_t(6 * 16 + 8);
  EXPECT_EQ(f.depth.data[c], 0.0f);
  EXPECT_EQ(f.labels.category[c], 0);
  EXPECT_EQ(f.labels.instance[c], -1);
  EXPECT_EQ(f.rgb.at(8, 6)[0], 0);
  s.farPlane = 100;
  s.nearPlane = 2.5f;
  f = r->render({{2.0, 1.0, 1.25}, 0.0, 0.0}, s);
  EXPECT_EQ(f.depth.data[c], 0.0f);
  s.nearPlane = 0.05f;
  f = r->render({{2.0, 1.0, 1.25}, 0.0, 0.0}, s);
  EXPECT_NEAR(f.depth.data[c], 2.0, 0.01);
}

TEST(EmbreeRenderer, LitAndUnlitColoursFollowTheFormula) {
  const Vec3f albedo{0.6f, 0.4f, 0.2f};
  auto r = embree();
  r->setScene(boxRoom(albedo));
  RenderSettings s;
  s.width = 40;
  s.height = 30;
  s.semantic = true;
  const CameraPose pose{{1.5, 1.0, 1.0}, 0.5, 0.1};
  const auto basis = cameraBasis(pose.heading, pose.elevation);
  const double floorC[3] = {0.2, 0.5, 0.3}, ceilC[3] = {0.9, 0.9, 0.9};
  for (Shading sh : {Shading::Lit, Shading::Unlit}) {
    s.shading = sh;
    const Frame f = r->render(pose, s);
    int checked = 0;
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        const auto d = pixelRay(basis, s, x + 0.5, y + 0.5);
        int face = -1;
        boxHit(pose, d, face);
        const double* c = face == 4 ? floorC : face == 5 ? ceilC : nullptr;
        const double a[3] = {c ? c[0] : albedo.x(), c ? c[1] : albedo.y(), c ? c[2] : albedo.z()};
        // Face normals are axis aligned: |n . v| = |d_axis| / |d|.
        const int axis = face / 2;
        const double ndotv = std::abs(d[size_t(axis)]) / norm(d);
        const double k = sh == Shading::Lit ? kAmbient + (1 - kAmbient) * ndotv : 1.0;
        const uint8_t* px = f.rgb.at(x, y);
        // Pixels within 1e-3 of an edge between faces could go either way.
        if (f.labels.instance[size_t(y * s.width + x)] != face) continue;
        for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(int(px[ch]), toByte(a[ch] * k), 1) << x << "," << y;
        ++checked;
      }
    }
    EXPECT_GT(checked, s.width * s.height * 9 / 10);
    saveOnFailure(f.rgb, sh == Shading::Lit ? "embree_box_lit" : "embree_box_unlit");
  }
  // Unlit is the albedo exactly.
  s.shading = Shading::Unlit;
  s.width = 41;
  s.height = 31;
  const Frame f = r->render({{2.0, 1.0, 1.25}, 0.0, 0.0}, s);
  EXPECT_EQ(int(f.rgb.at(20, 15)[0]), 153);
  EXPECT_EQ(int(f.rgb.at(20, 15)[1]), 102);
  EXPECT_EQ(int(f.rgb.at(20, 15)[2]), 51);
}

// A quad x in [-1, 1], z in [0, 2] at y = 2 with a 4x4 texture, UVs 0..2 (REPEAT twice).
std::shared_ptr<const Scene> texturedQuad(std::shared_ptr<scene::Texture>& tex, bool colours) {
  tex = std::make_shared<scene::Texture>();
  tex->name = "checker";
  tex->width = 4;
  tex->height = 4;
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 4; ++x) {
      tex->rgb.push_back(uint8_t(x * 60 + 20));
      tex->rgb.push_back(uint8_t(y * 70 + 10));
      tex->rgb.push_back(uint8_t(((x + y) % 2) * 200 + 30));
    }
  }
  auto s = std::make_shared<Scene>();
  s->name = "textured_quad";
  s->positions = {{-1, 2, 0}, {1, 2, 0}, {1, 2, 2}, {-1, 2, 2}};
  s->uvs = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  if (colours) s->colors = {{1, 1, 1}, {0.5f, 1, 1}, {0.5f, 0.5f, 1}, {1, 0.5f, 1}};
  s->indices = {0, 1, 2, 0, 2, 3};
  s->textures.push_back(tex);
  s->materials.push_back({"tex", {0.1f, 0.1f, 0.1f}, 0});
  s->triangleMaterial = {0, 0};
  s->finalize();
  return s;
}

// Bilinear REPEAT sample, texel x = u W - 0.5, y = (1 - v) H - 0.5, rows top to bottom.
std::array<double, 3> sample(const scene::Texture& t, double u, double v) {
  const double tx = u * t.width - 0.5, ty = (1 - v) * t.height - 0.5;
  const double x0 = std::floor(tx), y0 = std::floor(ty), fx = tx - x0, fy = ty - y0;
  auto wrap = [](long i, long n) { return int(((i % n) + n) % n); };
  std::array<double, 3> out{};
  for (int dy = 0; dy < 2; ++dy) {
    for (int dx = 0; dx < 2; ++dx) {
      const int xi = wrap(long(x0) + dx, t.width), yi = wrap(long(y0) + dy, t.height);
      const double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
      for (int c = 0; c < 3; ++c) out[size_t(c)] += w * t.rgb[size_t((yi * t.width + xi) * 3 + c)] / 255.0;
    }
  }
  return out;
}

TEST(EmbreeRenderer, TexturedQuadIsSampledBilinearlyWithRepeat) {
  for (bool colours : {false, true}) {
    std::shared_ptr<scene::Texture> tex;
    auto r = embree();
    r->setScene(texturedQuad(tex, colours));
    RenderSettings s;
    s.width = 60;
    s.height = 60;
    s.vfov = 2 * std::atan(0.5);  // at 2 m the view spans exactly [-1, 1] x [0, 2]
    s.shading = Shading::Unlit;
    const CameraPose pose{{0, 0, 1}, 0, 0};
    const Frame f = r->render(pose, s);
    double sumErr = 0;
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        const double qx = -1 + 2 * (x + 0.5) / s.width, qz = 2 - 2 * (y + 0.5) / s.height;
        const double u = qx + 1, v = qz;  // UVs 0..2 over the 2 m quad
        auto e = sample(*tex, u, v);
        if (colours) {
          // Bilinear colours over the quad (corners as in texturedQuad).
          const double a = (qx + 1) / 2, b = qz / 2;
          e[0] *= 1 - 0.5 * a;
          e[1] *= 1 - 0.5 * b;
        }
        for (int c = 0; c < 3; ++c) {
          const int got = f.rgb.at(x, y)[c];
          ASSERT_NEAR(got, toByte(e[size_t(c)]), 1) << x << "," << y << " channel " << c;
          sumErr += std::abs(got - toByte(e[size_t(c)]));
        }
      }
    }
    EXPECT_LT(sumErr / (60 * 60 * 3), 0.1);
    saveOnFailure(f.rgb, colours ? "embree_textured_quad_colours" : "embree_textured_quad");
  }
}

TEST(EmbreeRenderer, SemanticIdsAndNoHit) {
  auto r = embree();
  r->setScene(boxRoom());
  RenderSettings s;
  s.width = 32;
  s.height = 24;
  s.semantic = true;
  s.depth = true;
  const CameraPose pose{{2.0, 1.5, 1.0}, 1.0, -0.3};
  const auto basis = cameraBasis(pose.heading, pose.elevation);
  const Frame f = r->render(pose, s);
  int agree = 0;
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      int face = -1;
      boxHit(pose, pixelRay(basis, s, x + 0.5, y + 0.5), face);
      const size_t i = size_t(y * s.width + x);
      const int category = face == 4 ? 2 : face == 5 ? 17 : 1;
      agree += f.labels.instance[i] == face && f.labels.category[i] == category;
    }
  }
  EXPECT_GE(agree, s.width * s.height - 2);  // an edge pixel may round either way
  const ImageRGB colored = colorizeLabels(f.labels);
  EXPECT_EQ(colored.width, 32);
  // Outside the room looking away: nothing at all.
  const Frame none = r->render({{2.0, -5.0, 1.0}, kPi, 0.0}, s);
  for (size_t i = 0; i < none.depth.data.size(); ++i) {
    ASSERT_EQ(none.depth.data[i], 0.0f);
    ASSERT_EQ(none.labels.category[i], 0);
    ASSERT_EQ(none.labels.instance[i], -1);
  }
  for (uint8_t b : none.rgb.data) ASSERT_EQ(b, 0);
}

TEST(EmbreeRenderer, AntialiasAveragesSubsamples) {
  // Subsample (i + 0.5) / n of pixel x is the centre of pixel n x + i of an n-times larger
  // image, so the antialiased image is that image box-filtered (up to the rounding of bytes).
  auto scene = scene::generateHouse(scene::HouseOptions{});
  auto r = embree();
  r->setScene(scene);
  RenderSettings s;
  s.width = 48;
  s.height = 36;
  s.depth = true;
  s.semantic = true;
  const Vec3f c{(scene->rooms[0].box.min.x() + scene->rooms[0].box.max.x()) / 2,
                (scene->rooms[0].box.min.y() + scene->rooms[0].box.max.y()) / 2, scene->rooms[0].box.min.z() + 1.5f};
  const CameraPose pose{{c.x(), c.y(), c.z()}, 0.7, -0.2};
  const Frame plain = r->render(pose, s);
  for (int n : {2, 3}) {
    s.antialias = n;
    const Frame aa = r->render(pose, s);
    RenderSettings big = s;
    big.antialias = 1;
    big.width = s.width * n;
    big.height = s.height * n;
    big.depth = big.semantic = false;
    const Frame hi = r->render(pose, big);
    int differs = 0, off = 0;
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        for (int ch = 0; ch < 3; ++ch) {
          double sum = 0;
          for (int j = 0; j < n; ++j) {
            for (int i = 0; i < n; ++i) sum += hi.rgb.at(x * n + i, y * n + j)[ch];
          }
          // Rays of the two images differ in the last float bits: a rare edge may flip.
          off += std::abs(aa.rgb.at(x, y)[ch] - sum / (n * n)) > 1.0;
          differs += aa.rgb.at(x, y)[ch] != plain.rgb.at(x, y)[ch];
        }
      }
    }
    EXPECT_LE(off, s.width * s.height * 3 / 200) << "n " << n;
    EXPECT_GT(differs, 0);
    // Depth and labels come from the pixel centre only.
    EXPECT_EQ(aa.depth.data, plain.depth.data);
    EXPECT_EQ(aa.labels.category, plain.labels.category);
    EXPECT_EQ(aa.labels.instance, plain.labels.instance);
    saveOnFailure(aa.rgb, "embree_house_aa" + std::to_string(n));
  }
}

TEST(EmbreeRenderer, ThreadsAndBatchesGiveIdenticalImages) {
  auto scene = scene::generateHouse(scene::HouseOptions{});
  auto one = embree(1), two = embree(2);
  one->setScene(scene);
  two->setScene(scene);
  RenderSettings s;
  s.width = 100;  // not a multiple of the tile or packet size
  s.height = 75;
  s.depth = true;
  s.semantic = true;
  std::vector<CameraPose> poses;
  for (int k = 0; k < 3; ++k) {
    const auto& room = scene->rooms[size_t(k)];
    poses.push_back({{(room.box.min.x() + room.box.max.x()) / 2.0, (room.box.min.y() + room.box.max.y()) / 2.0, room.box.min.z() + 1.5}, 1.0 + 2.0 * k, 0.2 * (k - 1)});
  }
  const std::vector<Frame> batch = two->renderMany(poses, s);
  ASSERT_EQ(batch.size(), poses.size());
  for (size_t k = 0; k < poses.size(); ++k) {
    const Frame a = one->render(poses[k], s), b = two->render(poses[k], s);
    EXPECT_EQ(a.rgb.data, b.rgb.data);
    EXPECT_EQ(a.depth.data, b.depth.data);
    EXPECT_EQ(a.labels.category, b.labels.category);
    EXPECT_EQ(a.labels.instance, b.labels.instance);
    EXPECT_EQ(batch[k].rgb.data, a.rgb.data);
    EXPECT_EQ(batch[k].depth.data, a.depth.data);
    // Inside a room of a house most pixels see something.
    int hits = 0;
    for (float d : a.depth.data) hits += d > 0;
    EXPECT_GT(hits, s.width * s.height / 2);
  }
  EXPECT_TRUE(two->renderMany({}, s).empty());
}

TEST(EmbreeRendererPackets, Intersect16EqualsClosestHitWithBarycentrics) {
  auto scene = scene::generateHouse(scene::HouseOptions{});
  scene::RayCaster rc(scene);
  scene::RayPacket16 p;
  scene::PacketHit16 h;
  const auto& room = scene->rooms[0];
  const Vec3f o{(room.box.min.x() + room.box.max.x()) / 2, (room.box.min.y() + room.box.max.y()) / 2, room.box.min.z() + 1.5f};
  int hits = 0;
  for (int rep = 0; rep < 8; ++rep) {
    for (int k = 0; k < 16; ++k) {
      const double a = 0.4 * rep + 0.1 * k, e = 0.05 * k - 0.4;
      p.orgX[k] = o.x();
      p.orgY[k] = o.y();
      p.orgZ[k] = o.z();
      // Unnormalised directions (length 2): t is half the distance.
      p.dirX[k] = float(2 * std::sin(a) * std::cos(e));
      p.dirY[k] = float(2 * std::cos(a) * std::cos(e));
      p.dirZ[k] = float(2 * std::sin(e));
      p.tnear[k] = 0;
      p.tfar[k] = 1e30f;
      p.valid[k] = k == 5 ? 0 : -1;
    }
    rc.intersect16(p, h);
    for (int k = 0; k < 16; ++k) {
      const scene::RayHit one = rc.closestHit(o, {p.dirX[k], p.dirY[k], p.dirZ[k]});
      if (k == 5) {
        EXPECT_EQ(h.triangle[k], -1);
        continue;
      }
      ASSERT_EQ(h.triangle[k], one.triangle) << k;
      if (one.triangle < 0) continue;
      ++hits;
      EXPECT_NEAR(2 * h.t[k], one.distance, 1e-4);
      EXPECT_NEAR(h.u[k], one.u, 1e-5);  // the unit direction of closestHit rounds differently
      EXPECT_NEAR(h.v[k], one.v, 1e-5);
      // point = (1 - u - v) p0 + u p1 + v p2.
      const size_t t = size_t(one.triangle);
      const Vec3f& p0 = scene->positions[scene->indices[3 * t]];
      const Vec3f& p1 = scene->positions[scene->indices[3 * t + 1]];
      const Vec3f& p2 = scene->positions[scene->indices[3 * t + 2]];
      const float b0 = 1 - one.u - one.v;
      EXPECT_NEAR(b0 * p0.x() + one.u * p1.x() + one.v * p2.x(), one.point.x(), 1e-3);
      EXPECT_NEAR(b0 * p0.y() + one.u * p1.y() + one.v * p2.y(), one.point.y(), 1e-3);
      EXPECT_NEAR(b0 * p0.z() + one.u * p1.z() + one.v * p2.z(), one.point.z(), 1e-3);
    }
  }
  EXPECT_GT(hits, 100);
}

TEST(EmbreeRenderer, BadInputGivesClearErrors) {
  using justask::testing::messageOf;
  auto r = embree();
  RenderSettings s;
  EXPECT_EQ(messageOf<Error>([&] { r->render({}, s); }), "Embree renderer: no scene (call setScene first)");
  EXPECT_EQ(messageOf<InvalidArgument>([&] { r->setScene(nullptr); }), "Embree renderer: null scene");
  r->setScene(boxRoom());
  s.width = 0;
  EXPECT_EQ(messageOf<InvalidArgument>([&] { r->render({}, s); }), "render size must be positive, got 0x480");
  s.width = 640;
  s.height = -2;
  EXPECT_EQ(messageOf<InvalidArgument>([&] { r->render({}, s); }), "render size must be positive, got 640x-2");
  s.height = 480;
  s.vfov = kPi;
  EXPECT_NE(messageOf<InvalidArgument>([&] { r->render({}, s); }).find("vertical FOV must be in (0, 180) degrees"),
            std::string::npos);
  s.vfov = 0;
  EXPECT_NE(messageOf<InvalidArgument>([&] { r->renderMany({CameraPose{}}, s); }).find("vertical FOV"),
            std::string::npos);
  s.vfov = 1.0;
  EXPECT_EQ(messageOf<InvalidArgument>([&] { r->render({{std::nan(""), 0, 0}, 0, 0}, s); }),
            "camera pose must be finite");
  BackendRequest req;
  req.backend = Backend::Embree;
  req.threads = -1;
  EXPECT_EQ(messageOf<InvalidArgument>([&] { createRenderer(req); }),
            "Embree renderer: threads must be >= 0 (0 = all cores), got -1");
  auto broken = std::make_shared<Scene>();
  broken->name = "broken";
  broken->positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  broken->indices = {0, 1, 2};
  EXPECT_EQ(messageOf<InvalidArgument>([&] { r->setScene(broken); }),
            "Embree renderer: scene 'broken' has inconsistent attribute arrays (call Scene::finalize())");
}

}  // namespace
}  // namespace justask::renderer
