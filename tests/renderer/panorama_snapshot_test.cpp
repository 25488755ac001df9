// Panoramas (36 views, cube maps, equirects), Matterport skyboxes checked against a CPU
// emulation of the original simulator's GL rendering, the asking snapshot, and the
// `justask render` / `render-dataset` commands.
//
// Most checks use DirectionRenderer, a tiny Renderer of this file that colours each pixel by
// its ray direction (and gives analytic depth / face labels of a box room), so resampling
// errors are measured exactly; the real backends are used where available.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "justask/core/error.h"
#include "justask/renderer/panorama.h"
#include "justask/renderer/renderer.h"
#include "justask/renderer/snapshot.h"
#include "justask/scene/mesh_builder.h"
#include "justask/scene/procedural_house.h"
#include "justask/scene/scene_export.h"
#include "renderer/room_dataset.h"
#include "test_util.h"

namespace fs = std::filesystem;
using namespace justask;
using namespace justask::renderer;
using justask::testing::freshDir;
using justask::testing::messageOf;

namespace {

constexpr double kPi = 3.14159265358979323846;
using Vec = Eigen::Vector3d;

Vec normalized(const Vec& d) {
  const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  return {d[0] / n, d[1] / n, d[2] / n};
}

/// The colour DirectionRenderer gives a direction: a smooth function, (1 + unit d) * 127.5.
Vec directionColor(const Vec& d) {
  const Vec u = normalized(d);
  return {127.5 * (1 + u[0]), 127.5 * (1 + u[1]), 127.5 * (1 + u[2])};
}

/// Box room around the camera: distance along unit u from c to the walls, and the wall hit
/// (1 +x, 2 -x, 3 +y, 4 -y, 5 +z, 6 -z).
constexpr double kBoxLo[3] = {-2.0, -1.5, -1.4}, kBoxHi[3] = {3.0, 4.0, 1.2};
double boxDistance(const Vec& c, const Vec& u, int& wall) {
  double best = 1e30;
  wall = 0;
  for (int k = 0; k < 3; ++k) {
    if (u[size_t(k)] > 1e-12) {
      const double t = (kBoxHi[k] - c[size_t(k)]) / u[size_t(k)];
      if (t < best) best = t, wall = 1 + 2 * k;
    } else if (u[size_t(k)] < -1e-12) {
      const double t = (kBoxLo[k] - c[size_t(k)]) / u[size_t(k)];
      if (t < best) best = t, wall = 2 + 2 * k;
    }
  }
  return best;
}

/// A Renderer that needs no scene: RGB from the ray direction, depth / labels of the box room
/// (the camera centre is taken relative to the origin of the box).
class DirectionRenderer : public Renderer {
 public:
  std::string description() const override { return "direction (test)"; }
  Backend backend() const override { return Backend::Embree; }
  void setScene(std::shared_ptr<const scene::Scene>) override {}
  Frame render(const CameraPose& pose, const RenderSettings& s) override {
    s.validate();
    ++renders;
    const CameraBasis b = cameraBasis(pose.heading, pose.elevation);
    Frame f;
    const size_t n = size_t(s.width) * size_t(s.height);
    if (s.rgb) f.rgb = {s.width, s.height, std::vector<uint8_t>(n * 3)};
    if (s.depth) f.depth = {s.width, s.height, std::vector<float>(n)};
    if (s.semantic) f.labels = {s.width, s.height, std::vector<int32_t>(n), std::vector<int32_t>(n)};
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        const Vec d = pixelRay(b, s, x + 0.5, y + 0.5);
        const size_t i = size_t(y) * size_t(s.width) + size_t(x);
        if (s.rgb) {
          const auto c = directionColor(d);
          for (int k = 0; k < 3; ++k) f.rgb.data[3 * i + size_t(k)] = uint8_t(std::lround(c[size_t(k)]));
        }
        if (s.depth || s.semantic) {
          const Vec u = normalized(d);
          int wall = 0;
          const double t = boxDistance(pose.position, u, wall);
          if (s.depth) {
            const double fwd = u[0] * b.forward[0] + u[1] * b.forward[1] + u[2] * b.forward[2];
            f.depth.data[i] = float(s.euclideanDepth ? t : t * fwd);
          }
          if (s.semantic) {
            f.labels.category[i] = wall;
            f.labels.instance[i] = 10 + wall;
          }
        }
      }
    }
    return f;
  }
  std::vector<Frame> renderMany(const std::vector<CameraPose>& poses, const RenderSettings& s) override {
    ++manyCalls;
    return Renderer::renderMany(poses, s);
  }
  int renders = 0, manyCalls = 0;
};

/// The real Embree backend, or null (with the reason) when it cannot start.
std::unique_ptr<Renderer> tryEmbree(std::string& why) {
  try {
    BackendRequest r;
    r.backend = Backend::Embree;
    return createRenderer(r);
  } catch (const std::exception& e) {
    why = e.what();
    return nullptr;
  }
}

/// Mean and max absolute difference between an image and expected colours per pixel.
void compareWithDirections(const ImageRGB& img, const std::function<Vec(double, double)>& dirOf, double& mean,
                           double& maxErr) {
  double sum = 0;
  maxErr = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const auto c = directionColor(dirOf(x + 0.5, y + 0.5));
      for (int k = 0; k < 3; ++k) {
        const double e = std::abs(double(img.at(x, y)[k]) - c[size_t(k)]);
        sum += e;
        maxErr = std::max(maxErr, e);
      }
    }
  }
  mean = sum / (3.0 * img.width * img.height);
}

std::string saveForInspection(const ImageRGB& img, const std::string& name) {
  const std::string path = ::testing::TempDir() + "justask_" + name + ".png";
  writeImage(path, img);
  return path;
}

// ---- A CPU emulation of MatterSim's skybox rendering (independent of panorama.cpp). ------

/// glm-style column-major 4x4 float matrix, m[col * 4 + row].
using Mat4 = std::array<float, 16>;
Mat4 identity4() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }
Mat4 mul(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int rr = 0; rr < 4; ++rr) {
      float s = 0;
      for (int k = 0; k < 4; ++k) s += a[size_t(k * 4 + rr)] * b[size_t(c * 4 + k)];
      r[size_t(c * 4 + rr)] = s;
    }
  return r;
}
Mat4 transpose(const Mat4& a) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int rr = 0; rr < 4; ++rr) r[size_t(c * 4 + rr)] = a[size_t(rr * 4 + c)];
  return r;
}
/// glm::rotate(m, angle, axis) = m * R(angle, axis) (axis normalised).
Mat4 rotate(const Mat4& m, float angle, float ax, float ay, float az) {
  const float c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  Mat4 r = identity4();
  // Column-major: r[col*4+row].
  r[0] = c + ax * ax * t;       r[4] = ax * ay * t - az * s;  r[8] = ax * az * t + ay * s;
  r[1] = ay * ax * t + az * s;  r[5] = c + ay * ay * t;       r[9] = ay * az * t - ax * s;
  r[2] = az * ax * t - ay * s;  r[6] = az * ay * t + ax * s;  r[10] = c + az * az * t;
  return mul(m, r);
}

/// OpenGL cube-map face selection (spec table "Selection of cube map images"): face index
/// 0 +X .. 5 -Z and (s, t) in [0, 1].
int glSelectFace(const Vec& r, double& s, double& t) {
  const double ax = std::abs(r[0]), ay = std::abs(r[1]), az = std::abs(r[2]);
  int face;
  double sc, tc, ma;
  if (ax >= ay && ax >= az) {
    ma = ax;
    if (r[0] >= 0) face = 0, sc = -r[2], tc = -r[1];
    else face = 1, sc = r[2], tc = -r[1];
  } else if (ay >= az) {
    ma = ay;
    if (r[1] >= 0) face = 2, sc = r[0], tc = r[2];
    else face = 3, sc = r[0], tc = -r[2];
  } else {
    ma = az;
    if (r[2] >= 0) face = 4, sc = r[0], tc = -r[1];
    else face = 5, sc = -r[0], tc = -r[1];
  }
  s = 0.5 * (sc / ma + 1);
  t = 0.5 * (tc / ma + 1);
  return face;
}

/// Renders what MatterSim shows from a `_skybox_small` image: slices as NavGraph.cpp does,
/// uploads row 0 as t = 0, draws with Model = R_pose * Scale and View = Rx(-pi/2 + e)
/// Rz(pi + h), GL_LINEAR + CLAMP_TO_EDGE, and reads the framebuffer bottom row first.
ImageRGB matterSimRender(const ImageRGB& small, const Eigen::Matrix4d& pose, double heading,
                         double elevation, int width, int height, double vfov) {
  const int w = small.width / 6, h = small.height;
  const int offset[6] = {2 * w, 4 * w, 0 * w, 5 * w, 1 * w, 3 * w};  // xpos xneg ypos yneg zpos zneg
  float posearr[16];
  for (int i = 0; i < 16; ++i) posearr[i] = float(pose(i / 4, i % 4));  // the file's row-major order
  Mat4 rot;
  for (int i = 0; i < 16; ++i) rot[size_t(i)] = posearr[i];  // glm::make_mat4 (column-major read)
  rot = transpose(rot);
  rot[12] = 0, rot[13] = 0, rot[14] = 0, rot[15] = 1;  // rot[3] = {0, 0, 0, 1}
  Mat4 scale = identity4();
  scale[0] = scale[5] = scale[10] = 10;
  const Mat4 model = mul(rot, scale);
  const Mat4 rx = rotate(identity4(), -float(kPi) / 2.0f + float(elevation), 1, 0, 0);
  const Mat4 view = rotate(rx, float(kPi) + float(heading), 0, 0, 1);
  const Mat4 m = mul(view, model);
  // Inverse of the upper 3x3 (directions from the eye back to cube-model space).
  const double a00 = m[0], a01 = m[4], a02 = m[8], a10 = m[1], a11 = m[5], a12 = m[9], a20 = m[2], a21 = m[6],
               a22 = m[10];
  const double det = a00 * (a11 * a22 - a12 * a21) - a01 * (a10 * a22 - a12 * a20) + a02 * (a10 * a21 - a11 * a20);
  const double inv[3][3] = {{(a11 * a22 - a12 * a21) / det, (a02 * a21 - a01 * a22) / det, (a01 * a12 - a02 * a11) / det},
                            {(a12 * a20 - a10 * a22) / det, (a00 * a22 - a02 * a20) / det, (a02 * a10 - a00 * a12) / det},
                            {(a10 * a21 - a11 * a20) / det, (a01 * a20 - a00 * a21) / det, (a00 * a11 - a01 * a10) / det}};
  const double tanV = std::tan(vfov / 2), tanH = tanV * double(width) / double(height);
  ImageRGB out{width, height, std::vector<uint8_t>(size_t(width) * size_t(height) * 3)};
  for (int j = 0; j < height; ++j) {      // window row from the bottom = row of the read image
    for (int i = 0; i < width; ++i) {
      const double nx = 2.0 * (i + 0.5) / width - 1, ny = 2.0 * (j + 0.5) / height - 1;
      const double e[3] = {nx * tanH, ny * tanV, -1.0};
      const Vec d = {inv[0][0] * e[0] + inv[0][1] * e[1] + inv[0][2] * e[2],
                     inv[1][0] * e[0] + inv[1][1] * e[1] + inv[1][2] * e[2],
                     inv[2][0] * e[0] + inv[2][1] * e[1] + inv[2][2] * e[2]};
      double s = 0, t = 0;
      const int face = glSelectFace(d, s, t);
      const double u = s * w - 0.5, v = t * h - 0.5;
      const int u0 = int(std::floor(u)), v0 = int(std::floor(v));
      const double fu = u - u0, fv = v - v0;
      auto cl = [](int q, int n) { return std::min(std::max(q, 0), n - 1); };
      const int ua = cl(u0, w), ub = cl(u0 + 1, w), va = cl(v0, h), vb = cl(v0 + 1, h);
      for (int k = 0; k < 3; ++k) {
        auto tex = [&](int uu, int vv) { return double(small.at(offset[face] + uu, vv)[k]); };
        const double c = (1 - fv) * ((1 - fu) * tex(ua, va) + fu * tex(ub, va)) + fv * ((1 - fu) * tex(ua, vb) + fu * tex(ub, vb));
        out.at(i, j)[k] = uint8_t(std::lround(std::min(255.0, std::max(0.0, c))));
      }
    }
  }
  return out;
}

Eigen::Matrix4d poseWith(const Eigen::Matrix3d& r, double x, double y, double z) {
  Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
  p.topLeftCorner<3, 3>() = r;
  p.topRightCorner<3, 1>() = Eigen::Vector3d(x, y, z);
  return p;
}
Eigen::Matrix3d rotation(std::initializer_list<double> rowMajor) {
  Eigen::Matrix3d r;
  auto it = rowMajor.begin();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = *it++;
  }
  return r;
}
/// The rotation of viewpoint 0 of Matterport scan 17DRP5sb8fy (a real Matterport pose).
const Eigen::Matrix3d kMatterportPose = rotation({-0.933673, -0.00108599, -0.358126, 0.357569, -0.0201258,
                                                   -0.933673, -0.00618353, -0.999797, 0.0191816});
const Eigen::Matrix3d kIdentity = Eigen::Matrix3d::Identity();
const Eigen::Matrix3d kSkyboxCanonicalPose = skyboxCanonicalRotation();

}  // namespace

// ---- Panoramas ------------------------------------------------------------------------

TEST(PanoramaTest, DiscretizedViewsFollowViewIndexInOneBatch) {
  const auto poses = discretizedViewPoses(Eigen::Vector3d(1, 2, 1.5));
  ASSERT_EQ(poses.size(), 36u);
  for (int i = 0; i < 36; ++i) {
    EXPECT_NEAR(poses[size_t(i)].heading, (i % 12) * kPi / 6, 1e-12) << i;
    EXPECT_NEAR(poses[size_t(i)].elevation, (i / 12 - 1) * kPi / 6, 1e-12) << i;
    EXPECT_EQ(poses[size_t(i)].position, Eigen::Vector3d(1, 2, 1.5));
  }
  DirectionRenderer r;
  RenderSettings s;
  s.width = 32;
  s.height = 24;
  const auto frames = renderDiscretizedViews(r, Eigen::Vector3d::Zero(), s);
  ASSERT_EQ(frames.size(), 36u);
  EXPECT_EQ(r.manyCalls, 1);
  // View 14: heading 60 deg, horizon; view 0 looks 30 deg down; view 24 30 deg up.
  const Frame direct = r.render(CameraPose{{0, 0, 0}, kPi / 3, 0}, s);
  EXPECT_EQ(frames[14].rgb.data, direct.rgb.data);
  double mean = 0, mx = 0;
  compareWithDirections(frames[0].rgb, [&](double px, double py) { return pixelRay(cameraBasis(0, -kPi / 6), s, px, py); }, mean, mx);
  EXPECT_LT(mx, 0.51);
  EXPECT_EQ(frames[0].rgb.width, 32);
}

TEST(PanoramaTest, CubeFacesHaveTheDocumentedOrientation) {
  DirectionRenderer r;
  RenderSettings s;
  const CubeMap cube = renderCubeMap(r, Eigen::Vector3d::Zero(), 16, s, 0);
  // The documented faces: forward, image right, image up.
  const Vec fwd[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const Vec right[6] = {{0, -1, 0}, {0, 1, 0}, {1, 0, 0}, {-1, 0, 0}, {1, 0, 0}, {1, 0, 0}};
  const Vec up[6] = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, -1, 0}, {0, 1, 0}};
  for (int f = 0; f < 6; ++f) {
    const Frame face = cube.face(CubeFace(f));
    ASSERT_EQ(face.rgb.width, 16);
    double mean = 0, mx = 0;
    compareWithDirections(
        face.rgb,
        [&](double px, double py) {
          const double nx = 2 * px / 16 - 1, ny = 1 - 2 * py / 16;
          Vec d;
          for (int k = 0; k < 3; ++k) d[size_t(k)] = fwd[f][size_t(k)] + nx * right[f][size_t(k)] + ny * up[f][size_t(k)];
          return d;
        },
        mean, mx);
    EXPECT_LT(mx, 0.51) << "face " << f;
    double nx = 0, ny = 0;
    EXPECT_EQ(int(cubeFaceOf(fwd[f], nx, ny)), f);
    EXPECT_NEAR(nx, 0, 1e-12);
    // cubeFaceOf gives the face coordinates of the same basis.
    Vec probe;
    for (int k = 0; k < 3; ++k) probe[size_t(k)] = fwd[f][size_t(k)] + 0.3 * right[f][size_t(k)] - 0.6 * up[f][size_t(k)];
    EXPECT_EQ(int(cubeFaceOf(probe, nx, ny)), f);
    EXPECT_NEAR(nx, 0.3, 1e-12);
    EXPECT_NEAR(ny, -0.6, 1e-12);
  }
}

TEST(PanoramaTest, CubeBorderOnlyExtendsTheFace) {
  DirectionRenderer r;
  RenderSettings s;
  const CubeMap plain = renderCubeMap(r, Eigen::Vector3d::Zero(), 24, s, 0);
  const CubeMap padded = renderCubeMap(r, Eigen::Vector3d::Zero(), 24, s, 1);
  EXPECT_EQ(padded.faces[0].rgb.width, 26);
  for (int f = 0; f < 6; ++f) {
    const Frame a = plain.face(CubeFace(f)), b = padded.face(CubeFace(f));
    ASSERT_EQ(b.rgb.width, 24);
    EXPECT_LT(meanAbsoluteError(a.rgb, b.rgb), 0.01) << f;
  }
}

TEST(PanoramaTest, EquirectResamplesTheCubeMap) {
  DirectionRenderer r;
  RenderSettings s;
  s.depth = true;
  s.semantic = true;
  const int w = 512, h = 256;
  const Vec c = {0.3, 0.5, -0.1};
  const Frame pano = renderEquirect(r, c, w, h, s);
  ASSERT_EQ(pano.rgb.width, w);
  ASSERT_EQ(pano.rgb.height, h);
  double mean = 0, mx = 0;
  compareWithDirections(pano.rgb, [&](double px, double py) { return equirectDirection(w, h, px, py); }, mean, mx);
  std::printf("equirect %dx%d from a %d-pixel cube: mean error %.3f, max %.2f (of 255)\n", w, h, w / 4, mean, mx);
  EXPECT_LT(mean, 0.6) << saveForInspection(pano.rgb, "equirect");
  EXPECT_LT(mx, 3.0);
  // Layout: column w/4 looks along +x (heading 90), the top row up, the left edge along +y.
  const Vec d = equirectDirection(w, h, w / 4.0, h / 2.0);
  EXPECT_NEAR(d[0], 1, 1e-9);
  EXPECT_NEAR(equirectDirection(w, h, 0, h / 2.0)[1], 1, 1e-9);
  EXPECT_NEAR(equirectDirection(w, h, 10, 0)[2], 1, 1e-9);
  // Depth (euclidean, nearest texel) and labels (nearest).
  size_t depthOk = 0, labelOk = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Vec u = equirectDirection(w, h, x + 0.5, y + 0.5);
      int wall = 0;
      const double t = boxDistance(c, u, wall);
      const size_t i = size_t(y) * size_t(w) + size_t(x);
      if (std::abs(pano.depth.data[i] - t) < 0.02 * t) ++depthOk;
      if (pano.labels.category[i] == wall && pano.labels.instance[i] == 10 + wall) ++labelOk;
    }
  }
  const double n = double(w) * h;
  EXPECT_GT(depthOk / n, 0.99);
  EXPECT_GT(labelOk / n, 0.99);
}

TEST(PanoramaTest, RejectsBadSizes) {
  DirectionRenderer r;
  RenderSettings s;
  EXPECT_NE(messageOf<InvalidArgument>([&] { renderEquirect(r, Eigen::Vector3d::Zero(), 0, 512, s); }).find("must be positive"),
            std::string::npos);
  EXPECT_NE(messageOf<InvalidArgument>([&] { renderCubeMap(r, Eigen::Vector3d::Zero(), -4, s); }).find("must be positive"),
            std::string::npos);
  s.vfov = kPi;
  EXPECT_NE(messageOf<InvalidArgument>([&] { renderDiscretizedViews(r, Eigen::Vector3d::Zero(), s); }).find("(0, 180)"),
            std::string::npos);
}

// ---- Matterport skyboxes ---------------------------------------------------------------

TEST(SkyboxTest, FaceDirectionsInvertGlFaceSelection) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.999, 0.999);
  for (int face = 0; face < 6; ++face) {
    for (int k = 0; k < 200; ++k) {
      const double sc = u(rng), tc = u(rng);
      double s = 0, t = 0;
      EXPECT_EQ(glSelectFace(glCubeDirection(face, sc, tc), s, t), face);
      EXPECT_NEAR(2 * s - 1, sc, 1e-12);
      EXPECT_NEAR(2 * t - 1, tc, 1e-12);
    }
  }
  const int expected[6] = {2, 4, 0, 5, 1, 3};
  for (int k = 0; k < 6; ++k) EXPECT_EQ(skyboxGlFace(k), expected[k]);
}

TEST(SkyboxTest, CanonicalPoseGivesMatterportFaceSemantics) {
  const int n = 64;
  const Vec centre[6] = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, {0, -1, 0}, {-1, 0, 0}, {0, 0, -1}};
  for (int k = 0; k < 6; ++k) {
    const Vec d = normalized(skyboxFaceDirection(k, kSkyboxCanonicalPose, n, n / 2.0, n / 2.0));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(d[size_t(c)], centre[k][size_t(c)], 1e-12) << "face " << k;
    if (k >= 1 && k <= 4) {  // upright: the top edge is above the centre, right = forward x up
      const Vec topD = skyboxFaceDirection(k, kSkyboxCanonicalPose, n, n / 2.0, 0);
      EXPECT_NEAR(topD[2], 1, 1e-12) << k;
      const Vec rightD = skyboxFaceDirection(k, kSkyboxCanonicalPose, n, n, n / 2.0);
      const Vec f = centre[k];
      const Vec expectRight = {f[1], -f[0], 0};  // f x z
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(rightD[size_t(c)] - f[size_t(c)], expectRight[size_t(c)], 1e-12) << k;
    }
  }
  // A real Matterport pose has the same structure (skybox 0 up, 5 down).
  EXPECT_GT(normalized(skyboxFaceDirection(0, kMatterportPose, n, n / 2.0, n / 2.0))[2], 0.99);
  EXPECT_LT(normalized(skyboxFaceDirection(5, kMatterportPose, n, n / 2.0, n / 2.0))[2], -0.99);
}

TEST(SkyboxTest, MatterSimShowsWhatWeRenderForAnyPose) {
  DirectionRenderer r;
  RenderSettings s;
  s.width = 160;
  s.height = 120;
  const std::pair<const char*, Eigen::Matrix3d> poses[3] = {
      {"identity", kIdentity}, {"canonical", kSkyboxCanonicalPose}, {"matterport", kMatterportPose}};
  const double views[][2] = {{0, 0}, {kPi / 2, 0}, {kPi, kPi / 6}, {4.0, -kPi / 6}, {0.3, 0.9}, {5.5, -0.94}};
  for (const auto& [name, rot] : poses) {
    const auto pose = poseWith(rot, 0.2, -0.4, 1.5);
    const Skybox sky = renderSkybox(r, pose, 128, s);
    const ImageRGB small = skyboxSmall(sky, 128);
    ASSERT_EQ(small.width, 6 * 128);
    for (const auto& v : views) {
      const ImageRGB sim = matterSimRender(small, pose, v[0], v[1], s.width, s.height, s.vfov);
      const Frame direct = r.render(CameraPose{{0.2, -0.4, 1.5}, v[0], v[1]}, s);
      const double mae = meanAbsoluteError(sim, direct.rgb);
      EXPECT_LT(mae, 1.0) << name << " heading " << v[0] << " elevation " << v[1] << ": "
                          << saveForInspection(sim, std::string("mattersim_") + name);
    }
  }
}

TEST(SkyboxTest, MatterSimOnTheSkyboxOfAHouseMatchesEmbree) {
  std::string why;
  auto embree = tryEmbree(why);
  if (!embree) GTEST_SKIP() << "Embree backend unavailable: " << why;
  scene::HouseOptions ho;
  ho.seed = 5;
  auto house = scene::generateHouse(ho);
  embree->setScene(house);
  const auto& room = house->rooms.at(0);
  const double x = 0.5 * (room.box.min.x() + room.box.max.x()), y = 0.5 * (room.box.min.y() + room.box.max.y());
  const double z = room.box.min.z() + 1.5;
  RenderSettings s;
  s.width = 160;
  s.height = 120;
  const auto pose = poseWith(kSkyboxCanonicalPose, x, y, z);
  const Skybox sky = renderSkybox(*embree, pose, 512, s);
  const std::string dir = freshDir("skybox_house");
  writeSkybox(dir, "vp", sky);
  const ImageRGB small = readImage(dir + "/vp_skybox_small.jpg");  // through the JPEG, as MatterSim reads it
  ASSERT_EQ(small.width, 3072);
  ASSERT_EQ(small.height, 512);
  for (double h : {0.0, 2.0}) {
    const ImageRGB sim = matterSimRender(small, pose, h, 0.2, s.width, s.height, s.vfov);
    const Frame direct = embree->render(CameraPose{{x, y, z}, h, 0.2}, s);
    const double mae = meanAbsoluteError(sim, direct.rgb);
    std::printf("MatterSim from our 512-pixel skybox JPEG vs Embree direct, heading %.1f: MAE %.2f\n", h, mae);
    EXPECT_LT(mae, 6.0) << saveForInspection(sim, "mattersim_house") << " vs "
                        << saveForInspection(direct.rgb, "embree_house");
  }
}

TEST(SkyboxTest, WritesTheFilesMatterSimReads) {
  DirectionRenderer r;
  RenderSettings s;
  s.depth = true;
  const auto pose = poseWith(kSkyboxCanonicalPose, 0, 0, 0);
  const Skybox sky = renderSkybox(r, pose, 64, s);
  const std::string dir = freshDir("skybox_files");
  writeSkybox(dir, "pano", sky);
  for (const auto& n : skyboxFileNames("pano", true)) EXPECT_TRUE(fs::exists(dir + "/" + n)) << n;
  const ImageRGB face0 = readImage(dir + "/pano_skybox0_sami.jpg");
  EXPECT_EQ(face0.width, 64);
  const ImageRGB small = readImage(dir + "/pano_skybox_small.jpg");
  EXPECT_EQ(small.width, 3072);
  EXPECT_EQ(small.height, 512);
  // Depth in 0.25 mm units: the centre of face 1 (heading 0, +y) sees the wall at y = 4.
  const DepthMap d = readDepthPng(dir + "/pano_skybox_depth_small.png");  // metres / 4
  ASSERT_EQ(d.width, 3072);
  EXPECT_NEAR(d.data[size_t(256) * 3072 + 512 + 256] / 4.0, 4.0, 0.02);
}

// ---- Snapshot --------------------------------------------------------------------------

namespace {

/// Floor, and (optionally) a wall at y = 4 covering x in [0.5, 5].
std::shared_ptr<const scene::Scene> snapshotScene(bool wall) {
  auto sc = std::make_shared<scene::Scene>();
  sc->name = "snap";
  scene::MeshBuilder mb(*sc);
  scene::Material grey;
  grey.diffuse = {0.6f, 0.6f, 0.6f};
  const int m = mb.addMaterial(grey);
  mb.addQuad({-6, -2, 0}, {6, -2, 0}, {6, 12, 0}, {-6, 12, 0}, m, scene::SemanticIds{2, 1, 0});
  if (wall) mb.addBox(2.75f, 4.0f, 0.0f, 2.25f, 0.1f, 3.0f, 0.0f, m, scene::SemanticIds{1, 2, 0});
  sc->finalize();
  return sc;
}

size_t countColor(const ImageRGB& img, int rows, const std::function<bool(int, int, int)>& pred) {
  size_t n = 0;
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < img.width; ++x)
      if (pred(img.at(x, y)[0], img.at(x, y)[1], img.at(x, y)[2])) ++n;
  return n;
}

bool isMagenta(int r, int g, int b) { return r > 60 && b > 60 && g < 30 && std::abs(r - b) < 12; }
bool isCyan(int r, int g, int b) { return g > 60 && b > 60 && r < 30 && std::abs(g - b) < 12; }

}  // namespace

TEST(SnapshotTest, MarkerBehindAWallIsHiddenAndOneInViewIsDrawn) {
  std::string why;
  auto embree = tryEmbree(why);
  if (!embree) GTEST_SKIP() << "Embree backend unavailable: " << why;
  ASSERT_EQ(snapshotMarkerColor(1), (std::array<uint8_t, 3>{255, 0, 255}));
  ASSERT_EQ(snapshotMarkerColor(2), (std::array<uint8_t, 3>{0, 255, 255}));
  RenderSettings s;
  s.width = 320;
  s.height = 240;
  const CameraPose pose{{0, 0, 1.5}, 0, -0.2};
  const std::vector<SnapshotCandidate> cands = {{1, Eigen::Vector3d(-1.5, 6, 0), "open"},
                                                {2, Eigen::Vector3d(2, 6, 0), "hidden"}};
  SnapshotOptions viewOnly;
  viewOnly.kind = SnapshotKind::View;
  for (bool wall : {true, false}) {
    SnapshotLayout lay;
    const ImageRGB img = makeSnapshot(*embree, snapshotScene(wall), pose, s, cands, viewOnly, &lay);
    EXPECT_EQ(img.width, 320);
    EXPECT_EQ(lay.viewHeight, 240);
    EXPECT_GT(img.height, 240);  // compass and legend below
    const size_t magenta = countColor(img, lay.viewHeight, isMagenta);
    const size_t cyan = countColor(img, lay.viewHeight, isCyan);
    const size_t white = countColor(img, lay.viewHeight, [](int r, int g, int b) { return r > 245 && g > 245 && b > 245; });
    const std::string saved = saveForInspection(img, wall ? "snapshot_wall" : "snapshot_open");
    EXPECT_GT(magenta, 20u) << saved;
    EXPECT_GT(white, 5u) << "no number drawn: " << saved;
    if (wall) {
      EXPECT_EQ(cyan, 0u) << "the marker behind the wall shows: " << saved;
    } else {
      EXPECT_GT(cyan, 20u) << saved;
    }
    // The legend / compass show both candidates' colours below the view.
    EXPECT_GT(countColor(img, img.height, isCyan), cyan);
  }
  // Only the number of the visible marker is drawn: white pixels near the hidden marker's
  // head projection must be absent.
  const ImageRGB img = makeSnapshot(*embree, snapshotScene(true), pose, s, {{2, Eigen::Vector3d(2, 6, 0), "hidden"}}, viewOnly, nullptr);
  EXPECT_EQ(countColor(img, 240, [](int r, int g, int b) { return r > 245 && g > 245 && b > 245; }), 0u)
      << saveForInspection(img, "snapshot_hidden_only");
  const std::string dir = freshDir("snapshot_files");
  writeImage(dir + "/ask.png", img);
  writeImage(dir + "/ask.jpg", img);
  EXPECT_EQ(readImage(dir + "/ask.jpg").height, img.height);
}

// The default, panoramic snapshot: every candidate, all around the agent (ahead, to both
// sides, behind, one behind a wall), has a numbered badge inside the strip at its direction, in
// its colour; filled where its head is seen, a ring where the wall hides it.
TEST(SnapshotTest, PanoramaMarksEveryCandidateInsideTheImage) {
  std::string why;
  auto embree = tryEmbree(why);
  if (!embree) GTEST_SKIP() << "Embree backend unavailable: " << why;
  RenderSettings s;
  s.width = 160;
  s.height = 120;
  const CameraPose pose{{0, 0, 1.5}, 0, 0};
  const std::vector<SnapshotCandidate> cands = {
      {1, Eigen::Vector3d(0, 3, 0), "ahead"},    {2, Eigen::Vector3d(3, 0.5, 0), "right"},
      {3, Eigen::Vector3d(-3, -1, 0), "left"},   {4, Eigen::Vector3d(0.2, -1.8, 0), "behind"},
      {5, Eigen::Vector3d(3, 6, 0), "walled"},   {6, Eigen::Vector3d(-0.3, -3, 0), "behind, other side"},
      {7, Eigen::Vector3d(0.05, 4, 0), "ahead, behind 1"}};
  SnapshotLayout lay;
  const ImageRGB img = makeSnapshot(*embree, snapshotScene(true), pose, s, cands, {}, &lay);
  const std::string saved = saveForInspection(img, "snapshot_panorama");
  EXPECT_EQ(lay.stripTop, 0);
  EXPECT_EQ(lay.stripWidth, 320);
  EXPECT_GT(lay.stripHeight, 40);
  EXPECT_EQ(lay.width, img.width);
  EXPECT_EQ(lay.height, img.height);
  EXPECT_GE(lay.viewTop, lay.stripHeight);  // the view below the strip
  EXPECT_GT(lay.legendTop, lay.viewTop);
  ASSERT_EQ(lay.markers.size(), cands.size()) << saved;
  for (size_t i = 0; i < cands.size(); ++i) {
    const SnapshotMarker& m = lay.markers[i];
    EXPECT_EQ(m.label, cands[i].label);
    EXPECT_GT(m.radius, 4.0);
    // The whole badge inside the strip, so inside the image.
    EXPECT_GE(m.x - m.radius, 0.0) << cands[i].viewpointId << " " << saved;
    EXPECT_LE(m.x + m.radius, lay.stripWidth - 1.0) << cands[i].viewpointId << " " << saved;
    EXPECT_GE(m.y - m.radius, lay.stripTop) << cands[i].viewpointId << " " << saved;
    EXPECT_LE(m.y + m.radius, lay.stripTop + lay.stripHeight - 1.0) << cands[i].viewpointId << " " << saved;
    // Its colour inside the badge's rim, left of the number (filled or ring).
    const auto want = snapshotMarkerColor(cands[i].label);
    const uint8_t* px = img.at(int(std::lround(m.x - m.radius + 1.5)), int(std::lround(m.y)));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[c], want[size_t(c)], 40) << cands[i].viewpointId << " " << saved;
    EXPECT_EQ(m.visible, cands[i].viewpointId != "walled") << cands[i].viewpointId << " " << saved;
  }
  // No two badges overlap (7 stands right behind 1: its badge moves off 1's).
  for (size_t i = 0; i < lay.markers.size(); ++i) {
    for (size_t j = i + 1; j < lay.markers.size(); ++j) {
      const auto& a = lay.markers[i];
      const auto& b = lay.markers[j];
      EXPECT_GE(std::hypot(a.x - b.x, a.y - b.y), a.radius + b.radius) << a.label << " and " << b.label << " " << saved;
    }
  }
  // Where they are: left of the middle column for a left candidate, right for a right one; the
  // two behind at the two ends.
  const double mid = lay.stripWidth / 2.0;
  EXPECT_NEAR(lay.markers[0].x, mid, 4);
  EXPECT_GT(lay.markers[1].x, mid + lay.stripWidth / 8.0);
  EXPECT_LT(lay.markers[2].x, mid - lay.stripWidth / 8.0);
  EXPECT_GT(lay.markers[3].x, lay.stripWidth * 0.9);
  EXPECT_LT(lay.markers[5].x, lay.stripWidth * 0.1);
  // The 60-degree view still shows only what is ahead.
  EXPECT_EQ(parseSnapshotKind("view"), SnapshotKind::View);
  EXPECT_EQ(snapshotKindName(parseSnapshotKind("panorama")), "panorama");
  EXPECT_THROW(parseSnapshotKind("fisheye"), InvalidArgument);
}

// ---- Command line ----------------------------------------------------------------------

namespace {

struct CliRun {
  int code = -1;
  std::string out, err;
  std::string describe() const { return "exit " + std::to_string(code) + "\nstdout:\n" + out + "\nstderr:\n" + err; }
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string slurpFile(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class RenderCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    JUSTASK_REQUIRE_PROGRAM();
    dir_ = freshDir(std::string("render_cli_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    justask::testing::writeRoomDataset(dir_ + "/data");
    std::string why;
    haveEmbree_ = tryEmbree(why) != nullptr;
  }

  std::string mesh() const { return dir_ + "/data/scans/room/room.glb"; }
  std::string graph() const { return dir_ + "/data/connectivity/room_connectivity.json"; }

  CliRun run(const std::vector<std::string>& args) {
    std::string cmd = quote(JUSTASK_BINARY);
    for (const auto& a : args) cmd += " " + quote(a);
    cmd += " >" + quote(dir_ + "/stdout.txt") + " 2>" + quote(dir_ + "/stderr.txt") + " </dev/null";
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
    r.out = slurpFile(dir_ + "/stdout.txt");
    r.err = slurpFile(dir_ + "/stderr.txt");
    return r;
  }

  std::vector<std::string> renderArgs(std::vector<std::string> extra) {
    std::vector<std::string> a = {"render", "--scene", mesh(), "--graph", graph(), "--out", dir_ + "/out"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }

  std::string dir_;
  bool haveEmbree_ = false;
};

}  // namespace

TEST_F(RenderCliTest, UnknownViewpointNamesItAndTheScan) {
  const CliRun r = run(renderArgs({"--viewpoint", "nosuch"}));
  EXPECT_EQ(r.code, 1) << r.describe();
  EXPECT_NE(r.err.find("justask: error: unknown viewpoint 'nosuch' in scan 'room'"), std::string::npos) << r.describe();
}

TEST_F(RenderCliTest, BadResolutionFovAndBackendAreClearErrors) {
  CliRun r = run(renderArgs({"--viewpoint", "vpa", "--width", "0"}));
  EXPECT_EQ(r.code, 1) << r.describe();
  EXPECT_NE(r.err.find("render size must be positive, got 0x480"), std::string::npos) << r.describe();
  r = run(renderArgs({"--viewpoint", "vpa", "--height", "-3"}));
  EXPECT_NE(r.err.find("render size must be positive, got 640x-3"), std::string::npos) << r.describe();
  r = run(renderArgs({"--viewpoint", "vpa", "--equirect", "--width", "-1"}));
  EXPECT_NE(r.err.find("render size must be positive, got -1x1024"), std::string::npos) << r.describe();
  r = run(renderArgs({"--viewpoint", "vpa", "--vfov", "180"}));
  EXPECT_EQ(r.code, 1) << r.describe();
  EXPECT_NE(r.err.find("vertical FOV must be in (0, 180) degrees, got 180"), std::string::npos) << r.describe();
  r = run(renderArgs({"--viewpoint", "vpa", "--vfov", "0"}));
  EXPECT_NE(r.err.find("vertical FOV must be in (0, 180) degrees, got 0"), std::string::npos) << r.describe();
  r = run(renderArgs({"--viewpoint", "vpa", "--backend", "vulkan"}));
  EXPECT_EQ(r.code, 1) << r.describe();
  EXPECT_NE(r.err.find("unknown backend 'vulkan' (expected auto, osmesa, egl or embree)"), std::string::npos)
      << r.describe();
  r = run(renderArgs({"--viewpoint", "vpa", "--views", "12"}));
  EXPECT_NE(r.err.find("--views must be 36"), std::string::npos) << r.describe();
  r = run(renderArgs({"--viewpoint", "vpa", "--equirect", "--skybox"}));
  EXPECT_NE(r.err.find("give only one of"), std::string::npos) << r.describe();
  r = run({"render-dataset", "--dataset", dir_ + "/nothing", "--out", dir_ + "/o"});
  EXPECT_EQ(r.code, 1) << r.describe();
  EXPECT_NE(r.err.find("scans.txt"), std::string::npos) << r.describe();
}

TEST_F(RenderCliTest, RendersViewsEquirectAndSkybox) {
  if (!haveEmbree_) GTEST_SKIP() << "Embree backend unavailable";
  CliRun r = run(renderArgs({"--viewpoint", "vpa", "--width", "32", "--height", "24", "--depth", "--semantic",
                          "--backend", "embree"}));
  ASSERT_EQ(r.code, 0) << r.describe();
  const std::string out = dir_ + "/out/";
  for (int i = 0; i < 36; ++i) {
    for (const char* suffix : {".png", "_depth.png", "_semantic.png"}) {
      EXPECT_TRUE(fs::exists(out + "vpa_" + std::to_string(i) + suffix)) << i << suffix;
    }
  }
  // View 12 looks along +y from (1, 1, 1.5) at the wall y = 3: centre z-depth 2 m.
  const DepthMap d = readDepthPng(out + "vpa_12_depth.png");
  EXPECT_NEAR(d.data[size_t(12) * 32 + 16], 2.0, 0.01);
  EXPECT_EQ(readImage(out + "vpa_0.png").width, 32);

  r = run(renderArgs({"--viewpoint", "vpb", "--heading", "90", "--elevation", "-10", "--width", "40", "--height",
                      "30", "--unlit"}));
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_EQ(readImage(out + "vpb.png").height, 30);

  r = run(renderArgs({"--viewpoint", "vpb", "--equirect", "--width", "128", "--height", "64", "--depth", "--semantic"}));
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_EQ(readImage(out + "vpb_equirect.png").width, 128);
  EXPECT_EQ(readImage(out + "vpb_equirect_semantic.png").height, 64);
  // Heading 90 (+x) from x = 3 is the wall x = 4 at 1 m (euclidean).
  const DepthMap e = readDepthPng(out + "vpb_equirect_depth.png");
  EXPECT_NEAR(e.data[size_t(32) * 128 + 32], 1.0, 0.03);

  r = run(renderArgs({"--viewpoint", "vpa", "--skybox", "--width", "64", "--depth"}));
  ASSERT_EQ(r.code, 0) << r.describe();
  for (const auto& n : skyboxFileNames("vpa", true)) EXPECT_TRUE(fs::exists(out + n)) << n;
  EXPECT_EQ(readImage(out + "vpa_skybox_small.jpg").width, 3072);
}

TEST_F(RenderCliTest, RenderDatasetIsResumableAndAtomic) {
  if (!haveEmbree_) GTEST_SKIP() << "Embree backend unavailable";
  const std::vector<std::string> args = {"render-dataset", "--dataset", dir_ + "/data", "--out", dir_ + "/r",
                                         "--width", "16", "--height", "12", "--depth"};
  CliRun r = run(args);
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_NE(r.out.find("2 viewpoints of 1 scans: 2 rendered, 0 already done"), std::string::npos) << r.describe();
  EXPECT_NE(r.err.find("render 2 viewpoints"), std::string::npos) << "no progress bar: " << r.describe();
  const std::string scanDir = dir_ + "/r/room/";
  EXPECT_TRUE(fs::exists(scanDir + "vpb_35_depth.png"));
  // A missing file and a stale temporary (as a kill -9 leaves) -> vpb again, temp removed.
  fs::remove(scanDir + "vpb_7.png");
  std::ofstream(scanDir + "vpb_8.png.tmp.99999999.0") << "partial";
  r = run(args);
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_NE(r.out.find("1 rendered, 1 already done"), std::string::npos) << r.describe();
  EXPECT_TRUE(fs::exists(scanDir + "vpb_7.png"));
  EXPECT_FALSE(fs::exists(scanDir + "vpb_8.png.tmp.99999999.0"));
  r = run(args);
  EXPECT_NE(r.out.find("0 rendered, 2 already done"), std::string::npos) << r.describe();

  // kill -9 in the middle of a larger job: every file under its final name decodes.
  const std::string big = dir_ + "/big";
  std::string cmd = quote(JUSTASK_BINARY) + " render-dataset --dataset " + quote(dir_ + "/data") + " --out " +
                    quote(big) + " --width 640 --height 480 --antialias 2 >/dev/null 2>&1 & echo $! > " +
                    quote(dir_ + "/pid");
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const int pid = std::stoi(slurpFile(dir_ + "/pid"));
  for (int k = 0; k < 2400; ++k) {  // up to 60 s: the first files come late on a loaded machine
    size_t files = 0;
    std::error_code ec;
    if (fs::is_directory(big + "/room", ec)) {
      for (const auto& e : fs::directory_iterator(big + "/room", ec)) files += e.is_regular_file() ? 1 : 0;
    }
    if (files >= 3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  ::kill(pid, SIGKILL);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  size_t finals = 0;
  for (const auto& e : fs::directory_iterator(big + "/room")) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp.") != std::string::npos) continue;
    ++finals;
    EXPECT_EQ(readImage(e.path().string()).width, 640) << name;
  }
  EXPECT_GT(finals, 0u);
  r = run({"render-dataset", "--dataset", dir_ + "/data", "--out", big, "--width", "640", "--height", "480"});
  ASSERT_EQ(r.code, 0) << r.describe();
  for (const auto& e : fs::directory_iterator(big + "/room")) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
  EXPECT_TRUE(fs::exists(big + "/room/vpb_35.png"));
}
