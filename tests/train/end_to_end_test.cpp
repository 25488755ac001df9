// End-to-end visual input: the CNN runs on rendered views inside the rollout, frozen or
// fine-tuned with the agent.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>

#include <unistd.h>

#include "justask/agent/model_io.h"
#include "justask/agent/onnx_export.h"
#include "justask/agent/pixel_input.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/features/precompute.h"
#include "justask/features/view_images.h"
#include "justask/tasks/dataset.h"
#include "justask/train/cnn_train.h"
#include "justask/train/trainer.h"
#include "test_util.h"

namespace justask::train {
namespace {

using justask::testing::freshDir;

constexpr int kSize = 32;

// Four procedural houses (two paths each), their views rendered at 32x32 once.
struct PixelFixture {
  std::string dir, dataset, cnn;
  std::shared_ptr<const navgraph::NavGraphSet> graphs;
  std::unique_ptr<tasks::TaskSet> tasks;
  tasks::Vocab vocab{{"<PAD>", "<UNK>", "<EOS>", "<BOS>"}};
  std::shared_ptr<features::ViewImageSet> images;
  std::vector<agent::EnvEpisode> episodes;

  PixelFixture() {
    // One folder per process: ctest runs the tests of this file in parallel processes.
    dir = freshDir("end_to_end_" + std::to_string(::getpid()));
    dataset = dir + "/dataset";
    tasks::DatasetOptions o;
    o.out = dataset;
    o.trainHouses = 2;
    o.unseenHouses = 2;
    o.pathsPerHouse = 2;
    o.progress = false;
    tasks::generateDataset(o);
    graphs = std::make_shared<const navgraph::NavGraphSet>(navgraph::NavGraphSet::load(dataset + "/connectivity"));
    tasks = std::make_unique<tasks::TaskSet>(tasks::TaskSet::load(dataset + "/tasks/R2R_train.json", graphs.get()));
    vocab = tasks::buildVocab(tasks->allInstructions(), 1);
    episodes = agent::prepareEpisodes(*tasks, *graphs, vocab);
    cnn = features::defaultCnnPath();
    features::ViewImageOptions vo;
    vo.dataset = dataset;
    vo.size = kSize;
    vo.renderThreads = 2;
    vo.progress = false;
    images = std::make_shared<features::ViewImageSet>(features::renderViewImages(vo));
  }

  // A world with a fresh copy of the default CNN (training changes the world's CNN).
  AgentWorld world() const {
    AgentWorld w;
    w.graphs = graphs;
    w.candidates = std::make_shared<const navgraph::CandidateIndex>(graphs);
    w.pixels = std::make_shared<agent::PixelInput>(*images, *graphs, agent::readOnnx(cnn),
                                                   features::modelExtractorOptions(cnn).pre);
    return w;
  }

  TrainData data() const {
    TrainData d;
    d.world = world();
    d.trainTasks = tasks.get();
    d.valTasks = tasks.get();
    d.train = episodes;
    d.val = episodes;
    return d;
  }

  TrainConfig tinyConfig() const {
    TrainConfig c;
    c.model.vocabSize = vocab.size();
    c.model.featureSize = 256;
    c.model.wordEmbedding = 16;
    c.model.hidden = 32;
    c.model.actionEmbedding = 16;
    c.batchSize = 4;
    c.learningRate = 1e-3;
    c.threads = 1;
    c.iterations = 4;
    c.evalEvery = 2;
    c.evalEpisodes = 4;
    return c;
  }
};

const PixelFixture& fixture() {
  static const PixelFixture f;
  return f;
}

// The largest |difference| of two nets' weights and biases (infinity when one is not finite).
double maxWeightDifference(const agent::NetSpec& a, const agent::NetSpec& b) {
  EXPECT_EQ(a.nodes.size(), b.nodes.size());
  double d = 0;
  auto at = [&](float x, float y) {
    const double e = std::abs(double(x) - double(y));
    d = std::isfinite(e) ? std::max(d, e) : std::numeric_limits<double>::infinity();
  };
  for (size_t i = 0; i < a.nodes.size() && i < b.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].weight.size(), b.nodes[i].weight.size());
    for (size_t k = 0; k < a.nodes[i].weight.size() && k < b.nodes[i].weight.size(); ++k)
      at(a.nodes[i].weight[k], b.nodes[i].weight[k]);
    for (size_t k = 0; k < a.nodes[i].bias.size() && k < b.nodes[i].bias.size(); ++k) at(a.nodes[i].bias[k], b.nodes[i].bias[k]);
  }
  return d;
}

TEST(EndToEnd, FrozenCnnOnRendersEqualsTheFeatureStore) {
  const PixelFixture& f = fixture();
  // The same views through OpenCV DNN into a feature store (resize / crop = the view size).
  features::PrecomputeOptions po;
  po.dataset = f.dataset;
  po.out = f.dir + "/store.h5";
  po.width = po.height = kSize;
  po.scans = {f.graphs->at(0).scan()};
  features::Preprocess pre = features::modelExtractorOptions(f.cnn).pre;
  pre.resize = pre.crop = kSize;
  po.pre = pre;
  po.progress = false;
  features::precomputeFeatures(po);
  const features::FeatureStore store = features::loadFeatureStore(po.out);
  AgentWorld w = f.world();
  const navgraph::NavGraph& g = f.graphs->at(0);
  torch::NoGradGuard noGrad;
  const torch::Tensor feats = w.pixels->features({{0, 0}, {0, 1}, {0, g.size() - 1}});
  ASSERT_EQ(feats.sizes(), (std::vector<int64_t>{3, 36, 256}));
  double worst = 0, scale = 0;
  const int vps[3] = {0, 1, g.size() - 1};
  for (int k = 0; k < 3; ++k) {
    const float* ref = store.get(g.scan(), g.viewpoint(vps[k]).id);
    const torch::Tensor row = feats[k].contiguous();
    for (int64_t i = 0; i < 36 * 256; ++i) {
      worst = std::max(worst, double(std::abs(row.data_ptr<float>()[i] - ref[i])));
      scale = std::max(scale, double(std::abs(ref[i])));
    }
  }
  EXPECT_GT(scale, 0.01);  // real features, not zeros
  EXPECT_LT(worst, 1e-4 * std::max(1.0, scale));
  // A viewpoint without views is named.
  features::ViewImageSet none(kSize);
  agent::PixelInput empty(none, *f.graphs, agent::readOnnx(f.cnn), pre);
  EXPECT_NE(justask::testing::messageOf<NotFound>([&] { empty.features({{0, 0}}); }).find(g.viewpoint(0).id),
            std::string::npos);
}

TEST(EndToEnd, FineTunedCnnLearnsWithTheAgentAndResumes) {
  const PixelFixture& f = fixture();
  TrainConfig c = f.tinyConfig();
  c.fineTuneCnn = true;
  c.cnnLearningRate = 1e-3;
  const std::string full = freshDir("end_to_end_full");
  trainAgent(c, f.data(), full, false, "", false);
  for (const char* file : {"best.pt", "last.pt", "best_cnn.onnx", "best_cnn.json", "last_cnn.onnx", "last_cnn.json"}) {
    EXPECT_TRUE(std::filesystem::exists(full + "/" + file)) << file;
  }
  const agent::NetSpec shipped = agent::readOnnx(f.cnn), tuned = agent::readOnnx(full + "/last_cnn.onnx");
  const double learnt = maxWeightDifference(shipped, tuned);
  EXPECT_GT(learnt, 1e-6);  // the CNN learnt
  EXPECT_TRUE(std::isfinite(learnt));
  EXPECT_EQ(tuned.inputSize, kSize);
  EXPECT_EQ(features::modelExtractorOptions(full + "/last_cnn.onnx").pre.crop, kSize);

  // Stopped after 2 iterations and resumed: the same CNN and agent as straight through.
  const std::string part = freshDir("end_to_end_part");
  TrainConfig first = c;
  first.iterations = 2;
  trainAgent(first, f.data(), part, false, "", false);
  trainAgent(c, f.data(), part, true, "", false);
  EXPECT_LE(maxWeightDifference(tuned, agent::readOnnx(part + "/last_cnn.onnx")), 1e-5);
  auto a = agent::loadAgent(full + "/last.pt"), b = agent::loadAgent(part + "/last.pt");
  auto pb = b.model->named_parameters();
  for (const auto& p : a.model->named_parameters()) {
    EXPECT_LE((p.value() - pb[p.key()]).abs().max().item<double>(), 1e-5) << p.key();
  }

  // Frozen: the CNN keeps its weights and no CNN is written.
  TrainConfig frozen = f.tinyConfig();
  frozen.iterations = 2;
  TrainData d = f.data();
  const std::string fr = freshDir("end_to_end_frozen");
  trainAgent(frozen, d, fr, false, "", false);
  EXPECT_EQ(maxWeightDifference(shipped, d.world.pixels->cnn()->toSpec()), 0.0);
  EXPECT_FALSE(std::filesystem::exists(fr + "/last_cnn.onnx"));

  // Fine-tuning needs pixels.
  TrainData blind = f.data();
  blind.world.pixels.reset();
  c.model.featureSize = 0;
  EXPECT_NE(justask::testing::messageOf<InvalidArgument>([&] { trainAgent(c, blind, freshDir("end_to_end_bad"), false, "", false); })
                .find("fine_tune_cnn"),
            std::string::npos);
}

// `cnn train --resume`: stopped after an epoch (its checkpoint written, as a kill after it
// leaves) and resumed, the exported CNN is the same bytes as an uninterrupted run's, and the
// sidecar the same but for its wall times; other settings or no checkpoint are refused.
TEST(EndToEnd, CnnTrainingResumedFromItsEpochCheckpointGivesTheSameBytes) {
  const PixelFixture& f = fixture();
  CnnTrainOptions o;
  o.dataset = f.dataset;
  o.viewsPerViewpoint = 2;
  o.epochs = 3;
  o.batch = 4;
  o.size = kSize;
  o.threads = 1;
  o.maxViewpointsPerScan = 3;
  o.progress = false;
  const std::string dir = freshDir("end_to_end_cnn_resume");
  o.out = dir + "/full.onnx";
  const CnnTrainResult full = trainDefaultCnn(o);
  ASSERT_FALSE(full.onnx.empty());
  o.out = dir + "/part.onnx";
  CnnTrainOptions first = o;
  first.stopAfterEpochs = 1;
  EXPECT_TRUE(trainDefaultCnn(first).onnx.empty());
  EXPECT_FALSE(std::filesystem::exists(o.out));
  ASSERT_TRUE(std::filesystem::exists(cnnCheckpointPath(o.out)));
  EXPECT_EQ(cnnCheckpointPath(o.out), dir + "/part.checkpoint.pt");

  CnnTrainOptions other = o;
  other.resume = true;
  other.lr = 1e-3;
  EXPECT_NE(justask::testing::messageOf<InvalidArgument>([&] { trainDefaultCnn(other); }).find("other settings"),
            std::string::npos);
  other = o;
  other.resume = true;
  other.out = dir + "/none.onnx";
  EXPECT_NE(justask::testing::messageOf<IoError>([&] { trainDefaultCnn(other); }).find("no checkpoint at " + dir + "/none.checkpoint.pt"),
            std::string::npos);

  o.resume = true;
  ASSERT_FALSE(trainDefaultCnn(o).onnx.empty());
  EXPECT_TRUE(readFile(dir + "/full.onnx") == readFile(dir + "/part.onnx")) << "the resumed CNN differs";
  auto sidecar = [](const std::string& path) {
    nlohmann::json j = nlohmann::json::parse(readFile(path));
    for (const char* k : {"render_seconds", "train_seconds"}) j["training"].erase(k);
    j["model"] = "";
    return j;
  };
  EXPECT_EQ(sidecar(dir + "/full.json"), sidecar(dir + "/part.json"));
}

}  // namespace
}  // namespace justask::train
