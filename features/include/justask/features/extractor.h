#pragma once
// CNN features through OpenCV DNN: an ONNX model (or a Caffe prototxt + caffemodel, or anything
// cv::dnn::readNet reads), torchvision-style preprocessing, batches, one vector per image.
// OpenCV stays out of this header (pimpl).

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "justask/renderer/image.h"

namespace justask::features {

/// How an 8-bit RGB image becomes the net's float input [N, 3, H, W].
/// Order: resize (shorter side), centre crop, channel order, then per net channel c
/// x = (pixel * scale - mean[c]) / std[c]. mean and std are in the order of the channels fed
/// to the net (BGR order when bgr is true).
struct Preprocess {
  int resize = 256;  ///< shorter side after resizing (aspect kept), 0 = none
  int crop = 224;    ///< centre crop side, 0 = none (the image must be at least this large)
  bool bgr = false;  ///< channel order fed to the net
  std::array<float, 3> mean{0.485f, 0.456f, 0.406f};
  std::array<float, 3> std{0.229f, 0.224f, 0.225f};
  /// pixel * scale, then (x - mean) / std. Caffe style = scale 1, mean in 0..255, std 1,
  /// e.g. BGR 103.1 115.9 123.2 (R2R's ResNet-152).
  float scale = 1.0f / 255.0f;
};

struct ExtractorOptions {
  /// .onnx, or a Caffe .prototxt with `weights` = .caffemodel, or anything cv::dnn::readNet reads.
  std::string model;
  std::string weights;
  /// "" = the net's default output. For ONNX, an inner tensor name also works (OpenCV calls
  /// its layer "onnx_node_output_0!<tensor>"; options() then reports that name).
  std::string outputLayer;
  Preprocess pre;
  int batch = 36;   ///< images per forward pass
  int threads = 0;  ///< cv::setNumThreads (process-wide), 0 = all cores
};

/// Not thread safe: one extractor per thread.
class FeatureExtractor {
 public:
  /// Loads the net and runs a probe forward pass (on zero images of crop x crop, else
  /// resize x resize, else 224 x 224 pixels) to find the feature dimension.
  /// Throws IoError (a model or weights file is missing), FormatError (OpenCV cannot read
  /// the model; its message included), InvalidArgument (bad options, unknown output layer,
  /// probe failure, or an output that is not one vector per image: only [N, D] and
  /// [N, D, 1, 1] are accepted).
  explicit FeatureExtractor(const ExtractorOptions& options);
  ~FeatureExtractor();
  FeatureExtractor(const FeatureExtractor&) = delete;
  FeatureExtractor& operator=(const FeatureExtractor&) = delete;

  /// The feature dimension D.
  int dim() const;
  const ExtractorOptions& options() const;

  /// N x dim() floats, row-major, in the order of `images`, run in batches of options.batch.
  /// Images of any size; after preprocessing all must have the same size (always true when
  /// crop > 0). Throws InvalidArgument for an empty or malformed image, an image smaller
  /// than the crop, or mixed sizes in one batch.
  std::vector<float> extract(const std::vector<renderer::ImageRGB>& images);

  /// The preprocessed net input of `images`: [N, 3, height, width] floats (what extract feeds
  /// the net), e.g. to run the same input through another runtime. Same errors as extract.
  std::vector<float> inputTensor(const std::vector<renderer::ImageRGB>& images, int& height, int& width) const;
  /// The net on an already preprocessed input [n, 3, height, width]: n x dim() floats.
  std::vector<float> forwardTensor(const float* input, int n, int height, int width);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace justask::features
