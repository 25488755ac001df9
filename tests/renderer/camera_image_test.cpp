#include <cmath>

#include <gtest/gtest.h>

#include "justask/core/error.h"
#include "justask/renderer/camera.h"
#include "justask/renderer/image.h"
#include "justask/renderer/renderer.h"
#include "test_util.h"

namespace justask::renderer {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector4d mul(const Eigen::Matrix4f& m, const Eigen::Vector4d& v) {
  Eigen::Vector4d r = Eigen::Vector4d::Zero();
  for (int row = 0; row < 4; ++row) {
    for (int k = 0; k < 4; ++k) r[row] += double(m(row, k)) * v[k];
  }
  return r;
}

TEST(Camera, BasisFollowsTheConventions) {
  // Heading 0 looks along +y, heading pi/2 along +x; elevation tilts up.
  auto b = cameraBasis(0, 0);
  EXPECT_NEAR(b.forward[1], 1, 1e-12);
  EXPECT_NEAR(b.right[0], 1, 1e-12);
  EXPECT_NEAR(b.up[2], 1, 1e-12);
  b = cameraBasis(kPi / 2, 0);
  EXPECT_NEAR(b.forward[0], 1, 1e-12);
  EXPECT_NEAR(b.right[1], -1, 1e-12);
  b = cameraBasis(1.1, 0.4);
  EXPECT_NEAR(b.forward[2], std::sin(0.4), 1e-12);
  auto dot = [](const Eigen::Vector3d& a, const Eigen::Vector3d& c) { return a.dot(c); };
  EXPECT_NEAR(dot(b.forward, b.right), 0, 1e-12);
  EXPECT_NEAR(dot(b.forward, b.up), 0, 1e-12);
  EXPECT_NEAR(dot(b.right, b.up), 0, 1e-12);
  EXPECT_NEAR(dot(b.up, b.up), 1, 1e-12);
}

TEST(Camera, PixelRaysAndMatricesAgree) {
  RenderSettings s;
  s.width = 64;
  s.height = 48;
  const CameraPose pose{{1.0, 2.0, 1.5}, 0.7, -0.2};
  const auto basis = cameraBasis(pose.heading, pose.elevation);
  // The centre ray is the forward direction; the corner ray is at the half FOVs.
  const auto c = pixelRay(basis, s, 32, 24);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[size_t(k)], basis.forward[size_t(k)], 1e-12);
  const auto view = viewMatrix(pose), proj = projectionMatrix(s);
  // Project the point 3 m along the ray of pixel (10.5, 7.5): it lands on that pixel.
  const auto r = pixelRay(basis, s, 10.5, 7.5);
  Eigen::Vector4d p;
  p << pose.position + 3 * r, 1.0;
  const auto eye = mul(view, p);
  EXPECT_NEAR(-eye[2], 3.0, 1e-5);  // z-depth: forward component of the ray is 1
  const auto clip = mul(proj, eye);
  const double px = (clip[0] / clip[3] * 0.5 + 0.5) * s.width;
  const double py = (0.5 - clip[1] / clip[3] * 0.5) * s.height;
  EXPECT_NEAR(px, 10.5, 1e-3);
  EXPECT_NEAR(py, 7.5, 1e-3);
}

TEST(Camera, SettingsValidation) {
  RenderSettings s;
  EXPECT_NO_THROW(s.validate());
  auto msg = [](RenderSettings x) { return justask::testing::messageOf<InvalidArgument>([&] { x.validate(); }); };
  s.width = 0;
  EXPECT_EQ(msg(s), "render size must be positive, got 0x480");
  s = {};
  s.vfov = kPi;
  EXPECT_NE(msg(s).find("vertical FOV must be in (0, 180) degrees, got 180"), std::string::npos);
  s = {};
  s.antialias = 0;
  EXPECT_NE(msg(s).find("antialias"), std::string::npos);
  EXPECT_THROW(parseBackend("vulkan"), InvalidArgument);
  EXPECT_EQ(parseBackend("embree"), Backend::Embree);
}

TEST(Images, PngJpegAndDepthRoundTrip) {
  const std::string dir = justask::testing::freshDir("images");
  ImageRGB img;
  img.width = 5;
  img.height = 3;
  for (int i = 0; i < 15; ++i) img.data.insert(img.data.end(), {uint8_t(i * 10), uint8_t(255 - i), uint8_t(i * 3)});
  writeImage(dir + "/a.png", img);
  const ImageRGB back = readImage(dir + "/a.png");
  EXPECT_EQ(back.data, img.data);
  writeImage(dir + "/a.jpg", img, 100);
  EXPECT_LT(meanAbsoluteError(readImage(dir + "/a.jpg"), img), 12.0);
  DepthMap d;
  d.width = 2;
  d.height = 2;
  d.data = {0.0f, 1.2344f, 2.5f, 70.0f};
  writeDepthPng(dir + "/d.png", d);
  const DepthMap dd = readDepthPng(dir + "/d.png");
  EXPECT_FLOAT_EQ(dd.data[0], 0.0f);
  EXPECT_NEAR(dd.data[1], 1.234f, 1e-6);
  EXPECT_NEAR(dd.data[2], 2.5f, 1e-6);
  EXPECT_NEAR(dd.data[3], 65.535f, 1e-6);  // clipped
  EXPECT_THROW(writeImage(dir + "/a.bmp", img), InvalidArgument);
  EXPECT_NE(justask::testing::messageOf<IoError>([&] { readImage(dir + "/none.png"); }).find("none.png"), std::string::npos);
  LabelMap l;
  l.width = 1;
  l.height = 1;
  l.category = {3};
  l.instance = {0};
  const ImageRGB c = colorizeLabels(l);
  EXPECT_EQ(c.data, (std::vector<uint8_t>{0x98, 0xdf, 0x8a}));  // mpcat40 chair colour
}

}  // namespace
}  // namespace justask::renderer
