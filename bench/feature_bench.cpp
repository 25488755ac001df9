#include "justask/bench/feature_bench.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "justask/agent/cnn.h"
#include "justask/agent/onnx_export.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/timer.h"
#include "justask/features/extractor.h"
#include "justask/features/precompute.h"
#include "justask/tasks/dataset.h"

namespace justask::bench {

namespace {

namespace fs = std::filesystem;

/// Images/s of `run(batch)` over about `seconds` (one warm-up pass, at least two measured).
template <typename F>
double imagesPerSecond(F run, int batch, double seconds) {
  run();
  Stopwatch clock;
  int passes = 0;
  while (passes < 2 || clock.seconds() < seconds) {
    run();
    ++passes;
  }
  return double(passes) * batch / clock.seconds();
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

/// OpenCV DNN and libtorch on one ONNX file, batch 1 and 36.
void measureNet(BenchReport& r, const std::string& label, const std::string& onnx, const FeatureBenchOptions& o) {
  features::ExtractorOptions eo;
  eo.model = onnx;
  eo.pre.resize = 224;
  eo.pre.crop = 224;
  eo.threads = o.threads;
  features::FeatureExtractor cvNet(eo);
  const agent::TorchNet torchNet(agent::readOnnx(onnx), o.threads);
  std::mt19937 rng(unsigned(o.seed));
  std::normal_distribution<float> d(0.0f, 1.0f);
  for (int batch : {1, 36}) {
    std::vector<float> input(size_t(batch) * 3 * 224 * 224);
    for (auto& v : input) v = d(rng);
    const double cv = imagesPerSecond([&] { cvNet.forwardTensor(input.data(), batch, 224, 224); }, batch, o.seconds);
    const double th = imagesPerSecond([&] { torchNet.forward(input.data(), batch, 224, 224); }, batch, o.seconds);
    const std::string b = " batch " + std::to_string(batch);
    r.add(label + " OpenCV DNN" + b, cv, "images/s", "224x224, net only");
    r.add(label + " libtorch" + b, th, "images/s", "224x224, net only");
    r.add(label + " OpenCV / faster" + b, cv / std::max(cv, th), "ratio",
          "floor: >= " + fmt(1 / 1.2) + " (OpenCV within 1.2x of the faster)");
  }
}

}  // namespace

BenchReport runFeatureBench(const FeatureBenchOptions& o) {
  if (!(o.seconds > 0)) throw InvalidArgument("bench features: --seconds must be positive");
  BenchReport r("features");
  const std::string model = o.model.empty() ? features::defaultCnnPath() : o.model;
  r.setting("default CNN", model);
  r.setting("threads", o.threads == 0 ? "all cores" : std::to_string(o.threads));
  const std::string tmp = (fs::temp_directory_path() / ("justask_feature_bench_" + std::to_string(::getpid()))).string();
  fs::create_directories(tmp);
  struct Cleanup {
    std::string dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{tmp};

  {
    const agent::NetSpec spec = agent::readOnnx(model);
    r.setting("default CNN size", std::to_string(spec.featureDim()) + "-d features, " +
                                      fmt(double(spec.multiplyAdds()) / 1e6) + " M multiply-adds, " +
                                      std::to_string(spec.parameters()) + " parameters");
  }
  measureNet(r, "default CNN", model, o);
  if (o.resnet) {
    const std::string resnet = joinPath(tmp, "resnet50_random.onnx");
    const agent::NetSpec spec = agent::resnet50Spec(o.seed);
    agent::writeOnnx(spec, resnet, "ResNet-50-sized net with random weights (justask bench features)");
    r.setting("ResNet-50 size", std::to_string(spec.featureDim()) + "-d features, " +
                                    fmt(double(spec.multiplyAdds()) / 1e9) + " G multiply-adds, " +
                                    std::to_string(spec.parameters()) + " parameters");
    measureNet(r, "ResNet-50", resnet, o);
  }

  // End to end: `justask features` on the first scan of a dataset, render + CNN overlapped.
  std::string dataset = o.dataset;
  if (dataset.empty()) {
    tasks::DatasetOptions d;
    d.out = dataset = joinPath(tmp, "dataset");
    d.trainHouses = 1;
    d.unseenHouses = 2;
    d.pathsPerHouse = 2;
    d.seed = o.seed;
    d.progress = false;
    tasks::generateDataset(d);
  }
  r.setting("end-to-end dataset", o.dataset.empty() ? "3 generated procedural houses (seed " + std::to_string(o.seed) + ")" : dataset);
  const std::string scan = features::datasetSplitScans(dataset, "train").at(0);
  for (auto [w, h] : {std::pair<int, int>{224, 224}, std::pair<int, int>{640, 480}}) {
    features::PrecomputeOptions p;
    p.dataset = dataset;
    p.model = model;
    p.scans = {scan};
    p.out = joinPath(tmp, "e2e_" + std::to_string(w) + ".tsv");
    p.width = w;
    p.height = h;
    p.threads = o.threads;
    p.renderThreads = o.threads;
    p.progress = false;
    p.stopAfter = size_t(o.endToEndViewpoints);
    const features::PrecomputeResult res = features::precomputeFeatures(p);
    r.add("end-to-end render + default CNN " + std::to_string(w) + "x" + std::to_string(h),
          double(res.computed) / res.seconds, "viewpoints/s",
          std::to_string(res.computed) + " viewpoints x 36 views, " + res.rendererDescription);
  }
  return r;
}

}  // namespace justask::bench
