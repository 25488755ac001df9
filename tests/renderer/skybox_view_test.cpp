#include "justask/renderer/skybox_view.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "justask/core/error.h"
#include "justask/renderer/panorama.h"

namespace justask::renderer {
namespace {

// A skybox of random texels, by GL face (as loadSkyboxTextures stores them).
SkyboxTextures randomSkybox(int n, const Eigen::Matrix3d& rotation, bool depth) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> byte(0, 255), dist(1000, 60000);
  SkyboxTextures sky;
  sky.size = n;
  sky.rotation = rotation;
  sky.rgb.resize(6 * size_t(n) * size_t(n) + 1);  // + the spare texel (vector sampler)
  for (auto& v : sky.rgb) v = uint32_t(byte(rng)) | uint32_t(byte(rng)) << 8 | uint32_t(byte(rng)) << 16;
  if (depth) {
    sky.depthSize = n;
    for (auto& f : sky.depth) {
      f.resize(size_t(n) * size_t(n));
      for (auto& v : f) v = uint16_t(dist(rng));
    }
  }
  return sky;
}

// A 1x1 view looks exactly along its forward direction: at a texel centre it shows that texel.
TEST(SkyboxView, ShowsTheTexelMatterSimMapsToEachWorldDirection) {
  const int n = 8;
  Eigen::Matrix3d turned;
  turned << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  const Eigen::Matrix3d rotations[] = {skyboxCanonicalRotation(), Eigen::Matrix3d::Identity(), turned};
  for (const Eigen::Matrix3d& rotation : rotations) {
    const SkyboxTextures sky = randomSkybox(n, rotation, true);
    for (int k = 0; k < 6; ++k) {
      for (int j = 1; j < n - 1; j += 3) {
        for (int i = 1; i < n - 1; i += 2) {
          const auto w = skyboxFaceDirection(k, rotation, n, i + 0.5, j + 0.5);
          const double h = std::atan2(w[0], w[1]), e = std::atan2(w[2], std::hypot(w[0], w[1]));
          uint8_t bgr[3];
          uint16_t depth = 0;
          renderSkyboxView(sky, h, e, 1, 1, 0.5, bgr, &depth);
          uint8_t rgbOnly[3];  // the RGB-only path (two passes per row) gives the same pixel
          renderSkyboxView(sky, h, e, 1, 1, 0.5, rgbOnly, nullptr);
          EXPECT_TRUE(std::equal(bgr, bgr + 3, rgbOnly));
          const int face = skyboxGlFace(k);
          const uint32_t texel = sky.rgbFace(face)[size_t(j) * n + size_t(i)];  // R | G << 8 | B << 16
          EXPECT_EQ(bgr[0], (texel >> 16) & 0xFF) << "skybox face " << k << " texel " << i << "," << j;
          EXPECT_EQ(bgr[1], (texel >> 8) & 0xFF);
          EXPECT_EQ(bgr[2], texel & 0xFF);
          // On the optical axis z-depth equals the euclidean distance.
          EXPECT_NEAR(depth, sky.depth[size_t(face)][size_t(j) * n + size_t(i)], 1);
        }
      }
    }
  }
}

// Both paths (RGB with depth, RGB alone) render the same image of a whole view.
TEST(SkyboxView, RgbAloneEqualsRgbWithDepth) {
  const SkyboxTextures sky = randomSkybox(16, skyboxCanonicalRotation(), true);
  std::vector<uint8_t> a(64 * 48 * 3), b(a.size());
  std::vector<uint16_t> d(64 * 48);
  for (double e : {-0.5, 0.0, 0.7}) {
    renderSkyboxView(sky, 0.3, e, 64, 48, 1.2, a.data(), d.data());
    renderSkyboxView(sky, 0.3, e, 64, 48, 1.2, b.data(), nullptr);
    EXPECT_EQ(a, b) << "elevation " << e;
  }
}

// The vector sampler (faces with the spare texel, AVX2 where the CPU has it) gives the scalar
// loop's pixels (faces without it), on every face and in the columns past a multiple of 8.
TEST(SkyboxView, VectorSamplerEqualsTheScalarLoop) {
  const SkyboxTextures vec = randomSkybox(24, skyboxCanonicalRotation(), false);
  SkyboxTextures scalar = vec;
  scalar.rgb.resize(6 * size_t(vec.size) * size_t(vec.size));
  const int w = 61, h = 37;
  std::vector<uint8_t> a(size_t(w) * h * 3), b(a.size());
  for (double heading : {0.0, 0.8, 2.1, -2.9}) {
    for (double e : {-1.3, -0.4, 0.0, 0.5, 1.4}) {
      renderSkyboxView(vec, heading, e, w, h, 1.5, a.data(), nullptr, 1);
      renderSkyboxView(scalar, heading, e, w, h, 1.5, b.data(), nullptr, 1);
      EXPECT_EQ(a, b) << "heading " << heading << " elevation " << e;
    }
  }
}

TEST(SkyboxView, BadInputGivesClearErrors) {
  const SkyboxTextures sky = randomSkybox(4, skyboxCanonicalRotation(), false);
  uint8_t bgr[12];
  uint16_t depth[4];
  EXPECT_THROW(renderSkyboxView(sky, 0, 0, 2, 2, 1.0, bgr, depth), InvalidArgument);  // no depth loaded
  EXPECT_THROW(renderSkyboxView(sky, 0, 0, 0, 2, 1.0, bgr, nullptr), InvalidArgument);
  EXPECT_THROW(loadSkyboxTextures("/nonexistent", "pano", skyboxCanonicalRotation(), false), IoError);
}

}  // namespace
}  // namespace justask::renderer
