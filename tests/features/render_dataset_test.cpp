// The dataset renderer of features/render_dataset.h on a two-viewpoint room: output names of
// each mode, what a run renders and skips, the temporaries a killed run leaves, and the
// errors that name the missing file before anything is rendered.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "justask/core/error.h"
#include "justask/features/render_dataset.h"
#include "justask/renderer/image.h"
#include "justask/renderer/panorama.h"
#include "renderer/room_dataset.h"
#include "test_util.h"

namespace justask::features {
namespace {

namespace fs = std::filesystem;
using justask::testing::freshDir;
using justask::testing::messageOf;

RenderJob smallViews() {
  RenderJob job;
  job.settings.width = 16;
  job.settings.height = 12;
  job.settings.depth = true;
  job.backend.backend = renderer::Backend::Embree;
  return job;
}

bool embreeAvailable() {
  try {
    renderer::createRenderer(renderer::BackendRequest{renderer::Backend::Embree});
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

TEST(RenderDataset, OutputNamesOfEachMode) {
  RenderJob job = smallViews();
  auto names = renderOutputNames(job, "v");
  ASSERT_EQ(names.size(), 72u);
  EXPECT_EQ(names[0], "v_0.png");
  EXPECT_EQ(names[1], "v_0_depth.png");
  EXPECT_EQ(names[71], "v_35_depth.png");
  job.settings.semantic = true;
  job.mode = RenderMode::Single;
  EXPECT_EQ(renderOutputNames(job, "v"), (std::vector<std::string>{"v.png", "v_depth.png", "v_semantic.png"}));
  job.mode = RenderMode::Equirect;
  EXPECT_EQ(renderOutputNames(job, "v")[0], "v_equirect.png");
  job.mode = RenderMode::Skybox;
  EXPECT_EQ(renderOutputNames(job, "v"), renderer::skyboxFileNames("v", true));
}

TEST(RenderDataset, RendersWhatIsMissingAndRemovesStaleTemporaries) {
  if (!embreeAvailable()) GTEST_SKIP() << "Embree backend unavailable";
  const std::string dir = freshDir("render_dataset_lib");
  justask::testing::writeRoomDataset(dir + "/data");
  const RenderJob job = smallViews();
  RenderDatasetResult r = renderDataset(dir + "/data", {}, dir + "/out", job, false);
  EXPECT_EQ(r.scans, 1u);
  EXPECT_EQ(r.viewpoints, 2u);
  EXPECT_EQ(r.rendered, 2u);
  EXPECT_EQ(r.skipped, 0u);
  EXPECT_EQ(r.views, 72u);
  EXPECT_FALSE(r.rendererDescription.empty());
  for (const auto& n : renderOutputNames(job, "vpb")) EXPECT_TRUE(fs::exists(dir + "/out/room/" + n)) << n;
  // View 12 of vpa looks along +y at the wall y = 3 from y = 1: centre z-depth 2 m.
  const auto d = renderer::readDepthPng(dir + "/out/room/vpa_12_depth.png");
  EXPECT_NEAR(d.data[size_t(6) * 16 + 8], 2.0, 0.01);

  // A missing file and a temporary as a kill -9 leaves: vpb again, the temporary gone.
  fs::remove(dir + "/out/room/vpb_7.png");
  std::ofstream(dir + "/out/room/vpb_8.png.tmp.99999999.0") << "partial";
  r = renderDataset(dir + "/data", {"room"}, dir + "/out", job, false);
  EXPECT_EQ(r.rendered, 1u);
  EXPECT_EQ(r.skipped, 1u);
  EXPECT_TRUE(fs::exists(dir + "/out/room/vpb_7.png"));
  EXPECT_FALSE(fs::exists(dir + "/out/room/vpb_8.png.tmp.99999999.0"));
  r = renderDataset(dir + "/data", {}, dir + "/out", job, false);
  EXPECT_EQ(r.rendered, 0u);
  EXPECT_EQ(r.skipped, 2u);
  EXPECT_TRUE(r.rendererDescription.empty()) << "no renderer is made when nothing is left";

  // Skyboxes go to <scan>/matterport_skybox_images/, MatterSim's layout.
  RenderJob sky = job;
  sky.mode = RenderMode::Skybox;
  sky.settings.width = sky.settings.height = 16;
  r = renderDataset(dir + "/data", {}, dir + "/sky", sky, false);
  EXPECT_EQ(r.views, 12u);
  for (const auto& n : renderOutputNames(sky, "vpa")) {
    EXPECT_TRUE(fs::exists(dir + "/sky/room/matterport_skybox_images/" + n)) << n;
  }
}

TEST(RenderDataset, MissingFilesAreNamedBeforeRendering) {
  const std::string dir = freshDir("render_dataset_errors");
  const RenderJob job = smallViews();
  EXPECT_NE(messageOf<IoError>([&] { renderDataset(dir + "/nothing", {}, dir + "/o", job, false); }).find("scans.txt"),
            std::string::npos);
  justask::testing::writeRoomDataset(dir + "/data");
  EXPECT_NE(messageOf<InvalidArgument>([&] { renderDataset(dir + "/data", {"room", "room"}, dir + "/o", job, false); })
                .find("listed twice"),
            std::string::npos);
  const std::string noMesh =
      messageOf<IoError>([&] { renderDataset(dir + "/data", {"other"}, dir + "/o", job, false); });
  EXPECT_NE(noMesh.find("other_connectivity.json"), std::string::npos) << noMesh;
  fs::remove(dir + "/data/scans/room/room.glb");
  const std::string msg = messageOf<IoError>([&] { renderDataset(dir + "/data", {}, dir + "/o", job, false); });
  EXPECT_NE(msg.find("room.glb"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir + "/o")) << "nothing is written before the inputs are checked";
}

}  // namespace
}  // namespace justask::features
