#pragma once
// End-to-end visual input: a CNN (any NetSpec, e.g. the default CNN read back from its ONNX
// file) as a trainable libtorch module, run inside the rollout on the rendered views of the
// viewpoints the agents stand at, so that the agent can be trained from pixels and the CNN
// fine-tuned jointly with it.

#include <torch/nn.h>

#include <memory>
#include <utility>
#include <vector>

#include "justask/agent/cnn.h"
#include "justask/features/extractor.h"
#include "justask/features/view_images.h"
#include "justask/navgraph/nav_graph.h"

namespace justask::agent {

/// A NetSpec whose conv weights and biases are parameters: forward() is the arithmetic of
/// TorchNet (and of the ONNX graph), toSpec() the net with the current weights (for export).
class NetModuleImpl : public torch::nn::Module {
 public:
  explicit NetModuleImpl(const NetSpec& spec);
  /// [N, C, H, W] preprocessed images -> [N, D].
  torch::Tensor forward(const torch::Tensor& x);
  NetSpec toSpec() const;
  int dim() const { return spec_.featureDim(); }

 private:
  NetSpec spec_;  // geometry; the weights live in the parameters
  std::vector<torch::Tensor> weight_, bias_;
};
TORCH_MODULE(NetModule);

/// The views and the CNN of end-to-end input. The views are preprocessed here as the model's
/// sidecar says (scale, mean / std, channel order; the views are rendered at the size the net
/// is run at, so no resize or crop).
class PixelInput {
 public:
  /// `images` must outlive this; its viewpoints are indexed against `graphs` (viewpoints
  /// without views are refused only when used).
  PixelInput(const features::ViewImageSet& images, const navgraph::NavGraphSet& graphs, const NetSpec& cnn,
             const features::Preprocess& pre);
  int dim() const { return cnn_->dim(); }
  NetModule& cnn() { return cnn_; }
  const features::Preprocess& preprocess() const { return pre_; }
  /// [n, 36, D] features of the 36 views of each (scan, viewpoint) index pair, with gradients
  /// to the CNN when grad mode is on. NotFound naming the viewpoint when it has no views.
  torch::Tensor features(const std::vector<std::pair<int, int>>& viewpoints);
  /// [36, 3, S, S] float input of one viewpoint (preprocessed).
  torch::Tensor input(int scan, int vp) const;

 private:
  const features::ViewImageSet& images_;
  const navgraph::NavGraphSet& graphs_;
  std::vector<std::vector<const uint8_t*>> table_;
  NetModule cnn_;
  features::Preprocess pre_;
  torch::Tensor mean_, std_;  ///< pre_'s, [1, 3, 1, 1]
};

}  // namespace justask::agent
