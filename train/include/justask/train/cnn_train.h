#pragma once
// Training the default CNN (agent/cnn.h) with libtorch on views rendered from the training
// houses of a procedural dataset. Targets come from the semantic renders: the room type in
// view (classification: the room most pixels of known objects belong to, else the room of
// the camera) and which mpcat40 categories are visible (multi-label: at least
// visibleFraction of the pixels). Accuracy is measured on the unseen houses (val_unseen and
// test). The feature net (batch norm folded, heads dropped) is exported with the project's
// ONNX exporter, with a JSON sidecar (preprocessing, feature dim, command, accuracy).
// No torch types in this header.

#include <cstdint>
#include <string>
#include <vector>

namespace justask::train {

struct CnnTrainOptions {
  std::string dataset;          ///< made by `justask dataset generate` (tasks/ gives the splits)
  std::string out;              ///< .onnx; the sidecar is <out without .onnx>.json
  int viewsPerViewpoint = 6;    ///< random views of the 36 per viewpoint (seeded)
  int epochs = 4;
  int batch = 64;
  double lr = 3e-3;             ///< Adam, cosine decay to 0
  double weightDecay = 1e-4;
  uint64_t seed = 1;
  int threads = 0;              ///< torch intra-op threads, 0 = torch's default
  double visibleFraction = 0.01;  ///< share of the pixels for a category to count as visible
  int size = 224;               ///< rendered view side, pixels (square)
  int trainCrop = 0;            ///< random square crops of this side while training, 0 = none
  double vfovDeg = 60;          ///< vertical FOV of the rendered views, degrees
  std::size_t maxViewpointsPerScan = 0;  ///< 0 = all (tests use a few)
  std::string command;          ///< recorded in the sidecar
  /// Go on from the per-epoch checkpoint (cnnCheckpointPath(out), written atomically after every
  /// epoch) instead of starting: the finished model is the same bytes as an uninterrupted run's.
  /// The views are rendered again (deterministic). Refused when the checkpoint's settings differ.
  bool resume = false;
  int stopAfterEpochs = 0;      ///< tests: stop (as if killed) after this many epochs, 0 = never
  bool progress = true;
};

struct CnnTrainResult {
  std::string onnx, json;       ///< files written (empty when stopped by stopAfterEpochs)
  int dim = 0;
  int64_t multiplyAdds = 0;
  std::size_t parameters = 0;
  std::size_t trainImages = 0, testImages = 0;
  int trainScans = 0, testScans = 0;
  double roomAccuracy = 0;          ///< unseen houses, top-1
  double roomMajorityBaseline = 0;  ///< always the most frequent training room type
  double objectMicroF1 = 0;         ///< unseen houses, threshold 0.5
  double objectLabelAccuracy = 0;   ///< mean over categories and images
  double trainRoomAccuracy = 0;     ///< training images, after training
  double renderSeconds = 0, trainSeconds = 0, seconds = 0;
};

/// `<out without .onnx>.checkpoint.pt`: the per-epoch training checkpoint (kept after the run).
std::string cnnCheckpointPath(const std::string& out);

/// Renders, trains, evaluates, exports. Throws IoError / FormatError (dataset files),
/// InvalidArgument (bad options).
CnnTrainResult trainDefaultCnn(const CnnTrainOptions& options);

/// One-line-per-figure summary of a result.
std::string formatCnnTrainResult(const CnnTrainResult& r);

}  // namespace justask::train
