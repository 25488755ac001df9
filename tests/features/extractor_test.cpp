// FeatureExtractor on small ONNX models written at test time with Debian's python3-onnx.
#include "justask/features/extractor.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "justask/core/error.h"
#include "test_util.h"

namespace {

using justask::features::ExtractorOptions;
using justask::features::FeatureExtractor;
using justask::renderer::ImageRGB;

// GlobalAveragePool -> Flatten over x [N, 3, 32, 32] (N dynamic): features = channel means.
// Conv 3 -> 4, 3x3, pad 1 over x [N, 3, 8, 8]: output [N, 4, 8, 8], not one vector per image.
const char* kMakeModels = R"PY(
import sys
import numpy as np
import onnx
from onnx import helper, TensorProto, numpy_helper

def save(graph, path):
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 11)])
    model.ir_version = 7
    onnx.checker.check_model(model)
    onnx.save(model, path)

x = helper.make_tensor_value_info("x", TensorProto.FLOAT, ["N", 3, 32, 32])
y = helper.make_tensor_value_info("y", TensorProto.FLOAT, ["N", 3])
save(helper.make_graph([helper.make_node("GlobalAveragePool", ["x"], ["pooled"]),
                        helper.make_node("Flatten", ["pooled"], ["y"], axis=1)],
                       "mean", [x], [y]), sys.argv[1])

x = helper.make_tensor_value_info("x", TensorProto.FLOAT, ["N", 3, 8, 8])
y = helper.make_tensor_value_info("y", TensorProto.FLOAT, ["N", 4, 8, 8])
w = numpy_helper.from_array(np.random.RandomState(0).randn(4, 3, 3, 3).astype(np.float32), "w")
save(helper.make_graph([helper.make_node("Conv", ["x", "w"], ["y"], kernel_shape=[3, 3], pads=[1, 1, 1, 1])],
                       "conv", [x], [y], initializer=[w]), sys.argv[2])
)PY";

struct Models {
  bool ok = false;
  std::string why, mean, conv;
};

const Models& models() {
  static const Models m = [] {
    Models r;
    if (std::system("/usr/bin/python3 -c 'import onnx, numpy' > /dev/null 2>&1") != 0) {
      r.why = "Debian's python3-onnx (/usr/bin/python3 -c 'import onnx') is not available";
      return r;
    }
    // One folder per process: CTest runs the tests of this file in parallel processes.
    const std::string dir = justask::testing::freshDir("extractor_models_" + std::to_string(::getpid()));
    const std::string script = dir + "/make_models.py";
    std::ofstream(script) << kMakeModels;
    r.mean = dir + "/mean.onnx";
    r.conv = dir + "/conv.onnx";
    const std::string cmd = "/usr/bin/python3 '" + script + "' '" + r.mean + "' '" + r.conv + "'";
    if (std::system(cmd.c_str()) != 0) {
      r.why = "writing the test models failed: " + cmd;
      return r;
    }
    r.ok = true;
    return r;
  }();
  return m;
}

#define REQUIRE_MODELS()                                                   \
  do {                                                                     \
    if (!models().ok) GTEST_SKIP() << models().why << " (test skipped)";   \
  } while (0)

ImageRGB randomImage(int w, int h, unsigned seed, int block = 1) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> d(0, 255);
  ImageRGB im;
  im.width = w;
  im.height = h;
  im.data.resize(size_t(w) * size_t(h) * 3);
  const int bw = (w + block - 1) / block, bh = (h + block - 1) / block;
  std::vector<uint8_t> blocks(size_t(bw) * size_t(bh) * 3);
  for (auto& v : blocks) v = uint8_t(d(rng));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        im.at(x, y)[c] = blocks[(size_t(y / block) * size_t(bw) + size_t(x / block)) * 3 + size_t(c)];
  return im;
}

// Per net channel mean of the preprocessed region [x0, x0 + side) x [y0, y0 + side).
std::vector<double> expectedMeans(const ImageRGB& im, const justask::features::Preprocess& p, int x0, int y0,
                                  int side) {
  std::vector<double> m(3, 0.0);
  for (int c = 0; c < 3; ++c) {
    const int src = p.bgr ? 2 - c : c;
    double sum = 0;
    for (int y = y0; y < y0 + side; ++y)
      for (int x = x0; x < x0 + side; ++x)
        sum += (double(im.at(x, y)[src]) * p.scale - p.mean[size_t(c)]) / p.std[size_t(c)];
    m[size_t(c)] = sum / (double(side) * side);
  }
  return m;
}

void expectRow(const std::vector<float>& f, size_t row, const std::vector<double>& want, const char* what,
               double tolerance = 1e-4) {
  for (size_t c = 0; c < 3; ++c)
    EXPECT_NEAR(f[row * 3 + c], want[c], tolerance) << what << ", image " << row << " channel " << c;
}

ExtractorOptions meanOptions() {
  ExtractorOptions o;
  o.model = models().mean;
  o.pre.resize = 0;
  o.pre.crop = 32;
  o.batch = 2;
  return o;
}

TEST(FeatureExtractor, ChannelMeansInBatches) {
  REQUIRE_MODELS();
  FeatureExtractor fx(meanOptions());
  EXPECT_EQ(fx.dim(), 3);

  std::vector<ImageRGB> one{randomImage(32, 32, 1)};
  std::vector<float> f = fx.extract(one);
  ASSERT_EQ(f.size(), 3u);
  expectRow(f, 0, expectedMeans(one[0], meanOptions().pre, 0, 0, 32), "batch of 1");

  // 5 images through batches of 2: 2 + 2 + 1; the 40 x 36 ones are centre cropped.
  std::vector<ImageRGB> five;
  for (unsigned i = 0; i < 5; ++i) five.push_back(i % 2 ? randomImage(40, 36, 10 + i) : randomImage(32, 32, 10 + i));
  f = fx.extract(five);
  ASSERT_EQ(f.size(), 15u);
  for (size_t i = 0; i < 5; ++i) {
    const bool big = i % 2;
    expectRow(f, i, expectedMeans(five[i], meanOptions().pre, big ? 4 : 0, big ? 2 : 0, 32), "batch of 5");
  }
  EXPECT_TRUE(fx.extract({}).empty());
}

TEST(FeatureExtractor, BgrAndCaffeStyle) {
  REQUIRE_MODELS();
  const std::vector<ImageRGB> images{randomImage(32, 32, 3), randomImage(32, 32, 4), randomImage(32, 32, 5)};
  ExtractorOptions rgb = meanOptions();
  ExtractorOptions bgr = meanOptions();
  bgr.pre.bgr = true;
  bgr.pre.mean = {0.406f, 0.456f, 0.485f};  // mean and std are in the net's channel order
  bgr.pre.std = {0.225f, 0.224f, 0.229f};
  ExtractorOptions caffe = meanOptions();  // R2R's ResNet-152 convention
  caffe.pre.bgr = true;
  caffe.pre.scale = 1.0f;
  caffe.pre.mean = {103.1f, 115.9f, 123.2f};
  caffe.pre.std = {1.0f, 1.0f, 1.0f};
  const std::vector<float> a = FeatureExtractor(rgb).extract(images);
  const std::vector<float> b = FeatureExtractor(bgr).extract(images);
  const std::vector<float> k = FeatureExtractor(caffe).extract(images);
  ASSERT_EQ(a.size(), 9u);
  ASSERT_EQ(b.size(), 9u);
  ASSERT_EQ(k.size(), 9u);
  for (size_t i = 0; i < images.size(); ++i) {
    expectRow(a, i, expectedMeans(images[i], rgb.pre, 0, 0, 32), "RGB");
    expectRow(b, i, expectedMeans(images[i], bgr.pre, 0, 0, 32), "BGR");
    // Inputs of magnitude ~100 summed in float by the pool: 1e-5 relative, 1e-3 absolute.
    expectRow(k, i, expectedMeans(images[i], caffe.pre, 0, 0, 32), "Caffe BGR", 1e-3);
    // The BGR features are the RGB ones reversed.
    for (size_t c = 0; c < 3; ++c) EXPECT_NEAR(b[i * 3 + c], a[i * 3 + 2 - c], 1e-4) << "image " << i;
  }
  EXPECT_GT(std::abs(a[0] - a[2]), 1e-3);  // the order matters for these images
}

TEST(FeatureExtractor, ResizeShorterSideThenCentreCrop) {
  REQUIRE_MODELS();
  ExtractorOptions o = meanOptions();
  o.pre.resize = 32;
  o.pre.crop = 32;
  FeatureExtractor fx(o);
  // 4 x 4 blocks of one colour, halved exactly: 64 x 64 -> 32 x 32; 96 x 64 -> 48 x 32, whose
  // centre crop starts at x = 8, i.e. x = 16 in the original.
  const std::vector<ImageRGB> images{randomImage(64, 64, 7, 4), randomImage(96, 64, 8, 4)};
  const std::vector<float> f = fx.extract(images);
  ASSERT_EQ(f.size(), 6u);
  auto want0 = expectedMeans(images[0], o.pre, 0, 0, 64);
  // Region 64 x 64 of the 96 x 64 image from x = 16.
  auto want1 = expectedMeans(images[1], o.pre, 16, 0, 64);
  expectRow(f, 0, want0, "64 x 64");
  expectRow(f, 1, want1, "96 x 64");
}

TEST(FeatureExtractor, RefusesBadImages) {
  REQUIRE_MODELS();
  FeatureExtractor fx(meanOptions());
  const std::string small = justask::testing::messageOf<justask::InvalidArgument>(
      [&] { fx.extract({randomImage(32, 32, 1), randomImage(20, 40, 2)}); });
  EXPECT_NE(small.find("image 1"), std::string::npos) << small;
  EXPECT_NE(small.find("smaller than the crop 32"), std::string::npos) << small;
  ImageRGB broken = randomImage(32, 32, 1);
  broken.data.pop_back();
  EXPECT_THROW(fx.extract({broken}), justask::InvalidArgument);
}

TEST(FeatureExtractor, RefusesFeatureMaps) {
  REQUIRE_MODELS();
  ExtractorOptions o;
  o.model = models().conv;
  o.pre.resize = 0;
  o.pre.crop = 8;
  const std::string msg =
      justask::testing::messageOf<justask::InvalidArgument>([&] { FeatureExtractor fx(o); });
  EXPECT_NE(msg.find("[2, 4, 8, 8]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("one vector per image"), std::string::npos) << msg;
  EXPECT_NE(msg.find("conv.onnx"), std::string::npos) << msg;
  o.batch = 1;
  const std::string one =
      justask::testing::messageOf<justask::InvalidArgument>([&] { FeatureExtractor fx(o); });
  EXPECT_NE(one.find("[1, 4, 8, 8]"), std::string::npos) << one;
}

TEST(FeatureExtractor, UnknownOutputLayer) {
  REQUIRE_MODELS();
  ExtractorOptions o = meanOptions();
  o.outputLayer = "no_such_layer";
  const std::string msg =
      justask::testing::messageOf<justask::InvalidArgument>([&] { FeatureExtractor fx(o); });
  EXPECT_NE(msg.find("'no_such_layer'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("layers:"), std::string::npos) << msg;

  // An inner ONNX tensor by name: the pooled [N, 3, 1, 1] map is one vector per image.
  o.outputLayer = "pooled";
  FeatureExtractor fx(o);
  EXPECT_EQ(fx.dim(), 3);
  const std::vector<ImageRGB> images{randomImage(32, 32, 21)};
  expectRow(fx.extract(images), 0, expectedMeans(images[0], o.pre, 0, 0, 32), "pooled");
}

TEST(FeatureExtractor, MissingAndGarbageFiles) {
  const std::string dir = justask::testing::freshDir("extractor_files");
  ExtractorOptions o;
  o.model = dir + "/missing.onnx";
  std::string msg = justask::testing::messageOf<justask::IoError>([&] { FeatureExtractor fx(o); });
  EXPECT_NE(msg.find("missing.onnx"), std::string::npos) << msg;

  o.model = dir + "/garbage.onnx";
  std::ofstream(o.model) << "this is not an ONNX model \x01\x02\x03 at all\n";
  try {
    FeatureExtractor fx(o);
    ADD_FAILURE() << "a garbage model was accepted";
  } catch (const justask::FormatError& e) {
    EXPECT_EQ(e.file(), o.model);
    msg = e.what();
    EXPECT_NE(msg.find("garbage.onnx"), std::string::npos) << msg;
    // Refused by justask's check of the model's tensors, before OpenCV reads it.
    EXPECT_NE(msg.find("not an ONNX model"), std::string::npos) << msg;
  }

  o.model = dir + "/model.prototxt";
  std::ofstream(o.model) << "name: \"x\"\n";
  o.weights = dir + "/missing.caffemodel";
  msg = justask::testing::messageOf<justask::IoError>([&] { FeatureExtractor fx(o); });
  EXPECT_NE(msg.find("missing.caffemodel"), std::string::npos) << msg;

  o.weights.clear();
  o.model = dir + "/missing2.onnx";
  o.batch = 0;
  EXPECT_THROW(FeatureExtractor fx(o), justask::InvalidArgument);
}

}  // namespace
