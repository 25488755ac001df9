#pragma once
// The default CNN as a libtorch module (for training; agent/ and train/ only, it has torch
// types): the layers of defaultCnnSpec() with batch norm, plus two training heads: room type
// (classification) and visible object categories (multi-label). toSpec() folds batch norm
// into the convs and drops the heads: the exported feature net.

#include <torch/nn.h>

#include "justask/agent/cnn.h"

namespace justask::agent {

class DefaultCnnImpl : public torch::nn::Module {
 public:
  DefaultCnnImpl(const DefaultCnnLayout& layout, int roomClasses, int categories);
  /// [N, 3, S, S] preprocessed images -> [N, D] features (global average pool). Training under
  /// mpirun: batch norm over the rows of all ranks (collective: every rank calls it together).
  torch::Tensor features(const torch::Tensor& x);
  /// Features and the heads' logits: room [N, roomClasses], categories [N, categories].
  std::tuple<torch::Tensor, torch::Tensor, torch::Tensor> forward(const torch::Tensor& x);
  /// The feature net with batch norm folded (running statistics), as exported to ONNX.
  NetSpec toSpec() const;

 private:
  DefaultCnnLayout layout_;
  std::vector<torch::nn::Conv2d> convs_;
  std::vector<torch::nn::BatchNorm2d> norms_;
  torch::nn::Linear roomHead_{nullptr}, categoryHead_{nullptr};
};
TORCH_MODULE(DefaultCnn);

}  // namespace justask::agent
