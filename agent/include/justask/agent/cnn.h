#pragma once
// Feed-forward convolutional nets as plain data (NetSpec): what the ONNX exporter writes
// (onnx_export.h), what OpenCV DNN reads back, and what libtorch runs (TorchNet). The default
// CNN of the project (its architecture here; trained by train/cnn_train.h) and a ResNet-50-sized
// net with random weights (for benchmarks) are NetSpecs. No torch types in this header.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace justask::agent {

/// Operations of a NetSpec node. Conv: 2-D convolution with bias (batch norm already folded);
/// MaxPool: kernel x kernel, stride, pad; Add: elementwise sum of two inputs;
/// GlobalAveragePool: mean over the spatial dimensions.
enum class NetOp { Conv, MaxPool, Add, GlobalAveragePool };

/// One node; inputs are indices of earlier nodes, -1 = the image input [N, C, S, S].
struct NetNode {
  NetOp op = NetOp::Conv;
  std::vector<int> inputs{-1};
  int inChannels = 0, outChannels = 0;  ///< Conv
  int kernel = 1, stride = 1, pad = 0;  ///< Conv, MaxPool (square, symmetric padding)
  bool relu = false;                    ///< ReLU after the op
  std::vector<float> weight;            ///< Conv: outChannels x inChannels x kernel x kernel
  std::vector<float> bias;              ///< Conv: outChannels
};

/// A net whose output is the last node, flattened to [N, D] (the feature vector).
struct NetSpec {
  std::string name;
  int inputChannels = 3;
  int inputSize = 224;  ///< square input side, pixels (the ONNX input is [N, C, S, S], N dynamic)
  std::vector<NetNode> nodes;

  /// Output channels of node i (channels of the image input for -1).
  int channels(int node) const;
  /// D, the feature dimension (channels of the last node).
  int featureDim() const;
  /// Multiply-adds of one image at inputSize (convolutions only).
  int64_t multiplyAdds() const;
  std::size_t parameters() const;
  /// Throws InvalidArgument naming the node: bad input indices, channel mismatches, weight
  /// sizes, a last node that is not GlobalAveragePool.
  void validate() const;
};

/// The default CNN's layers (weights zero; the trainer fills them): a stride-4 4x4 patchify conv
/// 3 -> 16, then 3x3 stride-2 convs 16 -> 32 -> 64 -> 128 -> 256, each with batch norm (folded
/// when exported) and ReLU, and a global average pool: D = 256, about 18 M multiply-adds at 224.
struct DefaultCnnLayout {
  int stemChannels = 16;
  std::vector<int> channels{32, 64, 128, 256};
};
NetSpec defaultCnnSpec(const DefaultCnnLayout& layout = {});

/// A ResNet-50-sized net (torchvision's resnet50 layout without the classifier: 7x7 stem,
/// max pool, bottleneck stages [3, 4, 6, 3], batch norm folded into the convs), He-initialised
/// random weights from `seed`: D = 2048, about 4.1 G multiply-adds at 224.
NetSpec resnet50Spec(uint64_t seed);

/// Runs a NetSpec with libtorch (CPU, float32), the same arithmetic as the ONNX graph.
class TorchNet {
 public:
  /// threads > 0 sets torch's intra-op threads (process-wide); 0 leaves them.
  explicit TorchNet(const NetSpec& spec, int threads = 0);
  ~TorchNet();
  TorchNet(const TorchNet&) = delete;
  TorchNet& operator=(const TorchNet&) = delete;
  int dim() const;
  /// `input` is [n, C, S, S] floats (preprocessed); returns n x dim() floats.
  std::vector<float> forward(const float* input, int n, int height, int width) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace justask::agent
