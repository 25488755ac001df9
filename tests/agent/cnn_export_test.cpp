// The default CNN and the ONNX exporter: exported files pass libonnx's checker and Debian's
// python3-onnx checker; OpenCV DNN on the exported file and libtorch (the module with batch
// norm, and TorchNet on the file read back) agree within 1e-4 on real renders of a procedural
// house; the shipped default CNN does too and meets its documented size.
#include <torch/torch.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "justask/agent/cnn.h"
#include "justask/agent/cnn_module.h"
#include "justask/agent/onnx_export.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/features/extractor.h"
#include "justask/features/precompute.h"
#include "justask/renderer/panorama.h"
#include "justask/renderer/renderer.h"
#include "justask/scene/procedural_house.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using namespace justask::agent;

bool havePythonOnnx() { return std::system("/usr/bin/python3 -c 'import onnx' > /dev/null 2>&1") == 0; }

int pythonCheck(const std::string& path) {
  const std::string cmd = "/usr/bin/python3 -c \"import onnx, sys; onnx.checker.check_model(onnx.load(sys.argv[1]))\" '" +
                          path + "' > /dev/null 2>&1";
  return std::system(cmd.c_str());
}

/// 36 views (224x224, vfov 60) from the middle of the first room of procedural house 1.
const std::vector<justask::renderer::ImageRGB>& renders() {
  static const std::vector<justask::renderer::ImageRGB> views = [] {
    auto sc = justask::scene::generateHouse(justask::scene::HouseOptions{});
    auto r = justask::renderer::createRenderer(justask::renderer::BackendRequest{});
    r->setScene(sc);
    const auto& box = sc->rooms.at(0).box;
    justask::renderer::RenderSettings s;
    s.width = s.height = 224;
    const auto frames = justask::renderer::renderDiscretizedViews(
        r.operator*(), Eigen::Vector3d((box.min.x() + box.max.x()) / 2, (box.min.y() + box.max.y()) / 2, box.min.z() + 1.5),
        s);
    std::vector<justask::renderer::ImageRGB> v;
    for (const auto& f : frames) v.push_back(f.rgb);
    return v;
  }();
  return views;
}

double maxAbsDiff(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  double m = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) m = std::max(m, double(std::fabs(a[i] - b[i])));
  return m;
}

justask::features::ExtractorOptions cvOptions(const std::string& model) {
  justask::features::ExtractorOptions o;
  o.model = model;
  o.pre.resize = 224;
  o.pre.crop = 224;
  return o;
}

/// A default CNN module with trained-looking batch-norm statistics (a few train-mode passes).
DefaultCnn randomModule() {
  torch::manual_seed(3);
  DefaultCnn net(DefaultCnnLayout{}, 31, 40);
  net->train();
  torch::NoGradGuard g;
  for (int i = 0; i < 3; ++i) net->forward(torch::randn({4, 3, 224, 224}) * 0.5 + 0.2);
  for (auto& p : net->named_parameters()) {
    if (p.key().find("bn") != std::string::npos) p.value().uniform_(0.5, 1.5);
  }
  net->eval();
  return net;
}

TEST(CnnExport, DefaultCnnPassesBothCheckersAndMatchesLibtorch) {
  const std::string dir = justask::testing::freshDir("cnn_export_" + std::to_string(::getpid()));
  DefaultCnn net = randomModule();
  const NetSpec spec = net->toSpec();
  EXPECT_EQ(spec.featureDim(), 256);
  EXPECT_GT(spec.multiplyAdds(), 10'000'000);
  EXPECT_LT(spec.multiplyAdds(), 20'000'000);
  const std::string path = dir + "/cnn.onnx";
  writeOnnx(spec, path, "test");
  EXPECT_NO_THROW(checkOnnxFile(path));
  if (havePythonOnnx()) {
    EXPECT_EQ(pythonCheck(path), 0) << "python3-onnx's checker refused " << path;
  } else {
    std::cout << "[  NOTE    ] Debian's python3-onnx is not available: its checker was not run\n";
  }

  // OpenCV DNN on the file vs the libtorch module (batch norm unfolded) on the same input.
  justask::features::FeatureExtractor cv(cvOptions(path));
  ASSERT_EQ(cv.dim(), 256);
  int h = 0, w = 0;
  const std::vector<float> input = cv.inputTensor(renders(), h, w);
  ASSERT_EQ(h, 224);
  const std::vector<float> cvOut = cv.extract(renders());
  torch::NoGradGuard g;
  torch::Tensor x = torch::from_blob(const_cast<float*>(input.data()), {36, 3, 224, 224}, torch::kFloat);
  torch::Tensor f = net->features(x).contiguous();
  const std::vector<float> torchOut(f.data_ptr<float>(), f.data_ptr<float>() + f.numel());
  const double diff = maxAbsDiff(cvOut, torchOut);
  EXPECT_LE(diff, 1e-4);
  double scale = 0;
  for (float v : torchOut) scale = std::max(scale, double(std::fabs(v)));
  EXPECT_GT(scale, 1e-2) << "features are all near zero: the comparison would prove nothing";

  // The file read back and run by TorchNet gives the same numbers.
  const TorchNet tn(readOnnx(path));
  EXPECT_LE(maxAbsDiff(cvOut, tn.forward(input.data(), 36, 224, 224)), 1e-4);
  std::cout << "[  NOTE    ] OpenCV DNN vs libtorch max abs diff " << diff << " (feature scale " << scale << ")\n";
}

TEST(CnnExport, ResNet50SizedNetIsValidAndAgrees) {
  const std::string dir = justask::testing::freshDir("cnn_resnet_" + std::to_string(::getpid()));
  const NetSpec spec = resnet50Spec(1);
  EXPECT_EQ(spec.featureDim(), 2048);
  EXPECT_NEAR(double(spec.parameters()), 23.5e6, 1.0e6);  // torchvision resnet50 minus the classifier
  EXPECT_NEAR(double(spec.multiplyAdds()), 4.1e9, 0.2e9);
  const std::string path = dir + "/resnet.onnx";
  writeOnnx(spec, path);
  if (havePythonOnnx()) {
    EXPECT_EQ(pythonCheck(path), 0);
  }
  justask::features::FeatureExtractor cv(cvOptions(path));
  int h = 0, w = 0;
  const std::vector<justask::renderer::ImageRGB> two(renders().begin(), renders().begin() + 2);
  const std::vector<float> input = cv.inputTensor(two, h, w);
  const std::vector<float> a = cv.extract(two);
  const std::vector<float> b = TorchNet(spec).forward(input.data(), 2, h, w);
  double scale = 0;
  for (float v : b) scale = std::max(scale, double(std::fabs(v)));
  EXPECT_LE(maxAbsDiff(a, b), 1e-4 * std::max(1.0, scale));
  fs::remove_all(dir);
}

TEST(CnnExport, ShippedDefaultCnnIsValidAndAgrees) {
  const std::string model = std::string(JUSTASK_SOURCE_DIR) + "/assets/models/default_cnn.onnx";
  if (!fs::exists(model)) GTEST_SKIP() << model << " is not there yet (train it with `justask cnn train`)";
  EXPECT_LE(fs::file_size(model), 20u * 1024 * 1024);
  EXPECT_NO_THROW(checkOnnxFile(model));
  if (havePythonOnnx()) {
    EXPECT_EQ(pythonCheck(model), 0);
  }
  const auto opts = justask::features::modelExtractorOptions(model);
  EXPECT_EQ(opts.pre.crop, 224);
  justask::features::FeatureExtractor cv(opts);
  const nlohmann::json j = nlohmann::json::parse(justask::readFile(
      std::string(JUSTASK_SOURCE_DIR) + "/assets/models/default_cnn.json"));
  EXPECT_EQ(cv.dim(), j.at("feature_dim").get<int>());
  int h = 0, w = 0;
  const std::vector<float> input = cv.inputTensor(renders(), h, w);
  const TorchNet tn(readOnnx(model));
  const double diff = maxAbsDiff(cv.extract(renders()), tn.forward(input.data(), 36, h, w));
  EXPECT_LE(diff, 1e-4);
  std::cout << "[  NOTE    ] shipped default CNN: OpenCV DNN vs libtorch max abs diff " << diff << "\n";
}

TEST(CnnExport, ReaderRefusesOtherFiles) {
  const std::string dir = justask::testing::freshDir("cnn_reader_" + std::to_string(::getpid()));
  std::ofstream(dir + "/x.onnx") << "not a model";
  EXPECT_NE(justask::testing::messageOf<justask::FormatError>([&] { readOnnx(dir + "/x.onnx"); }).find("x.onnx"),
            std::string::npos);
  EXPECT_NE(justask::testing::messageOf<justask::FormatError>([&] { checkOnnxFile(dir + "/x.onnx"); }).find("x.onnx"),
            std::string::npos);
}

}  // namespace
