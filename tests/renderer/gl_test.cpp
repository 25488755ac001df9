// The OpenGL backends (OSMesa and EGL, here on Mesa's llvmpipe): exact depth and semantic ids
// in a box room of known size, the colours of the shading contract, texture sampling,
// anti-aliasing, reference images, several renderers in one thread, bad input and
// `justask doctor`.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../../renderer/src/backends.h"  // the private factories, to test them without fallbacks
#include "justask/core/error.h"
#include "justask/renderer/camera.h"
#include "justask/renderer/image.h"
#include "justask/renderer/renderer.h"
#include "justask/scene/mesh_builder.h"
#include "justask/scene/procedural_house.h"
#include "test_util.h"

namespace justask::renderer {
namespace {

constexpr double kPi = 3.14159265358979323846;
using scene::SemanticIds;
using scene::Vec3f;

// The box room: [0, 4] x [0, 3] x [0, 2.5] metres, one material and one id per face.
constexpr double kRoom[3] = {4.0, 3.0, 2.5};
struct Face {
  const char* name;
  Vec3f diffuse = Vec3f::Zero();
  SemanticIds ids;
};
// Order: -x, +x, -y, +y walls, floor (-z), ceiling (+z).
const Face kFaces[6] = {
    {"west wall", {0.8f, 0.4f, 0.2f}, {1, 10, 0}},  {"east wall", {0.2f, 0.6f, 0.4f}, {1, 11, 0}},
    {"south wall", {0.3f, 0.3f, 0.9f}, {1, 12, 0}}, {"north wall", {0.9f, 0.7f, 0.1f}, {1, 13, 0}},
    {"floor", {0.5f, 0.5f, 0.5f}, {2, 14, 0}},      {"ceiling", {0.95f, 0.95f, 0.95f}, {17, 15, 0}},
};
const CameraPose kRoomCamera{{2.0, 1.0, 1.2}, 0.0, 0.0};  // looks along +y at the north wall, 2 m away

std::shared_ptr<const scene::Scene> boxRoom() {
  auto s = std::make_shared<scene::Scene>();
  s->name = "box_room";
  scene::MeshBuilder b(*s);
  int m[6];
  for (int i = 0; i < 6; ++i) m[i] = b.addMaterial(scene::Material{kFaces[i].name, kFaces[i].diffuse, -1});
  const float X = float(kRoom[0]), Y = float(kRoom[1]), Z = float(kRoom[2]);
  b.addQuad({0, 0, 0}, {0, Y, 0}, {0, Y, Z}, {0, 0, Z}, m[0], kFaces[0].ids);
  b.addQuad({X, 0, 0}, {X, 0, Z}, {X, Y, Z}, {X, Y, 0}, m[1], kFaces[1].ids);
  b.addQuad({0, 0, 0}, {0, 0, Z}, {X, 0, Z}, {X, 0, 0}, m[2], kFaces[2].ids);
  b.addQuad({0, Y, 0}, {X, Y, 0}, {X, Y, Z}, {0, Y, Z}, m[3], kFaces[3].ids);
  b.addQuad({0, 0, 0}, {X, 0, 0}, {X, Y, 0}, {0, Y, 0}, m[4], kFaces[4].ids);
  b.addQuad({0, 0, Z}, {0, Y, Z}, {X, Y, Z}, {X, 0, Z}, m[5], kFaces[5].ids);
  s->finalize();
  return s;
}

/// Where the ray through pixel position (px, py) leaves the box room: face index, ray
/// parameter t (the ray's forward component is 1, so t is the z-depth), the direction, and
/// the distance to the nearest face edge in metres.
struct RoomHit {
  int face = -1;
  double t = 0;
  Eigen::Vector3d dir = Eigen::Vector3d::Zero();
  double edgeDistance = 0;
};
RoomHit roomHit(const CameraPose& pose, const RenderSettings& s, double px, double py) {
  RoomHit h;
  h.dir = pixelRay(cameraBasis(pose.heading, pose.elevation), s, px, py);
  const Eigen::Vector3d& c = pose.position;
  h.t = 1e30;
  for (int a = 0; a < 3; ++a) {
    if (h.dir[size_t(a)] == 0) continue;
    const bool positive = h.dir[size_t(a)] > 0;
    const double t = ((positive ? kRoom[a] : 0.0) - c[a]) / h.dir[size_t(a)];
    if (t < h.t) {
      h.t = t;
      h.face = a * 2 + (positive ? 1 : 0);
    }
  }
  h.edgeDistance = 1e30;
  for (int a = 0; a < 3; ++a) {
    if (a == h.face / 2) continue;
    const double p = c[a] + h.t * h.dir[size_t(a)];
    h.edgeDistance = std::min({h.edgeDistance, std::abs(p), std::abs(kRoom[a] - p)});
  }
  return h;
}

double norm(const Eigen::Vector3d& v) { return v.norm(); }

/// The contract's byte for albedo channel `a` (Lit: with |n . v| = `cosine`).
int expectedByte(double a, Shading shading, double cosine) {
  const double k = double(kAmbient);
  const double v = shading == Shading::Lit ? a * (k + (1 - k) * cosine) : a;
  return int(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
}

struct BackendCase {
  Backend backend;
  const char* name;
};
void PrintTo(const BackendCase& c, std::ostream* os) { *os << c.name; }

std::unique_ptr<Renderer> makeRenderer(Backend b) {
  BackendRequest r;
  r.backend = b;
  return b == Backend::OSMesa ? detail::makeOsmesaRenderer(r) : detail::makeEglRenderer(r);
}

class GlRendererTest : public ::testing::TestWithParam<BackendCase> {
 protected:
  std::unique_ptr<Renderer> renderer() { return makeRenderer(GetParam().backend); }
};

INSTANTIATE_TEST_SUITE_P(GlRenderer, GlRendererTest,
                         ::testing::Values(BackendCase{Backend::OSMesa, "OSMesa"}, BackendCase{Backend::EGL, "EGL"}),
                         [](const ::testing::TestParamInfo<BackendCase>& i) { return std::string(i.param.name); });

RenderSettings roomSettings() {
  RenderSettings s;
  s.width = 65;  // odd: the centre pixel's centre lies on the optical axis
  s.height = 49;
  s.vfov = 60.0 * kPi / 180.0;
  s.depth = true;
  s.semantic = true;
  return s;
}

TEST_P(GlRendererTest, DescribesItsBackend) {
  auto r = renderer();
  EXPECT_EQ(r->backend(), GetParam().backend);
  const std::string d = r->description();
  if (GetParam().backend == Backend::OSMesa) {
    EXPECT_EQ(d.rfind("osmesa (", 0), 0u) << d;
  } else {
    EXPECT_TRUE(d.rfind("egl (device ", 0) == 0 || d.rfind("egl (surfaceless: ", 0) == 0) << d;
  }
  EXPECT_EQ(d.back(), ')') << d;
}

TEST_P(GlRendererTest, BoxRoomDepthIsExact) {
  auto r = renderer();
  r->setScene(boxRoom());
  RenderSettings s = roomSettings();
  const Frame z = r->render(kRoomCamera, s);
  s.euclideanDepth = true;
  const Frame e = r->render(kRoomCamera, s);
  ASSERT_EQ(z.depth.width, s.width);
  ASSERT_EQ(z.depth.height, s.height);
  ASSERT_EQ(z.depth.data.size(), size_t(s.width * s.height));
  const int cx = s.width / 2, cy = s.height / 2;
  EXPECT_NEAR(z.depth.data[size_t(cy * s.width + cx)], 2.0, 1e-3);  // the north wall, 3 - 1 m ahead
  EXPECT_NEAR(e.depth.data[size_t(cy * s.width + cx)], 2.0, 1e-3);
  // Every pixel: z-depth = t, euclidean = t |d| of the analytic hit, within 1 mm.
  int checked = 0;
  double worstZ = 0, worstE = 0;
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      const RoomHit h = roomHit(kRoomCamera, s, x + 0.5, y + 0.5);
      if (h.edgeDistance < 0.02) continue;  // a face edge crosses the pixel
      const size_t i = size_t(y * s.width + x);
      worstZ = std::max(worstZ, std::abs(double(z.depth.data[i]) - h.t));
      worstE = std::max(worstE, std::abs(double(e.depth.data[i]) - h.t * norm(h.dir)));
      ++checked;
    }
  }
  EXPECT_GT(checked, s.width * s.height * 9 / 10);
  EXPECT_LT(worstZ, 1e-3);
  EXPECT_LT(worstE, 1e-3);
  // A corner pixel, spelled out: (3, 2) hits the ceiling or a wall far from the centre.
  const RoomHit corner = roomHit(kRoomCamera, s, 3.5, 2.5);
  EXPECT_NEAR(z.depth.data[size_t(2 * s.width + 3)], corner.t, 1e-3);
  EXPECT_NEAR(e.depth.data[size_t(2 * s.width + 3)], corner.t * norm(corner.dir), 1e-3);
}

TEST_P(GlRendererTest, BoxRoomSemanticIdsOfEachFace) {
  auto r = renderer();
  r->setScene(boxRoom());
  RenderSettings s = roomSettings();
  s.rgb = false;
  s.depth = false;
  // Look at each face's centre from the camera: headings for the walls, elevations for floor / ceiling.
  const struct {
    int face;
    double heading, elevation;
  } looks[6] = {{0, 1.5 * kPi, 0}, {1, 0.5 * kPi, 0}, {2, kPi, 0}, {3, 0, 0}, {4, 0, -0.5 * kPi}, {5, 0, 0.5 * kPi}};
  for (const auto& l : looks) {
    CameraPose p = kRoomCamera;
    p.heading = l.heading;
    p.elevation = l.elevation;
    const Frame f = r->render(p, s);
    ASSERT_EQ(f.labels.category.size(), size_t(s.width * s.height));
    const size_t c = size_t((s.height / 2) * s.width + s.width / 2);
    EXPECT_EQ(f.labels.category[c], kFaces[l.face].ids.category) << kFaces[l.face].name;
    EXPECT_EQ(f.labels.instance[c], kFaces[l.face].ids.instance) << kFaces[l.face].name;
    int agree = 0, total = 0;
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        const RoomHit h = roomHit(p, s, x + 0.5, y + 0.5);
        if (h.edgeDistance < 0.01) continue;
        ++total;
        const size_t i = size_t(y * s.width + x);
        agree += f.labels.category[i] == kFaces[h.face].ids.category && f.labels.instance[i] == kFaces[h.face].ids.instance;
      }
    }
    EXPECT_EQ(agree, total) << kFaces[l.face].name;
    EXPECT_TRUE(f.rgb.data.empty());  // not requested
    EXPECT_TRUE(f.depth.data.empty());
  }
}

TEST_P(GlRendererTest, LitAndUnlitColoursFollowTheContract) {
  auto r = renderer();
  r->setScene(boxRoom());
  RenderSettings s = roomSettings();
  for (Shading shading : {Shading::Lit, Shading::Unlit}) {
    s.shading = shading;
    const Frame f = r->render(kRoomCamera, s);
    ASSERT_EQ(f.rgb.data.size(), size_t(s.width * s.height * 3));
    // The centre pixel: the north wall, seen head-on (|n . v| = 1).
    const uint8_t* c = f.rgb.at(s.width / 2, s.height / 2);
    const Vec3f a = kFaces[3].diffuse;
    EXPECT_NEAR(c[0], expectedByte(a.x(), shading, 1.0), 1);
    EXPECT_NEAR(c[1], expectedByte(a.y(), shading, 1.0), 1);
    EXPECT_NEAR(c[2], expectedByte(a.z(), shading, 1.0), 1);
    // Every pixel away from the edges: albedo of the face hit, with |n . v| = |d_axis| / |d|.
    int worst = 0;
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        const RoomHit h = roomHit(kRoomCamera, s, x + 0.5, y + 0.5);
        if (h.edgeDistance < 0.02) continue;
        const double cosine = std::abs(h.dir[size_t(h.face / 2)]) / norm(h.dir);
        const Vec3f d = kFaces[h.face].diffuse;
        const uint8_t* p = f.rgb.at(x, y);
        worst = std::max({worst, std::abs(p[0] - expectedByte(d.x(), shading, cosine)),
                          std::abs(p[1] - expectedByte(d.y(), shading, cosine)),
                          std::abs(p[2] - expectedByte(d.z(), shading, cosine))});
      }
    }
    EXPECT_LE(worst, 1) << (shading == Shading::Lit ? "Lit" : "Unlit");
  }
}

TEST_P(GlRendererTest, VertexColoursMultiplyTheAlbedo) {
  auto s = std::make_shared<scene::Scene>();
  scene::MeshBuilder b(*s);
  const int m = b.addMaterial(scene::Material{"m", {0.8f, 0.6f, 1.0f}, -1});
  b.addQuad({-5, 2, -5}, {5, 2, -5}, {5, 2, 5}, {-5, 2, 5}, m, {3, 7, 0});
  s->colors.assign(s->positions.size(), Vec3f{0.5f, 1.0f, 0.25f});
  s->finalize();
  auto r = renderer();
  r->setScene(s);
  RenderSettings rs = roomSettings();
  rs.shading = Shading::Unlit;
  const Frame f = r->render(CameraPose{}, rs);
  const uint8_t* c = f.rgb.at(rs.width / 2, rs.height / 2);
  EXPECT_NEAR(c[0], expectedByte(0.4, Shading::Unlit, 1), 1);
  EXPECT_NEAR(c[1], expectedByte(0.6, Shading::Unlit, 1), 1);
  EXPECT_NEAR(c[2], expectedByte(0.25, Shading::Unlit, 1), 1);
}

/// Bilinear, repeating sample of `t` at (u, v) as in the contract, channel c, 0..1.
double sampleTexture(const scene::Texture& t, double u, double v, int c) {
  const double x = u * t.width - 0.5, y = (1 - v) * t.height - 0.5;
  const double x0 = std::floor(x), y0 = std::floor(y);
  const double fx = x - x0, fy = y - y0;
  auto texel = [&](double xi, double yi) {
    const int X = int(((long(xi) % t.width) + t.width) % t.width);
    const int Y = int(((long(yi) % t.height) + t.height) % t.height);
    return t.rgb[(size_t(Y) * size_t(t.width) + size_t(X)) * 3 + size_t(c)] / 255.0;
  };
  return (1 - fy) * ((1 - fx) * texel(x0, y0) + fx * texel(x0 + 1, y0)) +
         fy * ((1 - fx) * texel(x0, y0 + 1) + fx * texel(x0 + 1, y0 + 1));
}

TEST_P(GlRendererTest, TexturedQuadIsSampledPerTheContract) {
  // A 1 x 1 m quad 1 m ahead (y = 1, x and z in [-0.5, 0.5]); planar UVs u = x, v = z, so the
  // 4 x 3 texture repeats across the quad's centre.
  auto tex = std::make_shared<scene::Texture>();
  tex->name = "checker";
  tex->width = 4;
  tex->height = 3;
  for (int i = 0; i < 12; ++i) {
    tex->rgb.push_back(uint8_t((i * 53) % 256));
    tex->rgb.push_back(uint8_t((i * 97 + 30) % 256));
    tex->rgb.push_back(uint8_t(255 - i * 20));
  }
  auto s = std::make_shared<scene::Scene>();
  scene::MeshBuilder b(*s);
  const int t = b.addTexture(tex);
  const int m = b.addMaterial(scene::Material{"textured", {0.1f, 0.1f, 0.1f}, t});
  b.addQuad({-0.5f, 1, -0.5f}, {0.5f, 1, -0.5f}, {0.5f, 1, 0.5f}, {-0.5f, 1, 0.5f}, m, {5, 1, 0});
  s->finalize();
  auto r = renderer();
  r->setScene(s);
  RenderSettings rs;
  rs.width = 96;
  rs.height = 72;
  rs.vfov = 70.0 * kPi / 180.0;
  rs.shading = Shading::Unlit;
  const Frame f = r->render(CameraPose{}, rs);
  const CameraBasis basis = cameraBasis(0, 0);
  int worst = 0, checked = 0;
  double sum = 0;
  for (int y = 0; y < rs.height; ++y) {
    for (int x = 0; x < rs.width; ++x) {
      const auto d = pixelRay(basis, rs, x + 0.5, y + 0.5);
      const double hx = d[0] / d[1], hz = d[2] / d[1];  // hit on y = 1
      const uint8_t* p = f.rgb.at(x, y);
      if (std::abs(hx) > 0.49 || std::abs(hz) > 0.49) {
        if (std::abs(hx) > 0.51 || std::abs(hz) > 0.51) {
          EXPECT_EQ(p[0] + p[1] + p[2], 0) << x << "," << y;
        }
        continue;
      }
      for (int c = 0; c < 3; ++c) {
        const int want = int(std::lround(sampleTexture(*tex, hx, hz, c) * 255));
        worst = std::max(worst, std::abs(p[c] - want));
        sum += std::abs(p[c] - want);
      }
      ++checked;
    }
  }
  ASSERT_GT(checked, 500);
  // GL_LINEAR interpolates with 8-bit sub-texel weights: a few levels at most on steep steps.
  EXPECT_LT(sum / (3.0 * checked), 0.75);
  EXPECT_LE(worst, 3);
}

TEST_P(GlRendererTest, AntialiasAveragesTheSubSamples) {
  auto r = renderer();
  r->setScene(boxRoom());
  RenderSettings s = roomSettings();
  CameraPose p = kRoomCamera;
  p.heading = 0.4;  // edges at odd angles
  p.elevation = 0.2;
  const Frame off = r->render(p, s);
  // n = 3: the mean of the 3 x 3 sub-pixel centres = the box-filtered 3x render.
  s.antialias = 3;
  const Frame on = r->render(p, s);
  RenderSettings big = roomSettings();
  big.width *= 3;
  big.height *= 3;
  big.depth = big.semantic = false;
  const Frame large = r->render(p, big);
  int worst = 0, differ = 0;
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        int sum = 0;
        for (int j = 0; j < 3; ++j)
          for (int i = 0; i < 3; ++i) sum += large.rgb.at(x * 3 + i, y * 3 + j)[c];
        worst = std::max(worst, std::abs(on.rgb.at(x, y)[c] - int(std::lround(sum / 9.0))));
        differ += on.rgb.at(x, y)[c] != off.rgb.at(x, y)[c];
      }
    }
  }
  EXPECT_LE(worst, 1);
  EXPECT_GT(differ, 0);  // the edges are smoothed
  EXPECT_LT(meanAbsoluteError(on.rgb, off.rgb), 3.0);
  // Depth and labels come from the pixel centres only: identical with and without.
  EXPECT_EQ(on.depth.data, off.depth.data);
  EXPECT_EQ(on.labels.category, off.labels.category);
  EXPECT_EQ(on.labels.instance, off.labels.instance);
}

TEST_P(GlRendererTest, NoHitGivesZerosAndVoid) {
  auto s = std::make_shared<scene::Scene>();
  scene::MeshBuilder b(*s);
  b.addTriangle({-0.1f, 3, -0.1f}, {0.1f, 3, -0.1f}, {0, 3, 0.1f}, 0, {4, 2, 0});
  s->finalize();
  auto r = renderer();
  r->setScene(s);
  RenderSettings rs = roomSettings();
  CameraPose p;
  p.heading = kPi;  // looking away from the triangle
  const Frame f = r->render(p, rs);
  for (uint8_t v : f.rgb.data) ASSERT_EQ(v, 0);
  for (float d : f.depth.data) ASSERT_EQ(d, 0.0f);
  for (int32_t c : f.labels.category) ASSERT_EQ(c, 0);
  for (int32_t i : f.labels.instance) ASSERT_EQ(i, -1);
  // Looking at it: the centre is the triangle, the corners are void.
  const Frame g = r->render(CameraPose{}, rs);
  const size_t c = size_t((rs.height / 2) * rs.width + rs.width / 2);
  EXPECT_EQ(g.labels.category[c], 4);
  EXPECT_EQ(g.labels.instance[c], 2);
  EXPECT_NEAR(g.depth.data[c], 3.0, 1e-3);
  EXPECT_EQ(g.labels.instance[0], -1);
}

TEST_P(GlRendererTest, NearAndFarPlanesClip) {
  auto r = renderer();
  r->setScene(boxRoom());
  RenderSettings s = roomSettings();
  s.farPlane = 1.5f;  // the north wall at 2 m is beyond it
  const Frame f = r->render(kRoomCamera, s);
  const size_t c = size_t((s.height / 2) * s.width + s.width / 2);
  EXPECT_EQ(f.depth.data[c], 0.0f);
  EXPECT_EQ(f.labels.instance[c], -1);
}

// --- reference images ------------------------------------------------------------------------

std::string referenceDir() { return std::string(JUSTASK_SOURCE_DIR) + "/tests/renderer/reference"; }

/// A 64x48 view inside procedural house 1, from the middle of its first room.
struct HouseView {
  std::shared_ptr<const scene::Scene> scene;
  CameraPose pose;
};
const HouseView& houseView() {
  static const HouseView v = [] {
    HouseView h;
    scene::HouseOptions o;
    o.seed = 1;
    h.scene = scene::generateHouse(o);
    const scene::Room& room = h.scene->rooms.at(0);
    h.pose.position.x() = 0.5 * (double(room.box.min.x()) + double(room.box.max.x()));
    h.pose.position.y() = 0.5 * (double(room.box.min.y()) + double(room.box.max.y()));
    h.pose.position.z() = double(room.box.min.z()) + 1.5;
    h.pose.heading = 0.7;
    h.pose.elevation = -0.15;
    return h;
  }();
  return v;
}

/// Compares with reference/<name>.png (mean and max absolute error per channel, 0..255);
/// JUSTASK_UPDATE_REFERENCES=1 writes it instead. On failure the actual image is saved.
void expectMatchesReference(const ImageRGB& actual, const std::string& name, double maxMean, int maxError) {
  const std::string ref = referenceDir() + "/" + name + ".png";
  if (std::getenv("JUSTASK_UPDATE_REFERENCES")) {
    std::filesystem::create_directories(referenceDir());
    writeImage(ref, actual);
    std::printf("wrote %s\n", ref.c_str());
    return;
  }
  ASSERT_TRUE(std::filesystem::exists(ref)) << ref << " missing (run with JUSTASK_UPDATE_REFERENCES=1)";
  const ImageRGB want = readImage(ref);
  ASSERT_EQ(want.width, actual.width);
  ASSERT_EQ(want.height, actual.height);
  int worst = 0;
  for (size_t i = 0; i < want.data.size(); ++i) worst = std::max(worst, std::abs(int(want.data[i]) - int(actual.data[i])));
  const double mean = meanAbsoluteError(want, actual);
  if (mean >= maxMean || worst > maxError) {
    const std::string out = ::testing::TempDir() + "justask_" + name + "_actual.png";
    writeImage(out, actual);
    ADD_FAILURE() << name << ": mean error " << mean << " (limit " << maxMean << "), max " << worst << " (limit "
                  << maxError << "); actual image written to " << out;
  }
}

TEST_P(GlRendererTest, HouseViewMatchesTheReferenceImages) {
  const HouseView& v = houseView();
  auto r = renderer();
  r->setScene(v.scene);
  RenderSettings s;
  s.width = 64;
  s.height = 48;
  s.semantic = true;
  s.shading = Shading::Lit;
  const Frame lit = r->render(v.pose, s);
  // The references were made with OSMesa (llvmpipe); another rasteriser differs on edge pixels.
  expectMatchesReference(lit.rgb, "gl_house1_lit", 1.0, 160);
  expectMatchesReference(colorizeLabels(lit.labels), "gl_house1_semantic", 1.0, 255);
  s.shading = Shading::Unlit;
  s.semantic = false;
  s.antialias = 2;
  const Frame unlit = r->render(v.pose, s);
  expectMatchesReference(unlit.rgb, "gl_house1_unlit_aa2", 1.0, 160);
}

TEST_P(GlRendererTest, RendersManyViewsAndReplacesTheScene) {
  auto r = renderer();
  r->setScene(boxRoom());
  RenderSettings s = roomSettings();
  std::vector<CameraPose> poses;
  for (int i = 0; i < 4; ++i) {
    CameraPose p = kRoomCamera;
    p.heading = i * kPi / 2;
    poses.push_back(p);
  }
  const auto frames = r->renderMany(poses, s);
  ASSERT_EQ(frames.size(), 4u);
  const size_t c = size_t((s.height / 2) * s.width + s.width / 2);
  EXPECT_EQ(frames[0].labels.instance[c], 13);  // north
  EXPECT_EQ(frames[1].labels.instance[c], 11);  // east
  EXPECT_EQ(frames[2].labels.instance[c], 12);  // south
  EXPECT_EQ(frames[3].labels.instance[c], 10);  // west
  r->setScene(houseView().scene);
  const Frame f = r->render(houseView().pose, s);
  EXPECT_GT(f.depth.data[c], 0.0f);
}

TEST_P(GlRendererTest, RejectsBadInput) {
  auto r = renderer();
  RenderSettings s = roomSettings();
  EXPECT_EQ(testing::messageOf<Error>([&] { r->render(kRoomCamera, s); }),
            "GL renderer: no scene (call setScene first)");
  r->setScene(boxRoom());
  s.width = 0;
  EXPECT_EQ(testing::messageOf<InvalidArgument>([&] { r->render(kRoomCamera, s); }),
            "render size must be positive, got 0x49");
  s = roomSettings();
  s.vfov = kPi;
  EXPECT_NE(testing::messageOf<InvalidArgument>([&] { r->render(kRoomCamera, s); })
                .find("vertical FOV must be in (0, 180) degrees, got 180"),
            std::string::npos);
  s = roomSettings();
  s.height = -3;
  EXPECT_NE(testing::messageOf<InvalidArgument>([&] { r->render(kRoomCamera, s); }).find("must be positive"),
            std::string::npos);
}

// Two GL renderers of each backend in one thread, used alternately: each makes its own context
// current and keeps its own scene.
TEST(GlRendererMixed, SeveralRenderersShareAThread) {
  auto a = makeRenderer(Backend::OSMesa);
  auto b = makeRenderer(Backend::EGL);
  auto c = makeRenderer(Backend::OSMesa);
  a->setScene(boxRoom());
  b->setScene(boxRoom());
  auto tri = std::make_shared<scene::Scene>();
  scene::MeshBuilder mb(*tri);
  mb.addTriangle({-5, 3, -5}, {5, 3, -5}, {0, 3, 5}, 0, {9, 99, 0});
  tri->finalize();
  c->setScene(tri);
  RenderSettings s = roomSettings();
  const size_t mid = size_t((s.height / 2) * s.width + s.width / 2);
  for (int round = 0; round < 3; ++round) {
    const Frame fa = a->render(kRoomCamera, s);
    const Frame fc = c->render(CameraPose{}, s);
    const Frame fb = b->render(kRoomCamera, s);
    EXPECT_EQ(fa.labels.instance[mid], 13);
    EXPECT_EQ(fb.labels.instance[mid], 13);
    EXPECT_EQ(fc.labels.instance[mid], 99);
    EXPECT_EQ(fa.rgb.data, fb.rgb.data);  // both llvmpipe here; on a GPU only close
    EXPECT_NEAR(fc.depth.data[mid], 3.0, 1e-3);
  }
  b.reset();
  EXPECT_EQ(a->render(kRoomCamera, s).labels.instance[mid], 13);
}

// --- EGL ---------------------------------------------------------------------------------------

TEST(EglDevices, EnumeratesAndDescribesThem) {
  const auto devices = listEglDevices();
  ASSERT_FALSE(devices.empty());
  bool anyWorks = false;
  for (size_t i = 0; i < devices.size(); ++i) {
    EXPECT_EQ(devices[i].index, int(i));
    EXPECT_FALSE(devices[i].detail.empty());
    anyWorks = anyWorks || devices[i].works;
  }
  EXPECT_TRUE(anyWorks);
  // Whether a GPU is present agrees with the list.
  const bool gpu = std::any_of(devices.begin(), devices.end(), [](const EglDeviceInfo& d) { return !d.software; });
  EXPECT_EQ(detail::eglHasGpuDevice(), gpu);
}

TEST(EglDevices, PicksARequestedDevice) {
  const auto devices = listEglDevices();
  for (const auto& d : devices) {
    if (!d.works) continue;
    BackendRequest r;
    r.backend = Backend::EGL;
    r.eglDevice = d.index;
    auto x = detail::makeEglRenderer(r);
    EXPECT_EQ(x->description(), "egl (device " + std::to_string(d.index) + ": " + d.detail + ")");
  }
}

TEST(EglDevices, RejectsAnUnknownDevice) {
  const size_t n = listEglDevices().size();
  BackendRequest r;
  r.backend = Backend::EGL;
  r.eglDevice = 99;
  const std::string count = n == 1 ? "there is 1 EGL device" : "there are " + std::to_string(n) + " EGL devices";
  EXPECT_EQ(testing::messageOf<InvalidArgument>([&] { detail::makeEglRenderer(r); }),
            "EGL device 99 requested, but " + count + " (0.." + std::to_string(n - 1) + ")");
  r.eglDevice = -1;
  r.cudaDevice = 42;
  EXPECT_NE(testing::messageOf<InvalidArgument>([&] { detail::makeEglRenderer(r); }).find("no EGL device has CUDA id 42"),
            std::string::npos);
}

TEST(EglDevices, AutoWantsAGpu) {
  // `--backend auto` takes EGL only on a hardware device; with Mesa's software device alone
  // the EGL factory refuses it (and createRenderer goes on to Embree).
  BackendRequest r;
  r.backend = Backend::Auto;
  if (detail::eglHasGpuDevice()) {
    EXPECT_EQ(detail::makeEglRenderer(r)->backend(), Backend::EGL);
  } else {
    EXPECT_NE(testing::messageOf<Error>([&] { detail::makeEglRenderer(r); }).find("software device"),
              std::string::npos);
  }
}

// --- doctor ------------------------------------------------------------------------------------

std::string runCommand(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  return out;
}

TEST(DoctorCommand, ReportsEveryBackendAndTheAutoChoice) {
  JUSTASK_REQUIRE_PROGRAM();
  const std::string out = runCommand(std::string(JUSTASK_BINARY) + " doctor 2>&1");
  EXPECT_NE(out.find("rendering backends:"), std::string::npos) << out;
  EXPECT_NE(out.find("osmesa  works    osmesa ("), std::string::npos) << out;
  EXPECT_NE(out.find("egl     works    egl (device "), std::string::npos) << out;
  EXPECT_NE(out.find("embree"), std::string::npos) << out;
  EXPECT_NE(out.find("EGL devices:"), std::string::npos) << out;
  EXPECT_NE(out.find("  device 0  "), std::string::npos) << out;
  EXPECT_NE(out.find("--backend auto "), std::string::npos) << out;
}

}  // namespace
}  // namespace justask::renderer
