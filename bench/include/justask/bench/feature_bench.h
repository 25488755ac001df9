#pragma once
// `justask bench features`: images/s of OpenCV DNN and libtorch on the default CNN and on a
// ResNet-50-sized net written by the project's ONNX exporter (random weights), at batch 1 and
// 36 (224x224 inputs); end-to-end viewpoints/s of `justask features` (render 36 views + CNN); a
// full-size feature store (10,567 viewpoints x 36 x 2048): the legacy TSV's conversion rate
// beside a plain read, and the open time of float32 (mapped) and float16 HDF5 stores.

#include <cstdint>
#include <string>

#include "justask/core/bench_table.h"

namespace justask::bench {

struct FeatureBenchOptions {
  double seconds = 2.0;     ///< measuring time per figure (at least two passes each)
  std::string model;        ///< default CNN ONNX; "" = the shipped one
  std::string dataset;      ///< dataset for the end-to-end figure; "" = a small generated one
  bool resnet = true;       ///< also the ResNet-50-sized net
  uint64_t seed = 1;
  int threads = 0;          ///< OpenCV and torch threads, 0 = their defaults (all cores)
  int endToEndViewpoints = 24;  ///< viewpoints per end-to-end figure
  int storeViewpoints = 10567;  ///< the full-size store's viewpoints (Matterport3D's); 0 = skip it
  int storeDim = 2048;          ///< its feature size (ResNet-152's)
};

BenchReport runFeatureBench(const FeatureBenchOptions& options);

}  // namespace justask::bench
