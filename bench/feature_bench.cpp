#include "justask/bench/feature_bench.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>

#include "justask/agent/cnn.h"
#include "justask/agent/onnx_export.h"
#include "justask/bench/scratch_dir.h"
#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/timer.h"
#include "justask/bench/xorshift.h"
#include "justask/features/extractor.h"
#include "justask/features/feature_store.h"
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

/// Asks the OS to drop `path`'s cached pages (written and synced: they are clean), so that the
/// next read comes from the disk.
void dropCache(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return;
  ::fdatasync(fd);
  ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
  ::close(fd);
}

/// Seconds to read `path` start to end in 64 MiB blocks (the rate a conversion could reach).
double readSeconds(const std::string& path) {
  Stopwatch clock;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw IoError("bench features: cannot read " + path);
  std::vector<char> buf(size_t(64) << 20);
  while (std::fread(buf.data(), 1, buf.size(), f) == buf.size()) {
  }
  std::fclose(f);
  return clock.seconds();
}

/// Seconds to write `bytes` bytes to `path` in 64 MiB blocks and sync them to the disk.
double writeSeconds(const std::string& path, double bytes) {
  Stopwatch clock;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw IoError("bench features: cannot write " + path);
  std::vector<char> buf(size_t(64) << 20, 1);
  for (double done = 0; done < bytes; done += double(buf.size())) {
    if (::write(fd, buf.data(), buf.size()) != ssize_t(buf.size())) {
      ::close(fd);
      throw IoError("bench features: cannot write " + path);
    }
  }
  ::fsync(fd);
  ::close(fd);
  const double s = clock.seconds();
  fs::remove(path);
  return s;
}

/// A Matterport-sized store (`viewpoints` x 36 x `dim`, random values over 90 scans) written as
/// the legacy TSV, converted to float32 HDF5 (timed beside a plain read of the TSV), then both
/// HDF5 precisions opened: how long until features can be served, and the first pass over all
/// of them. The files are deleted after.
void measureFullStore(BenchReport& r, const std::string& tmp, const FeatureBenchOptions& o) {
  using features::FeatureStore;
  const std::string tsv = joinPath(tmp, "full.tsv"), h5 = joinPath(tmp, "full32.h5"), h16 = joinPath(tmp, "full16.h5");
  const double gib = double(o.storeViewpoints) * 36 * o.storeDim * 4 / double(1 << 30);
  r.setting("full-size store", std::to_string(o.storeViewpoints) + " viewpoints x 36 x " + std::to_string(o.storeDim) +
                                   " (" + fmt(gib) + " GiB as float32), random values, in " + tmp);
  {
    FeatureStore gen;
    XorShift rng{o.seed * 2654435761u + 1};
    for (int i = 0; i < o.storeViewpoints; ++i) {
      features::ViewpointFeatures f;
      f.scan = "scan" + std::to_string(i % 90);
      char id[33];
      std::snprintf(id, sizeof id, "%016llx%016llx", (unsigned long long)rng.next(), (unsigned long long)i);
      f.viewpoint = id;
      f.data.resize(size_t(36) * size_t(o.storeDim));
      for (auto& v : f.data) v = float(rng.next() >> 40) * (1.0f / 16777216.0f);
      gen.put(std::move(f));
    }
    features::writeTsv(gen, tsv);
  }
  const double tsvBytes = double(fs::file_size(tsv));
  dropCache(tsv);
  const double plain = readSeconds(tsv);
  dropCache(tsv);
  Stopwatch convert;
  double readPart = 0;
  {
    const FeatureStore s = features::readTsv(tsv);
    readPart = convert.seconds();
    features::writeHdf5(s, h5, features::Precision::Float32);
  }
  const double converted = convert.seconds();
  r.add("legacy TSV -> float32 HDF5", tsvBytes / converted / 1e6, "MB/s of TSV",
        fmt(tsvBytes / 1e9) + " GB TSV in " + fmt(converted) + " s from the disk (read and decoded " + fmt(readPart) +
            " s, HDF5 written " + fmt(converted - readPart) + " s; `justask features convert`'s path)");
  const double h5Bytes = double(fs::file_size(h5));
  const double write = writeSeconds(joinPath(tmp, "plain.bin"), h5Bytes);
  r.add("plain read of the TSV", tsvBytes / plain / 1e6, "MB/s", "64 MiB blocks, from the disk (its pages dropped first)");
  r.add("plain write of the store's bytes", h5Bytes / write / 1e6, "MB/s", "64 MiB blocks, synced to the disk");
  r.add("conversion / (plain read + plain write)", (plain + write) / converted, "ratio",
        "goal: 1, the conversion at the disk's speed (" + fmt(plain + write) + " s to read the TSV and write the store's "
        "bytes)");
  fs::remove(tsv);
  {
    const FeatureStore s = features::readHdf5(h5);
    features::writeHdf5(s, h16, features::Precision::Float16);
  }
  for (const auto& [file, name] : {std::pair<std::string, std::string>{h5, "float32 HDF5 (mapped)"},
                                   std::pair<std::string, std::string>{h16, "float16 HDF5 (read)"}}) {
    Stopwatch open;
    const FeatureStore s = features::readHdf5(file);
    const double ready = open.seconds();
    double sum = 0;
    Stopwatch pass;
    for (const auto& kv : s.entries()) {
      const float* v = kv.second.values();
      for (size_t k = 0; k < kv.second.size(); k += 16) sum += double(v[k]);  // every cache line
    }
    const double first = pass.seconds();
    r.add("full-size store open, " + name, ready, "s",
          "ready to serve (" + std::to_string(s.size()) + " viewpoints, " + std::to_string(s.mappedEntries()) +
              " mapped); goal: <= 4 s");
    r.add("full-size store first pass, " + name, first, "s",
          "touching every value once after the open (checksum " + fmt(sum / double(s.size())) + ")");
  }
  fs::remove(h5);
  fs::remove(h16);
}

}  // namespace

BenchReport runFeatureBench(const FeatureBenchOptions& o) {
  if (!(o.seconds > 0)) throw InvalidArgument("bench features: --seconds must be positive");
  BenchReport r("features");
  const std::string model = o.model.empty() ? features::defaultCnnPath() : o.model;
  r.setting("default CNN", model);
  r.setting("threads", o.threads == 0 ? "all cores" : std::to_string(o.threads));
  const ScratchDir scratch("justask_feature_bench_");
  const std::string& tmp = scratch.path();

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

  if (o.storeViewpoints > 0) measureFullStore(r, tmp, o);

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
