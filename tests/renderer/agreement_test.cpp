// The backends agree: the same procedural house and cameras rendered by GL (OSMesa, EGL) and
// by Embree differ by a mean absolute error of at most 3/255 per channel, depth within 1 cm
// on at least 99% of pixels, semantic ids equal on at least 99% of pixels.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "justask/core/error.h"
#include "justask/renderer/image.h"
#include "justask/renderer/renderer.h"
#include "justask/scene/procedural_house.h"

namespace justask::renderer {
namespace {

constexpr double kMaxMae = 3.0;        // per channel, 0..255
constexpr double kDepthTol = 0.01;     // metres
constexpr double kMinShare = 0.99;     // of pixels

// A few camera poses 1.5 m above the floor of the house's rooms (room centres, and a point
// between the centre and a corner), looking in different directions.
std::vector<CameraPose> posesIn(const scene::Scene& house) {
  std::vector<CameraPose> out;
  for (size_t k = 0; k < house.rooms.size() && out.size() < 4; ++k) {
    const auto& r = house.rooms[k];
    if (r.code == 's' || r.box.empty() || r.box.max.x() - r.box.min.x() < 1.5f || r.box.max.y() - r.box.min.y() < 1.5f) {
      continue;
    }
    const double cx = (r.box.min.x() + r.box.max.x()) / 2, cy = (r.box.min.y() + r.box.max.y()) / 2;
    const double h = 0.9 + 1.7 * double(out.size());
    const double e = out.size() % 2 ? -0.25 : 0.1;
    if (out.size() % 2) {
      out.push_back({Eigen::Vector3d((cx + r.box.min.x() + 0.4) / 2, (cy + r.box.min.y() + 0.4) / 2, r.box.min.z() + 1.5), h, e});
    } else {
      out.push_back({Eigen::Vector3d(cx, cy, r.box.min.z() + 1.5), h, e});
    }
  }
  return out;
}

// Creates the GL renderer or says why not (then the test skips).
std::unique_ptr<Renderer> glRenderer(Backend b, std::string& why) {
  try {
    BackendRequest req;
    req.backend = b;
    auto r = createRenderer(req);
    if (r->backend() != b) {
      why = backendName(b) + " fell back to " + r->description();
      return nullptr;
    }
    return r;
  } catch (const std::exception& e) {
    why = e.what();
    return nullptr;
  }
}

std::string savePair(const ImageRGB& gl, const ImageRGB& embree, const std::string& tag) {
  const std::string a = ::testing::TempDir() + "agreement_" + tag + "_gl.png";
  const std::string b = ::testing::TempDir() + "agreement_" + tag + "_embree.png";
  writeImage(a, gl);
  writeImage(b, embree);
  return a + " and " + b;
}

void checkAgreement(Backend glBackend) {
  std::string why;
  auto gl = glRenderer(glBackend, why);
  if (!gl) GTEST_SKIP() << backendName(glBackend) << " backend unavailable here: " << why;
  BackendRequest req;
  req.backend = Backend::Embree;
  auto rt = createRenderer(req);
  double worstMae = 0, worstDepth = 1, worstLabels = 1;
  for (uint64_t seed : {1, 2}) {
    scene::HouseOptions ho;
    ho.seed = seed;
    const auto house = scene::generateHouse(ho);
    gl->setScene(house);
    rt->setScene(house);
    const std::vector<CameraPose> poses = posesIn(*house);
    ASSERT_GE(poses.size(), 3u);
    for (const auto& size : {std::pair<int, int>{160, 120}, std::pair<int, int>{320, 240}}) {
      RenderSettings s;
      s.width = size.first;
      s.height = size.second;
      s.depth = true;
      s.semantic = true;
      s.shading = Shading::Lit;
      const std::vector<Frame> a = gl->renderMany(poses, s);
      const std::vector<Frame> b = rt->renderMany(poses, s);
      ASSERT_EQ(a.size(), poses.size());
      ASSERT_EQ(b.size(), poses.size());
      for (size_t k = 0; k < poses.size(); ++k) {
        const std::string tag = backendName(glBackend) + "_house" + std::to_string(seed) + "_" +
                                std::to_string(s.width) + "x" + std::to_string(s.height) + "_pose" + std::to_string(k);
        SCOPED_TRACE(tag);
        const Frame& fa = a[k];
        const Frame& fb = b[k];
        ASSERT_EQ(fa.rgb.width, s.width);
        ASSERT_EQ(fa.rgb.data.size(), fb.rgb.data.size());
        ASSERT_EQ(fa.depth.data.size(), fb.depth.data.size());
        ASSERT_EQ(fa.labels.category.size(), fb.labels.category.size());
        ASSERT_EQ(fa.labels.instance.size(), fb.labels.instance.size());
        const size_t n = size_t(s.width) * size_t(s.height);
        double mae[3] = {0, 0, 0};
        for (size_t i = 0; i < n; ++i) {
          for (size_t c = 0; c < 3; ++c) mae[c] += std::abs(int(fa.rgb.data[3 * i + c]) - int(fb.rgb.data[3 * i + c]));
        }
        size_t depthOk = 0, labelsOk = 0, hits = 0;
        for (size_t i = 0; i < n; ++i) {
          depthOk += std::abs(fa.depth.data[i] - fb.depth.data[i]) <= kDepthTol;
          labelsOk += fa.labels.category[i] == fb.labels.category[i] && fa.labels.instance[i] == fb.labels.instance[i];
          hits += fb.depth.data[i] > 0;
        }
        bool ok = hits > n / 2;  // the pose is inside the house
        for (size_t c = 0; c < 3; ++c) {
          mae[c] /= double(n);
          EXPECT_LE(mae[c], kMaxMae) << "channel " << c;
          ok = ok && mae[c] <= kMaxMae;
        }
        const double depthShare = double(depthOk) / double(n), labelShare = double(labelsOk) / double(n);
        EXPECT_GE(depthShare, kMinShare);
        EXPECT_GE(labelShare, kMinShare);
        EXPECT_GT(hits, n / 2);
        ok = ok && depthShare >= kMinShare && labelShare >= kMinShare;
        worstMae = std::max({worstMae, mae[0], mae[1], mae[2]});
        worstDepth = std::min(worstDepth, depthShare);
        worstLabels = std::min(worstLabels, labelShare);
        if (!ok) {
          ADD_FAILURE() << "MAE " << mae[0] << " " << mae[1] << " " << mae[2] << ", depth within 1 cm "
                        << depthShare << ", labels equal " << labelShare << "; images written to "
                        << savePair(fa.rgb, fb.rgb, tag);
        }
      }
    }
  }
  std::cout << gl->description() << " vs " << rt->description() << ": worst channel MAE " << worstMae
            << "/255, depth within 1 cm on >= " << 100 * worstDepth << "% of pixels, labels equal on >= "
            << 100 * worstLabels << "%\n";
}

TEST(BackendAgreement, OSMesaMatchesEmbree) { checkAgreement(Backend::OSMesa); }

TEST(BackendAgreement, EGLMatchesEmbree) { checkAgreement(Backend::EGL); }

}  // namespace
}  // namespace justask::renderer
